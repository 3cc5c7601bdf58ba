"""Luminous robots (lights, SPEC §8): the view shows the colours, Compute returns a
new one, shown from the end of Compute; SSYNC's Looks see one snapshot, lights
included; Viglietta's rule tables, entry by entry; RunSpec, the CLI, the hunt and
certificates with lights."""
import copy
import json
from fractions import Fraction as F

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gatherlab
from gatherlab.algorithms.base import get_algorithm
from gatherlab.claims.certify import Invalid
from gatherlab.claims.certify_async import check_async
from gatherlab.engine.asynchrony import AsyncState, look, look_together, move
from gatherlab.errors import GatherlabError
from gatherlab.geometry.kernel import ExactKernel
from gatherlab.model.configuration import Configuration
from gatherlab.model.frames import Frame
from gatherlab.model.view import View
from gatherlab.search.async_hunt import AsyncHunt

K = ExactKernel()


def _view(me_colour, other_colour, together=False):
    if together:
        return View(((F(0), F(0)),), (2,), 0, "strong", ((tuple(sorted((me_colour, other_colour)))),), me_colour)
    return View(((F(0), F(0)), (F(2), F(0))), (1, 1), 0, "strong", ((me_colour,), (other_colour,)), me_colour)


# the tables of Pactole's Viglietta.v (2 colours: A = white, B = black) and of
# spin-light's ALGO_VIG_3COLS, written out by hand: (me, other) -> (destination, new colour)
TWO = {("white", "white"): ((1, 0), "black"), ("white", "black"): ((2, 0), None),
       ("black", "white"): ((0, 0), None), ("black", "black"): ((0, 0), "white")}
THREE = {("black", "black"): ((1, 0), "white"), ("black", "white"): ((2, 0), None),
         ("black", "red"): ((0, 0), None), ("white", "black"): ((0, 0), None),
         ("white", "white"): ((0, 0), "red"), ("white", "red"): ((2, 0), None),
         ("red", "black"): ((2, 0), None), ("red", "white"): ((0, 0), None), ("red", "red"): ((0, 0), "black")}


@pytest.mark.parametrize("name, table", [("viglietta-2", TWO), ("viglietta-3", THREE)])
def test_every_rule_of_the_tables(name, table):
    alg = get_algorithm(name)
    assert set(table) == {(a, b) for a in alg.colours for b in alg.colours}
    for (me, other), (dest, colour) in table.items():
        d = alg.compute(_view(me, other), K)
        target = _view(me, other).points[d.target] if isinstance(d.target, int) else d.target
        assert target == (F(dest[0]), F(dest[1])) and d.colour == colour, (me, other)
        # on one point every move is to that point; the colour rule is the same
        t = alg.compute(_view(me, other, together=True), K)
        assert t.target == 0 and t.colour == colour


def test_the_broken_variant_differs_in_one_rule_only():
    a, b = get_algorithm("viglietta-3"), get_algorithm("viglietta-3-halfway")
    differ = [k for k in a.table if a.table[k] != b.table[k]]
    assert differ == [("white", "red")] and b.table[("white", "red")] == ("to-midpoint", None)


def test_a_luminous_algorithm_needs_its_lights():
    with pytest.raises(GatherlabError, match="needs the lights"):
        get_algorithm("viglietta-2").compute(View(((F(0), F(0)), (F(1), F(0))), (1, 1), 0, "strong"), K)


frames = st.builds(lambda a, m, s: (a, m, s), st.sampled_from([(1, 0), (0, 1), (-1, 0), (0, -1), (F(3, 5), F(4, 5)),
                                                                (F(-5, 13), F(12, 13))]),
                   st.booleans(), st.sampled_from([F(1), F(1, 3), F(7, 2)]))
coords = st.fractions(min_value=-20, max_value=20, max_denominator=8)


@settings(max_examples=200, deadline=None)
@given(p=st.tuples(coords, coords), q=st.tuples(coords, coords), fr=frames,
       colours=st.tuples(st.sampled_from(["black", "white", "red"]), st.sampled_from(["black", "white", "red"])),
       name=st.sampled_from(["viglietta-2", "viglietta-3"]))
def test_decisions_do_not_depend_on_the_frame(p, q, fr, colours, name):
    """Frame independence with lights: the global destination and the new colour
    are the same in the global frame and in any similarity frame."""
    alg = get_algorithm(name)
    colours = tuple(c if c in alg.colours else alg.colours[0] for c in colours)
    state = AsyncState.start(Configuration((p, q)), colours)
    (cos, sin), mirror, scale = fr
    a = look(state, 0, Frame(p, 1, 0, 1, False), alg, K, "strong")
    b = look(state, 0, Frame(p, cos, sin, scale, mirror), alg, K, "strong")
    assert a.robots[0].target == b.robots[0].target and a.colours == b.colours


def test_the_new_colour_shows_from_the_end_of_compute_and_ssync_looks_see_one_snapshot():
    alg = get_algorithm("viglietta-2")
    s = AsyncState.start(Configuration(((F(0), F(0)), (F(2), F(0)))), ("white", "white"))
    frames = [Frame(p, 1, 0, 1, False) for p in s.config.positions]
    one = look(s, 0, frames[0], alg, K, "strong")
    assert one.colours == ("black", "white")  # shown at once, while robot 0 is under way
    # ASYNC: robot 1 looking next sees black, and goes to robot 0
    two = look(one, 1, frames[1], alg, K, "strong")
    assert two.robots[1].target == (F(0), F(0))
    # SSYNC: both look together, both see white-white, both go to the midpoint
    both = look_together(s, (0, 1), frames, alg, K, "strong")
    assert both.colours == ("black", "black") and {r.target for r in both.robots} == {(F(1), F(0))}
    end = move(move(both, 0, F(1), True, F(1, 64), K), 1, F(1), True, F(1, 64), K)
    assert end.config.is_gathered


def test_runs_with_lights_through_the_api():
    r = gatherlab.simulate([(0, 0), (2, 0)], algorithm="viglietta-2", scheduler="fsync", movement="rigid",
                           colours="white", arithmetic="exact", seed=0)
    # FSYNC: both see white-white, both go to the midpoint and turn black (gathered at instant 1); the
    # closure epoch after it (both see black-black on one point: stay, turn white) ends the run, the
    # algorithm keeping robots on one point whatever their lights (their lights alternate there for ever)
    assert r.gathered and r.point == ["1", "0"] and r.cases == ["white-white"] and r.colours == ["white", "white"]
    assert (r.instants, r.activations) == (1, 4)
    assert r.parameters["colours"] == ["white", "white"] and r.spec["colours"] == ["white", "white"]
    again = gatherlab.simulate(spec=gatherlab.RunSpec.from_dict(r.spec))
    assert again.to_dict() | {"wall_seconds": 0} == r.to_dict() | {"wall_seconds": 0}
    a = gatherlab.simulate(n=2, algorithm="viglietta-3", timing="async", colours="random", seed=5,
                           arithmetic="exact")
    b = gatherlab.simulate(n=2, algorithm="viglietta-3", timing="async", colours="random", seed=5,
                           arithmetic="exact")
    assert a.parameters["colours"] == b.parameters["colours"] and a.final == b.final


@pytest.mark.parametrize("options, message", [
    ({"algorithm": "gather-r2", "colours": "white"}, "colours apply to algorithms of luminous robots"),
    ({"algorithm": "viglietta-2", "colours": "red"}, "unknown colour 'red'"),
    ({"algorithm": "viglietta-2", "colours": ("white",) * 3}, "one per robot"),
    ({"algorithm": "viglietta-2", "colours": 7}, "colours must be"),
    ({"algorithm": "viglietta-2", "engine": "fast"}, "engine fast does not apply to luminous robots"),
])
def test_bad_light_options_are_refused(options, message):
    with pytest.raises(GatherlabError, match=message):
        gatherlab.simulate(n=2, seed=0, **options)


def test_the_cli_runs_and_hunts_with_lights(tmp_path, capsys):
    from gatherlab.cli import main

    with pytest.raises(SystemExit) as e:
        main(["run", "--n", "2", "--algorithm", "viglietta-3", "--colours", "red,black", "--timing", "async",
              "--arithmetic", "exact", "--seed", "2"])
    out = capsys.readouterr().out
    assert e.value.code == 0 and "outcome: gathered at event" in out
    with pytest.raises(SystemExit) as e:
        main(["run", "--n", "2", "--algorithm", "viglietta-3", "--colours", "green"])
    err = capsys.readouterr().err
    assert e.value.code == 2 and err.count("\n") == 1 and "unknown colour 'green'" in err


@pytest.fixture(scope="module")
def halfway():
    return AsyncHunt("viglietta-3-halfway", [2], episodes=300, seed=0, movement="rigid").run()


def test_the_hunt_catches_the_broken_variant_and_not_the_algorithm(halfway):
    """The planted change (white, seeing red, goes half-way) loops in rigid ASYNC;
    the algorithm itself survives the same episodes."""
    cert = halfway["found"]["non-gathering-n2"]
    assert check_async(cert).startswith("valid: a fair ASYNC loop") and cert["colours"]
    clean = AsyncHunt("viglietta-3", [2], episodes=300, seed=0, movement="rigid").run()
    assert not clean["found"] and "random initial lights" in clean["words"][0]
    ssync = AsyncHunt("viglietta-3-halfway", [2], episodes=300, seed=0, movement="rigid", instants=True).run()
    cert = ssync["found"]["non-gathering-n2"]
    assert cert["model"]["instants"] and check_async(cert).startswith("valid")
    assert all("looks" in e for e in cert["events"] if "look" in e or "looks" in e)


def test_tampered_lights_are_rejected(halfway):
    cert = halfway["found"]["non-gathering-n2"]
    for change, message in [({"colours": ["green", "red"]}, "colours must give each"),
                            ({"colours": None}, "colours must give each"),
                            ({"colours": ["red", "red", "red"]}, "colours must give each")]:
        c = copy.deepcopy(cert)
        c.update(change)
        with pytest.raises(Invalid, match=message):
            check_async(c)
    c = copy.deepcopy(cert)
    c["colours"] = [x for x in reversed(c["colours"])] if c["colours"][0] != c["colours"][1] else \
        ["black" if x != "black" else "white" for x in c["colours"]]
    with pytest.raises(Invalid):
        check_async(c)
    c = copy.deepcopy(cert)
    c["model"]["instants"] = True  # the ASYNC loop's events are not SSYNC instants
    with pytest.raises(Invalid, match="model.instants"):
        check_async(c)
    gr2 = json.load(open("docs/certificates/async/gather-r2-non-gathering-n3.json"))
    gr2["colours"] = ["white"] * 3
    with pytest.raises(Invalid, match="has no lights"):
        check_async(gr2)


def test_float_runs_with_lights_follow_exact_ones():
    for seed in range(5):
        a = gatherlab.simulate(n=2, algorithm="viglietta-3", timing="async", colours="random", seed=seed,
                               arithmetic="exact")
        b = gatherlab.simulate(n=2, algorithm="viglietta-3", timing="async", colours="random", seed=seed)
        assert (a.outcome, a.instants, a.cases, a.colours) == (b.outcome, b.instants, b.cases, b.colours)
        assert b.parameters["arithmetic"] == "float"


def test_decide_shows_the_lights():
    out = gatherlab.decide_all([(0, 0), (2, 0)], algorithm="viglietta-2", colours="white,black", arithmetic="exact",
                               seed=1)
    assert [(r["action"], r["destination"], r["colour"], r["new_colour"]) for r in out["robots"]] == [
        ("to-other", ["2", "0"], "white", "white"), ("stay", ["2", "0"], "black", "black")]
    with pytest.raises(GatherlabError, match="colours apply to algorithms of luminous robots"):
        gatherlab.decide_all([(0, 0), (2, 0)], algorithm="gather-r2", colours="white")


def test_the_certifier_refuses_models_it_does_not_replay(halfway):
    cert = halfway["found"]["non-gathering-n2"]
    c = copy.deepcopy(cert)
    c["model"]["visibility"] = "1/100"  # a model it replays, but not the one the loop was found in
    with pytest.raises(Invalid):
        check_async(c)
    for change, message in [({"crashes": [0]}, "model.crashes is not a model option"),
                            ({"instantz": True}, "model.instantz is not a model option"),
                            ({"instants": "yes"}, "model.instants must be true or false")]:
        c = copy.deepcopy(cert)
        c["model"].update(change)
        with pytest.raises(Invalid, match=message):
            check_async(c)
    c = copy.deepcopy(cert)
    c["events"][0]["move"] = 0  # a Look and a Move at once
    with pytest.raises(Invalid, match="exactly one of a look"):
        check_async(c)


def test_a_replay_takes_the_certificates_lights(tmp_path):
    rep = AsyncHunt("viglietta-3-halfway", [2], episodes=100, seed=0, movement="rigid").run()
    cert = rep["found"]["non-gathering-n2"]
    f = tmp_path / "cert.json"
    f.write_text(json.dumps(cert))
    r = gatherlab.simulate(cert["initial"], algorithm="viglietta-3-halfway", timing="async", scheduler="replay",
                           events=str(f), movement="rigid", arithmetic="exact")
    assert r.parameters["colours"] == cert["colours"] and r.instants == len(cert["events"])
    other = [c for c in ("black", "white", "red") if [c, c] != cert["colours"]][0]
    with pytest.raises(GatherlabError, match="colours say otherwise"):
        gatherlab.simulate(cert["initial"], algorithm="viglietta-3-halfway", timing="async", scheduler="replay",
                           events=str(f), movement="rigid", arithmetic="exact", colours=other)


def test_async_looks_together_with_lights():
    """With lights, the random ASYNC scheduler also lets idle robots look at the
    same time (SSYNC's Look is one of ASYNC's); without lights it never needs to."""
    import numpy as np

    from gatherlab.engine.asynchrony import RandomAsync

    config = Configuration(((F(0), F(0)), (F(2), F(0)), (F(0), F(2))))
    for colours, want in ((("black",) * 3, True), (None, False)):
        sched = RandomAsync(3, np.random.default_rng(0))
        state = AsyncState.start(config, colours)
        kinds = {sched.next(state, [F(1, 64)] * 3, K)[0] for _ in range(200)}
        assert ("looks" in kinds) == want and "look" in kinds


def test_ssync_instants_in_certificates():
    """Under model.instants a loop is made of whole instants; a safety claim may be
    broken inside the last one (a prefix of an SSYNC execution)."""
    from gatherlab.claims.certify_async import _check_instants

    ssync = AsyncHunt("viglietta-3-halfway", [2], episodes=300, seed=0, movement="rigid", instants=True).run()
    cert = ssync["found"]["non-gathering-n2"]
    c = copy.deepcopy(cert)
    c["events"] = c["events"][:-1]
    with pytest.raises(Invalid, match="not one SSYNC instant|ends no cycle|the similarity"):
        check_async(c)
    looks = {"looks": [0, 1], "frames": {}}
    _check_instants([looks, {"move": 0, "to": "1", "end": True}], 2, None, complete=False)
    with pytest.raises(Invalid, match="not one SSYNC instant"):
        _check_instants([looks, {"move": 0, "to": "1", "end": True}], 2, None, complete=True)
    with pytest.raises(Invalid, match="not one SSYNC instant"):
        _check_instants([looks, {"move": 0, "to": "1", "end": True}, looks], 2, None, complete=False)


LEAVE_RETURN = '''
from gatherlab.algorithms import Decision


def leave_return(view, kernel):
    """Two robots: on one point a turns c and stays, b turns d and leaves; apart, c turns a and
    stays, d turns b and comes back (a review's plugin)."""
    me = view.my_colour
    if len(view.points) == 1:
        if me == "a":
            return Decision(view.me, "one", "stay", colour="c")
        if me == "b":
            return Decision((kernel.num(1), kernel.num(0)), "one", "leave", colour="d")
        return Decision(view.me, "one", "stay")
    if me == "c":
        return Decision(view.me, "two", "stay", colour="a")
    if me == "d":
        return Decision(1 - view.me, "two", "back", colour="b")
    return Decision(view.me, "two", "stay")


leave_return.luminous = True
leave_return.colours = ("a", "b", "c", "d")
leave_return.initial = "a"
leave_return.requires = "none"
'''


def test_the_closure_window_asks_the_algorithm_whether_lights_can_break_a_gathering(tmp_path):
    from gatherlab.algorithms import get_algorithm
    from gatherlab.engine.asynchrony import AsyncState, lights_keep_gathering
    from gatherlab.geometry.kernel import ExactKernel
    from gatherlab.model.configuration import Configuration

    k = ExactKernel()
    one = AsyncState.start(Configuration(((k.num(1), k.num(0)),) * 2), ("white", "white"))
    # Viglietta's rules keep two robots on one point whatever they show; a robot that leaves on some
    # lights (b, here) does not, nor are crashed robots judged
    assert lights_keep_gathering(one, get_algorithm("viglietta-2"), k, "strong")
    assert lights_keep_gathering(one, get_algorithm("viglietta-3"), k, "strong")
    assert not lights_keep_gathering(one, get_algorithm("viglietta-2"), k, "strong", crashed={1})
    (tmp_path / "lr.py").write_text(LEAVE_RETURN)
    mine = get_algorithm(f"{tmp_path / 'lr.py'}:leave_return")
    assert not lights_keep_gathering(AsyncState.start(one.config, ("a", "a")), mine, k, "none")
    # a gathering left and found again is no confirmation of the first: both loops find the repeat
    for kw in ({"scheduler": "fsync"}, {"timing": "async", "scheduler": "round-robin"}):
        r = gatherlab.simulate([(0, 0), (0, 0)], algorithm=f"{tmp_path / 'lr.py'}:leave_return", frames="global",
                               movement="rigid", arithmetic="exact", colours=["a", "b"], seed=0, max_instants=200, **kw)
        assert r.outcome == "cycle detected" and any(v["claim"] == "closure" for v in r.violations), kw
    # the random SSYNC scheduler: a light shown once at the gathering never holds the run up
    r = gatherlab.simulate([(0, 0), (2, 0)], algorithm="viglietta-2", movement="rigid", arithmetic="exact", seed=8,
                           colours="random", scheduler="random")
    assert r.gathered and r.activations < 20


FLIP = '''
from gatherlab.algorithms import Decision


def flip(view, kernel):
    """On one point a and b swap and stay, c leaves (c is never shown); apart, to the other."""
    if len(view.points) == 1:
        if view.my_colour == "c":
            return Decision((kernel.num(1), kernel.num(0)), "one", "leave")
        return Decision(view.me, "one", "stay", colour="b" if view.my_colour == "a" else "a")
    return Decision(1 - view.me, "two", "meet")


flip.luminous = True
flip.colours = ("a", "b", "c")
flip.initial = "a"
flip.requires = "none"
'''


def test_gathered_lights_that_repeat_under_a_deterministic_schedule_are_confirmed(tmp_path):
    # some lights on the point would make a robot leave, so every light change restarts the closure
    # window; the lights flip for ever, and round-robin repeats the whole gathered state: confirmed
    (tmp_path / "flip.py").write_text(FLIP)
    r = gatherlab.simulate([(0, 0), (0, 0)], algorithm=f"{tmp_path / 'flip.py'}:flip", frames="global",
                           movement="rigid", arithmetic="exact", colours=["a", "a"], seed=0, max_instants=2000,
                           timing="async", scheduler="round-robin")
    assert r.outcome == "gathered" and not r.violations and r.activations < 20, (r.outcome, r.activations)
