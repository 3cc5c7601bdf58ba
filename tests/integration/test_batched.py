"""The batched engine: its streams are numpy's, its runs are the single engine's.

Every result of ``simulate_many`` on the batched engine is compared field by
field with the single run of the same seed; positions and the distance to
rounding (the SEC is computed by another formula, see
gatherlab/algorithms/dieudonne_petit_batch.py). The tests also check that the
batched engine really ran most of them (a test of agreement that handed every
run back would prove nothing).
"""
from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import gatherlab
from gatherlab import GatherlabError
from gatherlab._random import Lanes, draw, draws, draws_many, seed_states
from gatherlab.algorithms.dieudonne_petit import DieudonnePetit
from gatherlab.algorithms.dieudonne_petit_batch import CASES, decide
from gatherlab.algorithms.dieudonne_petit_fast import analyse_float
from gatherlab.engine.batched import CYCLE, GATHERED, run_batch
from gatherlab.experiments.batch import batch_unavailable, run_many
from gatherlab.experiments.run import run
from gatherlab.experiments.runspec import RunSpec
from gatherlab.geometry.kernel import make_kernel
from gatherlab.model.frames import FrameSource
from gatherlab.policies.movement import make_stop_policy
from gatherlab.policies.schedulers import RandomFair, RandomFairMany

SEEDS = st.integers(min_value=0, max_value=2**128 - 1)


# --- the streams -------------------------------------------------------------------------------------------


@settings(max_examples=200, deadline=None)
@given(st.lists(SEEDS, min_size=1, max_size=8), st.integers(0, 3))
def test_lanes_are_numpy_generators(seeds, spawn):
    hi, lo, inc_hi, inc_lo = seed_states(np.array(seeds, dtype=object), spawn)
    lanes = Lanes(np.array(seeds, dtype=object), spawn)
    doubles = lanes.doubles(np.arange(len(seeds)), 7)
    for i, s in enumerate(seeds):
        g = np.random.default_rng(np.random.SeedSequence(s, spawn_key=(spawn,)))
        state = g.bit_generator.state["state"]
        assert (int(hi[i]) << 64 | int(lo[i])) == state["state"]
        assert (int(inc_hi[i]) << 64 | int(inc_lo[i])) == state["inc"]
        assert np.array_equal(g.random(7), doubles[i])


@settings(max_examples=100, deadline=None)
@given(st.lists(SEEDS, min_size=1, max_size=6), st.integers(1, 40), st.integers(1, 5000))
def test_bounded_and_integer_draws_are_numpy(seeds, k, span):
    arr = np.array(seeds, dtype=object)
    values, exact = Lanes(arr, 0).bounded(np.arange(len(seeds)), k, -span, span)
    one = Lanes(arr, 2)
    for i, s in enumerate(seeds):
        g = np.random.default_rng(np.random.SeedSequence(s, spawn_key=(0,)))
        if exact[i]:
            assert np.array_equal(g.integers(-span, span + 1, size=k), values[i])
        h = np.random.default_rng(np.random.SeedSequence(s, spawn_key=(2,)))
        for m in (span, 1, 3, span + 7):  # a buffered 32-bit half is used by the next draw
            assert one.integer(i, m) == int(h.integers(m))
        assert np.array_equal(one.doubles(np.array([i]), 2)[0], h.random(2))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.integers(0, 2**63 - 1), min_size=1, max_size=5), st.integers(0, 10**6), st.integers(0, 7))
def test_draws_many_is_draws(keys, t, slot):
    robots = np.arange(9)
    many = draws_many(np.array(keys, dtype=np.uint64), t, robots, slot)
    for i, key in enumerate(keys):
        assert np.array_equal(many[i], draws(key, t, robots, slot))


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**64 - 1), st.integers(0, 2**63 - 1), st.lists(st.integers(0, 10**6), max_size=12),
       st.integers(0, 7))
def test_draws_is_the_scalar_draw_and_warns_of_no_overflow(key, t, robots, slot):
    """The array draws are the scalar splitmix64 in Python's integers, word for word, for any key and
    instant (their sums wrap past 2^64 silently: no overflow warning)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        words = draws(key, t, np.array(robots, dtype=np.int64), slot)
        one = draws(key, t, 3, slot)  # (one robot as a scalar: its word, in the shape it came in)
    assert words.dtype == np.uint64 and words.tolist() == [draw(key, t, r, slot) for r in robots]
    assert one.shape == () and int(one) == draw(key, t, 3, slot)


@pytest.mark.parametrize("n,p", [(1, 0.5), (2, 0.5), (3, 0.2), (5, 0.05), (11, 0.5)])
def test_random_scheduler_of_many_runs_is_the_random_scheduler(n, p):
    seeds = list(range(40))
    lanes = Lanes(seeds, 1)
    drawn = []
    integer = lanes.integer
    lanes.integer = lambda lane, m: drawn.append(lane) or integer(lane, m)  # count the empty draws
    many = RandomFairMany(n, p, lanes)
    singles = [RandomFair(n, p, np.random.default_rng(np.random.SeedSequence(s, spawn_key=(1,)))) for s in seeds]
    live = np.arange(len(seeds))
    for t in range(120):
        if t and t % 30 == 0:
            live = live[::2]  # runs that ended leave; the others go on
        mask = many.active(t, live)
        for row, lane in zip(mask, live):
            assert np.array_equal(np.flatnonzero(row), singles[lane].active(t))
    assert many.bound == singles[0].bound
    if p < 0.5:
        assert len(drawn) > 20  # the empty draws, and the integer draw each makes, were compared


@pytest.mark.parametrize("movement", ["rigid", "sigma", "random"])
def test_lambdas_of_many_runs_are_the_policy_lambdas(movement):
    kernel = make_kernel("float", tolerance=1e-9)
    rng = np.random.default_rng(3)
    keys = rng.integers(0, 2**63, size=6).astype(np.uint64)
    dist = rng.random((6, 9)) * rng.choice([0.0, 0.05, 1.0], size=(6, 9))
    ref = make_stop_policy(movement, 0.3 if movement != "rigid" else None, 9, kernel, 0)
    for t in (0, 5):
        many = ref.lambdas_many(keys, t, dist)
        for i, key in enumerate(keys):
            one = make_stop_policy(movement, 0.3 if movement != "rigid" else None, 9, kernel, int(key))
            assert np.array_equal(many[i], one.lambdas(t, np.arange(9), dist[i]))


# --- one Compute of many runs --------------------------------------------------------------------------------


def _configs(rng, count, n):
    out = []
    while len(out) < count:
        kind = rng.integers(5)
        if kind == 0:
            P = rng.integers(-1024, 1025, size=(n, 2)) / 1024
        elif kind == 1:
            P = rng.integers(-4, 5, size=(n, 2)) / 4  # co-located and collinear points
        elif kind == 2:
            P = rng.integers(-1024, 1025, size=(n, 2)) / 1024
            idx = rng.integers(0, n, size=rng.integers(2, 6))
            P[idx] = P[idx[0]]
        else:
            a = rng.permutation(12)[:n] * np.pi / 6  # co-circular
            P = np.c_[np.cos(a), np.sin(a)]
            if kind == 4:
                P[0] = 0.0  # and one robot at the centre
        if not (P == P[0]).all():
            out.append(P)
    return np.array(out)


@pytest.mark.parametrize("n", [3, 5, 11])
def test_batched_compute_is_the_vectorized_path_where_sure(n):
    rng = np.random.default_rng(n)
    P = _configs(rng, 1500, n)
    dest, case, unsure, _ = decide(P, 1e-9)
    frames = FrameSource("global", make_kernel("float", tolerance=1e-9), 0)
    path = DieudonnePetit.vectorized
    seen = set()
    for b in np.flatnonzero(~unsure):
        a = analyse_float(P[b], 1e-9)
        d, tie = path._destinations(P[b], 0, np.arange(n), a, frames)
        assert CASES[case[b]] == a["case"] and not tie
        np.testing.assert_allclose(dest[b], d, rtol=0, atol=1e-12)
        seen.add(a["case"])
    assert unsure.mean() < 0.1  # most are decided here: the comparison is not empty
    assert seen == (set(CASES) if n > 3 else set(CASES) - {"maxp2"})


def test_quantities_near_the_tolerance_are_unsure():
    eps_rel = 1e-6
    # a robot 3·eps inside the circle of a right triangle's hypotenuse: not within eps, not far from it
    base = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.3, 0.2], [-0.5, 0.1]])
    P = base.copy()
    ext = np.hypot(*(base - base.mean(axis=0)).T).max()
    P[2] = [0.0, 1.0 - 3 * eps_rel * ext]
    assert not decide(base[None], eps_rel)[2][0]
    assert decide(P[None], eps_rel)[2][0]
    # two maximal points at equal distances: the tie is decided in the robot's own frame
    tie = np.array([[0.0, 0.0], [0.0, 0.0], [2.0, 0.0], [2.0, 0.0], [1.0, 1.0]])
    assert decide(tie[None], 1e-9)[2][0]


# --- whole runs ---------------------------------------------------------------------------------------------


def _compare(spec, seeds):
    many = run_many(spec, seeds)
    batched = 0
    for a in many:
        b = run(dataclasses.replace(spec, seed=a.seed))
        da, db = a.to_dict(), b.to_dict()
        for k in ("engine", "wall_seconds", "distance", "final", "point", "parameters"):
            da.pop(k), db.pop(k)
        assert da == db, a.seed
        assert {**a.parameters, "engine": "-"} == {**b.parameters, "engine": "-"}
        assert math.isclose(a.distance, b.distance, rel_tol=1e-9, abs_tol=1e-12)
        np.testing.assert_allclose(a.final, b.final, rtol=0, atol=1e-12)
        if a.point is not None:
            np.testing.assert_allclose(a.point, b.point, rtol=0, atol=1e-12)
        batched += a.engine == "batched"
    return batched, many


@pytest.mark.parametrize("n,movement,init", [
    (11, "rigid", "disk"), (3, "rigid", "disk"), (2, "random", "disk"), (5, "random", "disk"),
    (7, "sigma", "disk"), (11, "random", "clusters"), (9, "rigid", "polygon"), (11, "rigid", "collinear"),
    (11, "rigid", "grid"), (4, "rigid", "bivalent"), (6, "random", "gathered"), (21, "rigid", "disk"),
])
def test_runs_agree_with_single_runs(n, movement, init):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gatherlab.ModelWarning)
        spec = RunSpec(n=n, movement=movement, init=init, seed=0)
        batched, many = _compare(spec, list(range(60)))
    assert [r.seed for r in many] == list(range(60))
    assert batched >= 45  # handed back only where unsure


@pytest.mark.parametrize("algorithm", ["centre-of-gravity", "weighted-centre-of-gravity", "centroid", "sec-centre",
                                       "gather-r2", "dieudonne-petit-repaired", "weber"])
@pytest.mark.parametrize("n,movement,init", [
    (11, "rigid", "disk"), (3, "rigid", "disk"), (2, "random", "disk"), (5, "random", "disk"),
    (7, "sigma", "disk"), (11, "random", "clusters"), (4, "rigid", "bivalent"), (6, "random", "gathered"),
])
def test_every_batched_path_agrees_with_single_runs(algorithm, n, movement, init):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gatherlab.ModelWarning)
        spec = RunSpec(n=n, movement=movement, init=init, seed=0, algorithm=algorithm, max_instants=300)
        batched, many = _compare(spec, list(range(30)))
    assert batched >= 20  # handed back only where unsure


@pytest.mark.parametrize("n,movement", [(11, "rigid"), (3, "rigid"), (2, "random"), (7, "sigma"), (10, "random")])
def test_gather_lines_batched_path_agrees_with_single_runs(n, movement):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gatherlab.ModelWarning)
        spec = RunSpec(n=n, movement=movement, init="collinear", seed=0, algorithm="gather-line", max_instants=300)
        batched, _ = _compare(spec, list(range(30)))
        assert batched >= 20
        towers = RunSpec(config=[(0, 0), (0, 0), (1, 0), (3, 0), (3, 0), (7, 0)], movement="random", seed=0,
                         algorithm="gather-line")
        batched, many = _compare(towers, list(range(20)))
    assert batched >= 15 and {r.outcome for r in many} == {"gathered"}


@pytest.mark.parametrize("n,movement,init", [(11, "rigid", "collinear"), (10, "random", "collinear"),
                                             (8, "sigma", "clusters"), (9, "random", "grid")])
def test_webers_batched_path_agrees_with_single_runs(n, movement, init):
    """weber: on a line (odd n: the median; even n: the median segment's midpoint),
    towers, a grid (an occupied optimal point); the positions to the bit (the
    batch's Weiszfeld iteration is the single engine's, sum for sum)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gatherlab.ModelWarning)
        spec = RunSpec(n=n, movement=movement, init=init, seed=0, algorithm="weber", max_instants=300)
        batched, many = _compare(spec, list(range(30)))
    assert batched >= 25
    for r in many:
        single = run(dataclasses.replace(spec, seed=r.seed))
        assert r.final == single.final and r.cases == single.cases
    if init == "collinear":
        assert {"line-even" if n % 2 == 0 else "line"} <= {c for r in many for c in r.cases}


@pytest.mark.parametrize("algorithm", ["sec-centre", "gather-r2", "dieudonne-petit"])
def test_a_sec_at_the_ends_of_the_float_range_is_handed_back(algorithm):
    # the SEC of triples sums products of three coordinates' differences: at 1e-121 they underflow quietly
    # (a review found the batch gathering in 3 instants where the single engine takes 19), at 1e95 they are
    # near overflow; those runs go to the single engine, a start of size 1e-80 stays in the batch
    start = [(-4.030177131717534, 6.284514811885606), (-8.161681157298063, 2.00201051931308),
             (4.571210536235892, -6.241978532667931), (-8.897067453338637, -4.500612641879238),
             (3.1486602975118517, 1.2453132556085599), (-6.998754733893277, -1.3473841839042565),
             (3.385945971490405, -1.5443065345974439)]
    for scale, engine in ((1e-121, "fast"), (1e-80, "batched"), (1e95, "fast")):
        spec = RunSpec(config=[(x * scale, y * scale) for x, y in start], algorithm=algorithm, movement="rigid",
                       seed=0)
        batched, many = _compare(spec, [0, 1])
        assert {r.engine for r in many} == {engine}, scale


def test_robots_a_rounding_apart_are_handed_back():
    # seeds where two robots' stops end one rounding apart in one engine and on one point in the other (the
    # single engine snaps points within eps together): the centre of the occupied points then differs, so the
    # batch must not decide them (before, seed 1044 gathered at 43 in the batch, ran out of precision at 40
    # alone)
    spec = RunSpec(n=6, movement="sigma", init="clusters", algorithm="centre-of-gravity", max_instants=300, seed=0)
    _compare(spec, [1037, 1044])


def test_the_repaired_rule_runs_in_the_batch():
    # a right triangle on the SEC, nobody inside: the repaired case, decided by the batched path
    for start, movement in (([(0, 0), (2, 0), (1, 1)], "rigid"), ([(0, 0), (0, 0), (2, 0), (2, 0), (1, 1), (1, 1)],
                                                                  "random")):
        spec = RunSpec(config=start, algorithm="dieudonne-petit-repaired", movement=movement, seed=0)
        batched, many = _compare(spec, list(range(12)))
        assert batched == 12 and all(r.cases[0] == "sec-no-inside-right" for r in many)


def test_a_run_whose_float_precision_runs_out_ends_in_the_batch():
    # the weighted centre of gravity converges without gathering: the precision guard ends its runs, as the
    # single engine ends them (before, the batch handed them all back)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gatherlab.ModelWarning)
        batched, many = _compare(RunSpec(n=11, movement="rigid", algorithm="weighted-centre-of-gravity", seed=0,
                                         max_instants=300), list(range(20)))
    assert batched == 20 and "float precision exhausted" in {r.outcome for r in many}


def test_outcomes_beyond_gathering_agree():
    # a budget that runs out, a bivalent start, a start given as points, seeds beyond the fast streams
    _compare(RunSpec(n=11, movement="sigma", sigma="1/1000", max_instants=3, seed=0), list(range(30)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gatherlab.ModelWarning)
        batched, many = _compare(RunSpec(n=6, init="bivalent", seed=0), list(range(10)))
    assert {r.outcome for r in many} == {"bivalent: impossible"} and batched == 10
    start = [(0, 0), (1, 0), (0, 1), (3, 3), (2, 5)]
    _compare(RunSpec(config=start, movement="rigid", seed=0), list(range(20)))
    big = [2**128, 2**130 + 5]
    many = run_many(RunSpec(n=5, movement="rigid", seed=0), big + [1])
    assert [r.seed for r in many] == big + [1] and [r.engine for r in many] == ["fast", "fast", "batched"]


def test_the_engine_reports_a_fixed_point_as_the_run_loop_does():
    # rules under which nobody ever moves: a whole epoch without a move is a cycle
    def still(P, rel_tol):
        B = len(P)
        return P.copy(), np.zeros(B, dtype=np.int8), np.zeros(B, dtype=bool), np.zeros(B)

    seeds = list(range(8))
    P0 = np.random.default_rng(0).random((8, 5, 2))
    res = run_batch(P0, decide=still, scheduler=RandomFairMany(5, 0.5, Lanes(seeds, 1)),
                    movement=make_stop_policy("rigid", None, 5, make_kernel("float"), 0),
                    stop_keys=np.zeros(8, dtype=np.uint64), rel_tol=1e-9, max_instants=1000)
    assert (res.outcome == CYCLE).all()
    for i, s in enumerate(seeds):  # the instant each epoch ends, from the scheduler alone
        sched = RandomFair(5, 0.5, np.random.default_rng(np.random.SeedSequence(s, spawn_key=(1,))))
        seen, t = set(), 0
        while len(seen) < 5:
            seen |= set(sched.active(t).tolist())
            t += 1
        assert res.instants[i] == t and res.epochs[i] == 1
    gathered = np.zeros((3, 4, 2))
    res = run_batch(gathered, decide=still, scheduler=RandomFairMany(4, 0.5, Lanes([0, 1, 2], 1)),
                    movement=make_stop_policy("rigid", None, 4, make_kernel("float"), 0),
                    stop_keys=np.zeros(3, dtype=np.uint64), rel_tol=1e-9, max_instants=1000)
    assert (res.outcome == GATHERED).all() and (res.instants == 0).all() and (res.epochs == 0).all()


@pytest.mark.parametrize("options,why", [
    (dict(arithmetic="exact"), "exact arithmetic"), (dict(scheduler="fsync"), "the fsync scheduler"),
    (dict(multiplicity="weak", force=True), "weak multiplicity"), (dict(engine="faithful"), "engine faithful"),
    (dict(algorithm="dp-restless"), "has no batched path"), (dict(check_claims=True), "check_claims"),
    (dict(timing="async"), "ASYNC"), (dict(n=65), "more than 64 robots"),
    (dict(tolerance=1e-14), "a tolerance below"),
])
def test_other_specs_run_alone(options, why):
    spec = RunSpec(**{"n": 5, "seed": 0, **options})
    assert why in batch_unavailable(spec)
    many = run_many(spec, [3, 4])
    assert [r.engine for r in many] == [run(dataclasses.replace(spec, seed=3)).engine] * 2
    assert many[0] == run(dataclasses.replace(spec, seed=3))


def test_simulate_many_api():
    rs = gatherlab.simulate_many([5, 2, 5], n=9, movement="rigid")
    assert [r.seed for r in rs] == [5, 2, 5] and {r.engine for r in rs} == {"batched"}
    assert rs[0].instants == rs[2].instants == gatherlab.simulate(n=9, movement="rigid", seed=5).instants
    alone = gatherlab.simulate_many([5], n=9, movement="rigid", batched=False)[0]
    assert alone.engine == "fast" and alone.instants == rs[0].instants
    assert gatherlab.simulate_many(seeds=[], n=9) == []
    for bad in (dict(seeds=3), dict(seeds=[1, -2]), dict(seeds=[1], seed=2), dict(seeds=[1], nn=3),
                dict(seeds=[1], batched="yes"), dict(seeds=[1], n=0)):
        with pytest.raises(GatherlabError):
            gatherlab.simulate_many(**bad)


# --- found by an independent review: each a case the batched engine once decided otherwise ---------------


def test_a_robot_between_two_on_one_ray_does_not_break_the_careful_move():
    # (5e-8, 0) is within eps of the segments of both robots on the unit circle: both are blocked, as the
    # per-robot rules say; the robot between them in angle is no reason to let the second one go
    cfg = [(0, 0), (0, 0), (5e-8, 0), (math.cos(2.5e-4), math.sin(2.5e-4)), (math.cos(5e-4), math.sin(5e-4))]
    for movement in ("rigid", "random"):
        faithful = [gatherlab.simulate(cfg, seed=s, movement=movement, engine="faithful") for s in range(6)]
        fast = [gatherlab.simulate(cfg, seed=s, movement=movement, engine="fast") for s in range(6)]
        many = gatherlab.simulate_many(range(6), config=cfg, movement=movement)
        for a, b, c in zip(faithful, fast, many):
            assert (a.instants, a.activations, a.case_instants) == (b.instants, b.activations, b.case_instants) \
                == (c.instants, c.activations, c.case_instants)


def test_a_robot_just_outside_a_diameters_circle_is_unsure():
    # Welzl with a tolerance may keep the diameter's circle; the circle of all three is another centre
    rng = np.random.default_rng(1)
    for _ in range(40):
        th, s = rng.uniform(0.2, 2.9), 1 + rng.choice([5e-10, -5e-10, 2e-9, 0.0])
        cfg = [(-1, 0), (1, 0), (math.cos(th) * s, math.sin(th) * s)]
        spec = RunSpec(config=cfg, movement="rigid", seed=0)
        _compare(spec, list(range(4)))
    spec = RunSpec(config=[(-1, 0), (1, 0), (0.9994125026543226, 0.03427318175584523)], movement="rigid", seed=0)
    _compare(spec, list(range(10)))


def test_positions_agree_to_rounding_at_a_large_tolerance():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", gatherlab.ModelWarning)
        _compare(RunSpec(n=4, init="polygon", tolerance=1e-3, seed=0), list(range(30)))
        _compare(RunSpec(n=7, tolerance=1e-3, seed=0), list(range(30)))


def test_a_tiny_p_is_refused_in_one_line():
    for p in (5e-324, 1e-300):
        with pytest.raises(GatherlabError, match="fairness bound"):
            gatherlab.simulate_many([0], n=5, p=p)
        with pytest.raises(GatherlabError, match="fairness bound"):
            gatherlab.simulate(n=5, p=p, seed=0)
    assert gatherlab.simulate(n=5, p=1e-300, fairness_bound=3, seed=0, max_instants=5).instants == 5
