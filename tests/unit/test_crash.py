"""Crash faults (SPEC §8): a crashed robot never moves again (mid-path in ASYNC, it
stays where it is) and is still seen; gathering is of the correct robots."""
import pytest

import gatherlab
from gatherlab.errors import GatherlabError


def test_a_robot_crashed_mid_path_stays_there_and_is_still_seen():
    start = [(0, 0), (4, 0), (0, 3)]
    events = [("look", 0), ("move", 0, "1/2", False), ("look", 1), ("move", 1, "1", True)]
    r = gatherlab.simulate(start, algorithm="weighted-centre-of-gravity", timing="async", scheduler="replay",
                           events=events, crash="0@2", arithmetic="exact", seed=0)
    # robot 0 went half-way to the centre of gravity (4/3, 1), crashed there, and robot 1's
    # Look (event 2) saw it there: robot 1 heads to the centre of (2/3, 1/2), (4, 0), (0, 3)
    assert r.final[0] == ["2/3", "1/2"] and r.final[1] == ["14/9", "7/6"]
    assert r.parameters["crash"] == [[0, 2]] and r.spec["crash"] == [[0, 2]]
    with pytest.raises(GatherlabError, match="event 4: robot 0 has crashed"):
        gatherlab.simulate(start, algorithm="weighted-centre-of-gravity", timing="async", scheduler="replay",
                           events=events + [("move", 0, "1", True)], crash="0@2", arithmetic="exact", seed=0)


@pytest.mark.parametrize("options", [{}, {"timing": "async"}, {"scheduler": "fsync"}, {"scheduler": "round-robin"}])
def test_gathering_is_of_the_correct_robots(options):
    """A robot crashed at the start never moves; the others gather (gather-r2 with
    one crash, seven robots on a grid) at a point that need not be the crashed one's."""
    outcomes = []
    for seed in range(4):
        r = gatherlab.simulate(n=7, init="grid", algorithm="gather-r2", crash="0@0", arithmetic="exact", seed=seed,
                               movement="rigid", max_instants=5000, **options)
        assert r.final[0] == r.parameters["initial"][0]  # never moved
        outcomes.append(r.outcome)
        if r.gathered:
            assert all(p == r.point for p in r.final[1:])
    # "gathered" needs one whole epoch after the meeting, which would never end if
    # epochs waited for the crashed robot
    assert "gathered" in outcomes
    drawn = gatherlab.simulate(n=7, init="grid", algorithm="gather-r2", crash=2, arithmetic="exact", seed=3)
    again = gatherlab.simulate(n=7, init="grid", algorithm="gather-r2", crash=2, arithmetic="exact", seed=3)
    assert len(drawn.parameters["crash"]) == 2 and drawn.parameters["crash"] == again.parameters["crash"]


@pytest.mark.parametrize("crash, message", [
    (7, "f must be from 0 to n - 1"), (-1, "not robot@event|f must be"), ("9@1", "robots are from 0 to 6"),
    ("1@1,1@2", "each robot crashes once"), ("x", "not robot@event"), ("1@-3", "not robot@event"),
    (True, "crash must be a number"), ("0@0,1@0,2@0,3@0,4@0,5@0,6@0", "at least one robot is correct"),
    (",,,", "nothing empty between commas"), ("", "nothing empty between commas"),
    ("1@2,,3@4", "nothing empty between commas"), ("3@1,", "nothing empty between commas"),
    ("²", "not robot@event"), ("1@²", "not robot@event"), ("３", "not robot@event"),
    ("1@" + "9" * 5000, "not robot@event")])
def test_bad_crash_options_are_refused(crash, message):
    with pytest.raises(GatherlabError, match=message):
        gatherlab.simulate(n=7, seed=0, crash=crash)


def test_the_cli_says_who_crashed(capsys):
    from gatherlab.cli import main

    with pytest.raises(SystemExit) as e:
        main(["run", "--n", "7", "--init", "grid", "--algorithm", "gather-r2", "--crash", "3@5", "--arithmetic",
              "exact", "--seed", "1"])
    out = capsys.readouterr().out
    assert e.value.code == 0 and "crash faults: robot 3 before event 5; gathering is of the correct robots" in out
    with pytest.raises(SystemExit) as e:
        main(["run", "--n", "7", "--crash", "3@"])
    err = capsys.readouterr().err
    assert e.value.code == 2 and err.count("\n") == 1 and "not robot@event" in err
