"""The ASYNC events (Look, Move), the k-ASYNC bound, epochs, and SSYNC as the
special case in which the Looks of an instant all precede its Moves."""
from fractions import Fraction as F

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gatherlab.algorithms import get_algorithm
from gatherlab.engine.asynchrony import (AsyncState, KBound, RandomAsync, RoundRobinAsync, look, move,
                                         run_async, ssync_instant)
from gatherlab.engine.loop import EpochClock
from gatherlab.engine.transition import transition
from gatherlab.errors import GatherlabError
from gatherlab.geometry.kernel import ExactKernel
from gatherlab.model.configuration import Configuration
from gatherlab.model.frames import FrameSource

K = ExactKernel()
small = st.fractions(min_value=-4, max_value=4, max_denominator=4)
configs = st.lists(st.tuples(small, small), min_size=2, max_size=6).map(lambda ps: Configuration(tuple(ps)))


@settings(max_examples=150, deadline=None)
@given(configs, st.data(), st.sampled_from(["dieudonne-petit", "gather-r2", "weighted-centre-of-gravity",
                                            "sec-centre", "dieudonne-petit-repaired"]))
def test_an_ssync_instant_is_a_special_async_schedule(config, data, name):
    alg = get_algorithm(name)
    n = config.n
    active = data.draw(st.sets(st.integers(0, n - 1), min_size=1))
    lam = data.draw(st.lists(st.sampled_from([F(1), F(1, 2), F(3, 4)]), min_size=n, max_size=n))
    src = FrameSource("random", K, data.draw(st.integers(0, 10 ** 6)))
    frames = {r: src.frame(r, config.positions[r], 0) for r in range(n)}
    sigma = [F(1, 64)] * n

    def stops(r, q, d):
        d2 = K.sq_dist(q, d)
        return lam[r] if lam[r] * lam[r] * d2 >= sigma[r] ** 2 and d2 > sigma[r] ** 2 else F(1)

    step = transition(config, active, frames=frames, algorithm=alg, kernel=K, detection="strong", stop=stops)
    after = ssync_instant(AsyncState.start(config), active, frames, alg, K, "strong", stops, sigma)
    assert after.config.positions == step.after.positions
    assert after.all_idle and [p.cycles for p in after.robots] == [int(r in active) for r in range(n)]


def test_a_robot_moves_on_an_old_snapshot_and_is_seen_mid_path():
    alg = get_algorithm("weighted-centre-of-gravity")
    c = Configuration(((F(0), F(0)), (F(4), F(0)), (F(0), F(4))))
    src = FrameSource("global", K)
    s = AsyncState.start(c)
    s = look(s, 0, src.frame(0, c.positions[0], 0), alg, K, "strong")
    assert s.robots[0].target == (F(4, 3), F(4, 3))
    s = move(s, 0, F(1, 2), False, F(1, 64), K)  # half-way: the others see it there
    assert s.config.positions[0] == (F(2, 3), F(2, 3))
    s = look(s, 1, src.frame(1, s.config.positions[1], 1), alg, K, "strong")
    assert s.robots[1].target == ((F(2, 3) + 4) / 3, (F(2, 3) + 4) / 3)
    # robot 2 moves robot 1 away; robot 1 still goes where its snapshot said
    s = look(s, 2, src.frame(2, c.positions[2], 2), alg, K, "strong")
    s = move(s, 2, F(1), True, F(1, 64), K)
    s = move(s, 1, F(1), True, F(1, 64), K)
    assert s.config.positions[1] == (F(14, 9), F(14, 9)) and s.robots[1].cycles == 1


def test_events_are_checked():
    alg = get_algorithm("sec-centre")
    c = Configuration(((F(0), F(0)), (F(4), F(0))))
    src = FrameSource("global", K)
    s = AsyncState.start(c)
    with pytest.raises(GatherlabError, match="has not looked"):
        move(s, 0, F(1), True, F(1, 64), K)
    s = look(s, 0, src.frame(0, c.positions[0], 0), alg, K, "strong")
    with pytest.raises(GatherlabError, match="under way"):
        look(s, 0, src.frame(0, c.positions[0], 0), alg, K, "strong")
    with pytest.raises(GatherlabError, match="before σ"):
        move(s, 0, F(1, 1000), True, F(1, 64), K)  # 1/500 of the way is less than σ = 1/64
    s = move(s, 0, F(1, 2), False, F(1, 64), K)
    with pytest.raises(GatherlabError, match="goes forward"):
        move(s, 0, F(1, 4), False, F(1, 64), K)
    s = move(s, 0, F(3, 4), True, F(1, 64), K)  # non-rigid: it may end beyond σ
    assert s.config.positions[0] == (F(3, 2), F(0)) and not s.robots[0].moving


def test_the_k_bound():
    n = 3
    s = AsyncState.start(Configuration(((F(0), F(0)), (F(1), F(0)), (F(0), F(1)))))
    kb = KBound(n, 1)
    alg, src = get_algorithm("sec-centre"), FrameSource("global", K)
    for r in (0, 1):
        assert kb.may_look(s, r)
        kb.looked(s, r)
        s = look(s, r, src.frame(r, s.config.positions[r], 0), alg, K, "strong")
    s = move(s, 1, F(1), True, F(1, 64), K)
    # robot 1 has started one cycle during robot 0's: with k = 1 it may not start another
    assert not kb.may_look(s, 1) and kb.may_look(s, 2)
    with pytest.raises(GatherlabError, match="k-ASYNC"):
        KBound(n, 0)


@pytest.mark.parametrize("k", [None, 1, 2])
def test_random_async_runs_are_fair_and_honour_k(k):
    for seed in range(4):
        alg = get_algorithm("gather-r2")
        rng = np.random.default_rng(seed)
        c = Configuration(tuple((F(int(x)), F(int(y))) for x, y in rng.integers(-5, 6, size=(5, 2))))
        sched = RandomAsync(5, np.random.default_rng(seed), k=k, rigid=True)
        out = run_async(c, algorithm=alg, scheduler=sched, frames=FrameSource("random", K, seed), kernel=K,
                        detection="strong", sigma=[F(1, 64)] * 5, max_events=3000)
        if k is not None:  # replay the events: no robot starts more than k cycles during another's
            kb, s = KBound(5, 10 ** 9), AsyncState.start(c)  # a bound that never binds: its counters
            for ev in out["played"]:
                if ev[0] == "look":
                    assert all(kb.starts[r][ev[1]] < k for r in range(5) if r != ev[1] and s.robots[r].moving)
                    kb.looked(s, ev[1])
                    s = AsyncState(s.config, s.robots[:ev[1]] + (s.robots[ev[1]].__class__(phase="moving"),)
                                   + s.robots[ev[1] + 1:])
                else:
                    if ev[3]:
                        s = AsyncState(s.config, s.robots[:ev[1]] + (s.robots[ev[1]].__class__(),)
                                       + s.robots[ev[1] + 1:])
        # fair: every robot completes cycles; the answer is one of the two a run can give here
        assert min(out["cycles"]) >= 1 and out["outcome"] in ("gathered", "not gathered within budget")
        if out["outcome"] == "gathered":
            assert len({tuple(p) for p in out["final"]}) == 1


@pytest.mark.parametrize("k_fair", [1, 2, 3])
def test_random_async_runs_are_k_fair(k_fair):
    """k-fair: between two Looks of a robot (from the start, before its first) no
    other robot looks more than k times; counted here afresh on the events played,
    and every robot still completes cycles (the bound never blocks everyone)."""
    for seed in range(4):
        rng = np.random.default_rng(seed)
        c = Configuration(tuple((F(int(x)), F(int(y))) for x, y in rng.integers(-5, 6, size=(5, 2))))
        sched = RandomAsync(5, np.random.default_rng(seed), k_fair=k_fair)
        out = run_async(c, algorithm=get_algorithm("centre-of-gravity"), scheduler=sched,
                        frames=FrameSource("random", K, seed), kernel=K, detection="strong", sigma=[F(1, 64)] * 5,
                        max_events=600)
        looks = [ev[1] for ev in out["played"] if ev[0] == "look"]
        worst = 0
        for r in range(5):
            count = [0] * 5
            for s in looks:
                if s == r:
                    count = [0] * 5
                else:
                    count[s] += 1
                    worst = max(worst, count[s])
        assert worst <= k_fair and min(out["cycles"]) >= 1
        if k_fair == 1:  # 1-fair: the Looks go round in one order
            assert worst == 1


def test_round_robin_by_event_and_epochs():
    # two robots to their midpoint: both look at the start, then each moves: they meet
    c = Configuration(((F(0), F(0)), (F(2), F(0))))
    out = run_async(c, algorithm=get_algorithm("weighted-centre-of-gravity"), scheduler=RoundRobinAsync(2),
                    frames=FrameSource("random", K, 1), kernel=K, detection="strong", sigma=[F(1, 64)] * 2,
                    max_events=100)
    assert out["played"][:4] == [("look", 0), ("look", 1), ("move", 0, 1, True), ("move", 1, 1, True)]
    assert out["outcome"] == "gathered" and out["events"] == 4 and out["epochs"] == 1
    # the one epoch clock of both loops: in events, a cycle is a Look and the end of its move
    ep = EpochClock(2)
    ep.look(0, 0)
    assert not ep.end(0, 1)
    ep.look(1, 2)
    assert ep.end(1, 3) and ep.done == 1
    ep.look(0, 2)  # a Look before the epoch began (at event 4) does not count in it
    assert not ep.end(0, 5)
    assert not ep.crash(0, 6)  # robot 1 is still owed its cycle; robot 0, crashed, no longer
    ep.look(1, 7)
    assert ep.end(1, 8) and ep.done == 2


# -- through RunSpec, simulate and the CLI ---------------------------------------------
@pytest.mark.parametrize("options, message", [
    ({"timing": "sometimes"}, "unknown timing"),
    ({"timing": "async", "arithmetic": "exact", "scheduler": "fsync"}, "takes the scheduler .*round-robin.*, got .fsync."),
    ({"timing": "async", "arithmetic": "exact", "p": 0.5}, "p does not apply to timing async"),
    ({"timing": "async", "arithmetic": "exact", "engine": "fast"}, "array events are float only"),
    ({"timing": "async", "algorithm": "dp-restless", "engine": "fast"}, "no vectorized path|no fast engine"),
    ({"timing": "async", "arithmetic": "exact", "k": 0}, "k must be a whole number >= 1"),
    ({"k": 2}, "k does not apply to timing ssync"),
    ({"timing": "async", "arithmetic": "exact", "fairness_bound": 3}, "fairness_bound 3 is below n = 5: in ASYNC one"),
    ({"timing": "async", "replay": [[0, 1, 2, 3, 4]]}, "replay .activation sets. is SSYNC's"),
    ({"timing": "async", "arithmetic": "exact", "scheduler": "round-robin", "k": 2}, "k does not apply to the round"),
    ({"timing": "async", "arithmetic": "exact", "k_fair": 0}, "k_fair must be a whole number >= 1"),
    ({"k_fair": 2}, "k_fair does not apply to timing ssync"),
    ({"timing": "async", "arithmetic": "exact", "scheduler": "round-robin", "k_fair": 1},
     "k_fair does not apply to the round"),
])
def test_bad_async_combinations_are_refused(options, message):
    import gatherlab

    with pytest.raises(GatherlabError, match=message):
        gatherlab.simulate(n=5, seed=0, **options)


def test_an_async_run_through_the_api_reproduces_itself():
    import gatherlab
    from gatherlab.experiments.runspec import RunSpec

    kw = dict(n=5, init="grid", seed=3, algorithm="gather-r2", timing="async", arithmetic="exact", k=2)
    a = gatherlab.simulate(**kw)
    assert a.engine == "async" and a.parameters["k"] == 2 and a.spec["timing"] == "async"
    b = gatherlab.simulate(spec=RunSpec.from_dict(a.spec))
    assert (a.outcome, a.instants, a.final) == (b.outcome, b.instants, b.final)
    # an SSYNC spec does not name its timing: specs written before ASYNC read the same
    assert "timing" not in gatherlab.simulate(n=5, seed=1).spec


@pytest.mark.parametrize("algorithm", ["gather-r2", "dieudonne-petit", "dieudonne-petit-repaired"])
def test_float_async_follows_exact_async(algorithm):
    import gatherlab

    for seed in range(4):
        kw = dict(n=7, init="grid", seed=seed, algorithm=algorithm, timing="async", max_instants=3000)
        a, b = gatherlab.simulate(arithmetic="exact", **kw), gatherlab.simulate(**kw)
        assert (a.outcome, a.instants, a.epochs, a.cases) == (b.outcome, b.instants, b.epochs, b.cases)
        assert all(abs(float(F(x)) - u) <= 1e-9 and abs(float(F(y)) - v) <= 1e-9
                   for (x, y), (u, v) in zip(a.final, b.final))


def test_float_async_never_gathers_by_round_off():
    import gatherlab

    # the centre of gravity converges without gathering: in floats the run stops where
    # the tolerance no longer covers the rounding, as the SSYNC engine does
    r = gatherlab.simulate(n=5, init="grid", seed=1, algorithm="centre-of-gravity", timing="async",
                           max_instants=5000)
    assert r.outcome == "float precision exhausted" and not r.gathered


def test_the_cli_runs_async(capsys):
    from gatherlab.cli import main

    with pytest.raises(SystemExit) as e:
        main(["run", "--n", "2", "--init", "bivalent", "--algorithm", "weighted-centre-of-gravity", "--timing",
              "async", "--scheduler", "round-robin", "--arithmetic", "exact", "--movement", "rigid", "--seed", "1"])
    out = capsys.readouterr().out
    assert e.value.code == 0 and "outcome: gathered at event 4 (epoch 1), at (" in out
    with pytest.raises(SystemExit) as e:
        main(["run", "--n", "5", "--timing", "async", "--p", "0.3"])
    err = capsys.readouterr().err
    assert e.value.code == 2 and err.count("\n") == 1 and "--p does not apply to timing async" in err


def test_a_replay_of_events():
    from gatherlab.engine.asynchrony import ReplayAsync

    c = Configuration(((F(0), F(0)), (F(4), F(0)), (F(0), F(4))))
    alg = get_algorithm("weighted-centre-of-gravity")
    # robot 0 looks, moves half-way; robot 1 looks (sees it there) and arrives; robot 0 ends its move
    events = [["look", 0], ["move", 0, "1/2", False], ["look", 1], ["move", 1, 1, True], ["move", 0, 1, True]]
    out = run_async(c, algorithm=alg, scheduler=ReplayAsync(3, events, K), frames=FrameSource("global", K),
                    kernel=K, detection="strong", sigma=[F(1, 64)] * 3)
    assert out["outcome"] == "not gathered within budget" and out["events"] == 5
    assert out["final"][0] == (F(4, 3), F(4, 3)) and out["final"][1] == (F(14, 9), F(14, 9))
    assert out["cycles"] == [1, 1, 0]
    for bad, message in [([["jump", 0]], "event 0 must be"), ([["look", 3]], "a robot from 0 to 2"),
                         ([["move", 0, "x", True]], "must be a number"), ([["move", 0, 1, "yes"]], "event 0 must be")]:
        with pytest.raises(GatherlabError, match=message):
            ReplayAsync(3, bad, K)
    with pytest.raises(GatherlabError, match="has not looked"):  # checked when played
        run_async(c, algorithm=alg, scheduler=ReplayAsync(3, [["move", 2, 1, True]], K),
                  frames=FrameSource("global", K), kernel=K, detection="strong", sigma=[F(1, 64)] * 3)


@pytest.mark.parametrize("algorithm", ["dieudonne-petit", "dieudonne-petit-repaired", "gather-r2",
                                       "centre-of-gravity", "weighted-centre-of-gravity", "sec-centre", "weber"])
@pytest.mark.parametrize("options", [{"init": "disk"}, {"init": "clusters", "movement": "rigid"},
                                     {"init": "disk", "k": 2}, {"init": "grid", "k_fair": 2}])
def test_the_array_events_give_the_faithful_execution(algorithm, options):
    """The vectorized ASYNC path (float arrays, the configuration analysed once per
    change of positions) and the faithful events (every Look through its robot's
    frame) play the same execution: the same outcome, events, cases, cycles and
    final positions."""
    import gatherlab

    for seed in range(3):
        runs = [gatherlab.simulate(n=9, seed=seed, algorithm=algorithm, timing="async", engine=engine,
                                   max_instants=1500, **options) for engine in ("faithful", "fast")]
        a, b = runs
        assert (a.engine, b.engine) == ("async", "async-fast")
        assert (a.outcome, a.instants, a.epochs, a.cases, a.activations) == \
            (b.outcome, b.instants, b.epochs, b.cases, b.activations)
        assert np.allclose(np.array(a.final, dtype=float), np.array(b.final, dtype=float), rtol=0, atol=1e-12)


def test_auto_picks_the_array_events_where_they_apply():
    import gatherlab

    assert gatherlab.simulate(n=5, seed=0, timing="async", max_instants=50).engine == "async-fast"
    assert gatherlab.simulate(n=5, seed=0, timing="async", arithmetic="exact", max_instants=50).engine == "async"
    assert gatherlab.simulate(n=5, seed=0, timing="async", algorithm="dp-restless",
                              max_instants=50).engine == "async"


def test_a_replay_of_events_through_runspec_and_the_cli(tmp_path, capsys):
    """--events: a JSON list of events, or an ASYNC certificate, played by the replay
    scheduler; the loop of gather-r2's certificate ends where its similarity puts it."""
    import json

    import gatherlab
    from gatherlab.cli import main

    cert_file = "docs/certificates/async/gather-r2-non-gathering-n3.json"
    cert = json.load(open(cert_file))
    r = gatherlab.simulate(cert["initial"], algorithm="gather-r2", timing="async", scheduler="replay",
                           events=cert_file, arithmetic="exact", movement="rigid")
    assert r.outcome == "not gathered within budget" and r.instants == len(cert["events"])
    z, w = [F(v) for v in cert["similarity"]["z"]], [F(v) for v in cert["similarity"]["w"]]
    image = [[str(z[0] * F(x) - z[1] * F(y) + w[0]), str(z[0] * F(y) + z[1] * F(x) + w[1])] for x, y in cert["initial"]]
    assert r.final == [image[j] for j in sorted(range(3), key=lambda i: cert["permutation"][i])]
    # the spec holds the events: the run reproduces from it
    again = gatherlab.simulate(spec=gatherlab.RunSpec.from_dict(r.spec))
    assert again.final == r.final
    bad, start = tmp_path / "bad.json", tmp_path / "c.json"
    start.write_text('{"robots": [[0, 0], [2, 0], [0, 3]]}')
    for events, message in [([["move", 0, "1", True]], "event 0: robot 0 cannot Move: it has not looked"),
                            ([["look", 0], ["look", 0]], "event 1: robot 0 cannot Look: it is under way"),
                            ([["look", 7]], "event 0 must be"), ([["move", 0, "3/2", True]], "from 0 to 1"),
                            ({"events": []}, "a non-empty list of events")]:
        bad.write_text(json.dumps(events))
        with pytest.raises(SystemExit) as e:
            main(["run", "--config", str(start), "--timing", "async", "--scheduler", "replay", "--events", str(bad),
                  "--arithmetic", "exact"])
        err = capsys.readouterr().err
        assert e.value.code == 2 and err.count("\n") == 1 and message in err
    for options, message in [({"scheduler": "replay", "events": [["look", 0]]}, "events does not apply to timing ssync"),
                             ({"timing": "async", "events": [["look", 0]]}, "events does not apply to the random ASYNC scheduler"),
                             ({"timing": "async", "scheduler": "replay"}, "needs events"),
                             ({"timing": "async", "scheduler": "replay", "events": [["look", 0]], "k": 1},
                              "k does not apply to the replay ASYNC scheduler")]:
        with pytest.raises(GatherlabError, match=message):
            gatherlab.simulate(n=3, seed=0, arithmetic="exact", **options)


def test_decide_reads_an_async_snapshot(tmp_path, capsys):
    """decide --timing async: the Compute on a snapshot in which a robot is seen
    mid-path is the same Compute; the answer says so, and ASYNC's options are
    checked as for a run."""
    from gatherlab import decide_all
    from gatherlab.cli import main

    snap = [("-5", "0"), ("45/16", "0"), ("0", "0")]  # gather-r2's loop: robot 1 seen mid-path
    out = decide_all(snap, algorithm="gather-r2", arithmetic="exact", seed=1, timing="async")
    assert out["timing"] == "async"
    assert [(r["case"], r["destination"]) for r in out["robots"]][2] == ("dirty-diameter", ["-35/32", "0"])
    f = tmp_path / "snap.json"
    f.write_text('{"robots": [[-5, 0], ["45/16", 0], [0, 0]]}')
    with pytest.raises(SystemExit) as e:
        main(["decide", str(f), "--timing", "async", "--algorithm", "gather-r2", "--arithmetic", "exact"])
    assert e.value.code == 0 and "ASYNC: each robot's Compute on this snapshot" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:
        main(["decide", str(f), "--timing", "fsync"])
    assert e.value.code == 2 and "unknown timing" in capsys.readouterr().err


@pytest.mark.parametrize("engine", ["fast", "faithful"])
def test_replayed_moves_keep_sigma_and_rigidity_on_both_engines(engine):
    import gatherlab

    start = [(0, 0), (10, 0), (0, 7)]
    with pytest.raises(GatherlabError, match="event 1: robot 0: its move may not end at"):
        gatherlab.simulate(start, timing="async", scheduler="replay", engine=engine, seed=0,
                           events=[("look", 0), ("move", 0, "1/1000", True), ("look", 0)])
    with pytest.raises(GatherlabError, match="event 1: with rigid moves, robot 0's move ends only at its destination"):
        gatherlab.simulate(start, timing="async", scheduler="replay", engine=engine, seed=0, movement="rigid",
                           events=[("look", 0), ("move", 0, "1/2", True)])
    # cut but not ended: allowed under rigid moves too (others may look meanwhile)
    r = gatherlab.simulate(start, timing="async", scheduler="replay", engine=engine, seed=0, movement="rigid",
                           events=[("look", 0), ("move", 0, "1/2", False), ("look", 1), ("move", 0, "1", True)])
    assert r.instants == 4


def test_a_certificate_as_events_needs_its_own_start():
    import gatherlab

    with pytest.raises(GatherlabError, match="a certificate of another start"):
        gatherlab.simulate(n=3, seed=0, timing="async", scheduler="replay",
                           events="docs/certificates/async/gather-r2-non-gathering-n3.json")


def test_the_random_async_scheduler_states_the_bound_it_keeps():
    import gatherlab

    # one robot acts per event: robots due at once act in turn (+ n - 1); under a k bound the
    # cycles under way that hold a due robot back are ended first (+ 2n)
    plain = gatherlab.simulate(n=5, seed=0, timing="async", arithmetic="exact")
    assert plain.fairness["bound"] == 4 * 5 + 4 and plain.fairness["max_idle"] <= plain.fairness["bound"]
    given = gatherlab.simulate(n=5, seed=0, timing="async", arithmetic="exact", fairness_bound=5, k=1)
    assert given.fairness["bound"] == 5 + 4 + 10 and given.fairness["max_idle"] <= given.fairness["bound"]


def test_a_refused_async_option_is_refused_by_runspec_before_any_run():
    from gatherlab.experiments.runspec import RunSpec

    with pytest.raises(GatherlabError, match="fairness_bound 3 is below n = 5"):
        RunSpec(n=5, timing="async", fairness_bound=3)


@pytest.mark.filterwarnings("ignore:n = 4 is even")
def test_a_gathering_is_confirmed_by_an_epoch_begun_after_it():
    import gatherlab

    # dp-restless steps away from every gathering it sees: no epoch of Looks of a gathered state can confirm it
    for options in ({"engine": "events"}, {"timing": "async"}):
        r = gatherlab.simulate(init="gathered", n=4, algorithm="dp-restless", seed=1, max_instants=1500, **options)
        assert r.outcome != "gathered" and any(v["claim"] == "closure" for v in r.violations), options


FICKLE = '''
from gatherlab.algorithms.base import Decision
from gatherlab.algorithms.viglietta import Viglietta3


class Fickle(Viglietta3):
    """viglietta-3's rules off one point; on one point a robot stays and turns red,
    but a red robot that sees the other red leaves (a review's plugin)."""
    name = "fickle-3"
    summary = "viglietta-3, but red robots on one point with a red robot leave"
    frame_invariant = False

    def compute(self, view, kernel):
        if len(view.points) == 1:
            seen = [c for cs in view.colours for c in cs]
            rest = list(seen)
            rest.remove(view.my_colour)
            if view.my_colour == "red" and rest[0] == "red":
                return Decision((kernel.num(1), kernel.num(0)), "red-red", "leave")
            return Decision(view.me, "on-one-point", "stay", colour="red")
        return super().compute(view, kernel)


ALG = Fickle()
'''


@pytest.mark.parametrize("model", ["lc-atomic", "full"])
def test_a_gathering_whose_lights_change_is_confirmed_only_once_every_robot_saw_the_last_lights(tmp_path, model):
    """Lights that change while the robots are gathered make a new state: a robot
    that looked before the change may decide otherwise now. Here red lights on
    one point make a robot leave, so no run may end 'gathered' with both lights
    red (a review found the event loop confirming such a gathering)."""
    from gatherlab.experiments.run import build
    from gatherlab.experiments.runspec import RunSpec

    (tmp_path / "fickle.py").write_text(FICKLE)
    confirmed = 0
    for seed in range(20):
        sim = build(RunSpec(n=2, algorithm=f"{tmp_path / 'fickle.py'}:ALG", timing="async", async_model=model,
                            arithmetic="exact", seed=seed, max_instants=400))
        r = sim.run()
        if r.outcome == "gathered" and len(sim.played) < 400:  # confirmed, not cut by the budget
            confirmed += 1
            assert r.colours != ["red", "red"], (seed, r.instants, r.colours)
        # the red robot that sees red leaves: every run breaks its gathering again
        assert any(v["claim"] == "closure" for v in r.violations) or r.outcome != "gathered", seed
    assert confirmed == 0  # (no gathering of these robots lasts: one whose lights settle is left)
