"""Pactole's gathering at the Weber point (``gatherW_pgm``,
gatherlab/algorithms/weber.py): the exact cases (a line's median, a tower of half
the robots, the optimality test at an occupied point) and Weiszfeld's iteration
against Weber points known in closed form, its stated error bound, frame
independence within the float tolerance, and runs of its proved model."""
import math
from fractions import Fraction as F

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gatherlab
from gatherlab.algorithms.base import capabilities, get_algorithm
from gatherlab.algorithms.weber import _resultant, _sum_in_order, _sum_pairwise, weber_target, weiszfeld, weiszfeld_many
from gatherlab.errors import GatherlabError
from gatherlab.geometry.frames import Frame
from gatherlab.geometry.hull import on_one_line
from gatherlab.geometry.kernel import ExactKernel, FloatKernel
from gatherlab.model.configuration import Configuration
from gatherlab.model.view import sense

ALG = get_algorithm("weber")
FK = FloatKernel()


def target(points, counts, k=FK):
    case, t, bound = weber_target(points, counts, k.scaled(points))
    return case, (points[t] if isinstance(t, int) else t), bound


def test_on_a_line_the_median_exactly():
    pts = [(F(0), F(0)), (F(1), F(1)), (F(5), F(5))]
    assert target(pts, [1, 1, 1], ExactKernel()) == ("line", (1, 1), 0.0)
    assert target(pts, [3, 1, 1], ExactKernel()) == ("line", (0, 0), 0.0)
    # an even median segment: its midpoint (the axiom allows any of its points)
    assert target(pts, [1, 1, 2], ExactKernel()) == ("line-even", (3, 3), 0.0)


def test_a_tower_of_half_the_robots_is_the_weber_point_exactly():
    pts = [(F(0), F(0)), (F(4), F(0)), (F(0), F(3)), (F(-2), F(-7))]
    assert target(pts, [3, 1, 1, 1], ExactKernel()) == ("tower", (0, 0), 0.0)


def test_the_optimality_test_at_an_occupied_point():
    # an angle of at least 120 degrees at a vertex: that vertex is the Weber point
    pts = [(0.0, 0.0), (1.0, 0.0), (-0.9, 0.1)]
    assert target(pts, [1, 1, 1])[:2] == ("tower", (0.0, 0.0))
    # the centre of an equilateral triangle, occupied: the resultant there is 0
    h = math.sqrt(3) / 2
    pts = [(1.0, 0.0), (-0.5, h), (-0.5, -h), (0.0, 0.0)]
    assert target(pts, [1, 1, 1, 1])[:2] == ("tower", (0.0, 0.0))


def test_weiszfeld_finds_the_fermat_point_within_its_bound():
    """The triangle (0, 0), (1, 0), (0, 1): its Fermat point is (t, t), t = (3 - √3)/6."""
    pts = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)]
    case, (x, y), bound = target(pts, [1, 1, 1])
    t = (3 - math.sqrt(3)) / 6
    assert case == "weiszfeld" and abs(x - t) < 1e-9 and abs(y - t) < 1e-9
    f = lambda p: sum(math.dist(p, q) for q in pts)  # noqa: E731
    assert -1e-15 <= f((x, y)) - f((t, t)) <= bound + 1e-15 and bound < 1e-10


def test_weiszfeld_at_a_data_point_moves_on_or_stays_where_it_is_optimal():
    """Vardi and Zhang's step: the iteration starts at the centre of gravity, here
    exactly the data point (1, 1) (plain Weiszfeld would divide by zero there).
    The resultant of the other points there is about 0.3675: a weight of 0.2 is
    not optimal, and the iterate leaves it; a weight of 0.5 is, and it stays."""
    P = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 3.0], [1.0, 1.0]])
    y, g, _ = weiszfeld(P, np.array([1.0, 1.0, 1.0, 0.2]))
    assert g <= 1e-12 * 3.2 and not np.allclose(y, [1.0, 1.0])
    y, g, it = weiszfeld(P, np.array([1.0, 1.0, 1.0, 0.5]))
    assert (y == [1.0, 1.0]).all() and g == 0.0 and it == 1


def test_exact_arithmetic_is_refused():
    assert capabilities(ALG).float_only
    with pytest.raises(GatherlabError, match="runs in float arithmetic"):
        gatherlab.simulate(n=5, algorithm="weber", arithmetic="exact", seed=1)


points = st.lists(st.tuples(st.integers(-20, 20), st.integers(-20, 20)), min_size=3, max_size=7, unique=True)
angles = st.floats(0, 2 * math.pi)


@settings(max_examples=150, deadline=None)
@given(points, st.lists(st.integers(1, 3), min_size=7, max_size=7), angles, st.floats(0.25, 4), st.booleans(),
       angles, st.floats(0.25, 4), st.booleans())
def test_the_target_is_the_same_in_every_frame_within_the_tolerance(raw, ks, a1, s1, m1, a2, s2, m2):
    config = Configuration(tuple((float(x), float(y)) for (x, y), k in zip(raw, ks) for _ in range(k)))
    extent = max(math.dist(p, q) for p in config.positions for q in config.positions)
    for robot in range(config.n):
        seen = []
        for a, s, m in ((a1, s1, m1), (a2, s2, m2)):
            frame = Frame(config.positions[robot], math.cos(a), math.sin(a), s, m)
            v, _ = sense(config, robot, frame, "strong")
            d = ALG.compute(v, FK)
            local = v.points[d.target] if isinstance(d.target, int) else d.target
            seen.append(frame.to_global(local))
        assert math.dist(*seen) <= 1e-6 * extent, seen


def test_it_gathers_in_its_proved_model():
    """Flexible ASYNC (non-rigid moves, σ > 0), fair, no robot moving at the start."""
    for seed in range(4):
        r = gatherlab.simulate(n=7, algorithm="weber", timing="async", movement="random", sigma="1/100", seed=seed,
                               max_instants=3000)
        assert r.gathered, (seed, r.outcome)


# -- the batched path: Weiszfeld's iteration for many sets, to the bit --------------------------------------------


@pytest.mark.parametrize("m", [1, 2, 3, 7, 8, 9, 11, 16, 17, 64, 129, 200])
@pytest.mark.parametrize("columns", [1, 2, 3, 5, 63, 64, 200])
def test_the_batched_sums_are_in_numpys_orders(m, columns):
    """The batched iteration keeps weiszfeld()'s sums to the bit only if numpy sums
    in the orders weber._sum_in_order and weber._sum_pairwise state: term after
    term for the vectors over the points, pairwise for m numbers in a row. A
    numpy that sums otherwise fails here (and the batch's bitwise tests with it)."""
    rng = np.random.default_rng(m * 1000 + columns)
    a = rng.standard_normal((m, columns)) * np.exp(rng.uniform(-8, 8, (m, columns)))
    seq = a[0].copy()
    for i in range(1, m):
        seq = seq + a[i]
    assert np.array_equal(_sum_in_order(np.ascontiguousarray(a)), seq)
    rows = np.array([np.ascontiguousarray(a[:, j]).sum() for j in range(columns)])
    assert np.array_equal(_sum_pairwise(a), rows)
    vectors = np.stack([a, a[::-1]], axis=2)  # (m, columns, 2): weiszfeld's (m, 2) sums, one column at a time
    assert np.array_equal(np.array([vectors[:, j].sum(axis=0) for j in range(columns)]).T,
                          np.stack([seq, _sum_in_order(np.ascontiguousarray(a[::-1]))]))


@settings(max_examples=60, deadline=None)
@given(st.integers(3, 13), st.integers(1, 40), st.integers(0, 2**32 - 1), st.booleans())
def test_weiszfeld_for_many_sets_is_weiszfeld_to_the_bit(m, sets, seed, lattice):
    """weiszfeld_many (the batched engine's) gives every set the very point
    weiszfeld gives it: the same iterates, the same stop (on a lattice, iterates
    meet data points: Vardi and Zhang's step)."""
    rng = np.random.default_rng(seed)
    P = rng.standard_normal((sets, m, 2))
    if lattice:
        P = np.round(P * 3) / 3
    w = rng.integers(1, 4, (sets, m)).astype(float)
    # the sets weber_target iterates on: distinct points, not on a line, no optimal data point
    keep = [i for i in range(sets) if len({tuple(p) for p in P[i].tolist()}) == m
            and not on_one_line([tuple(p) for p in P[i].tolist()], FK.scaled(P[i].tolist()))
            and min(_resultant(P[i], w[i], j) - w[i, j] for j in range(m)) > 1e-9 * w[i].sum()]
    if not keep:
        return
    P, w = P[keep], w[keep]
    one = np.array([weiszfeld(P[i], w[i])[0] for i in range(len(P))])
    assert np.array_equal(weiszfeld_many(P, w), one)


def test_the_batched_path_hands_back_a_point_near_the_line():
    """A point off the line by about the tolerance: the line test could go either
    way in the single engine's numbers, so the batch does not decide the run."""
    from gatherlab.experiments.batch import run_many
    from gatherlab.experiments.runspec import RunSpec

    base = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (4.0, 0.0), (5.0, 0.0)]
    for off, batched in ((0.0, True), (3e-9, False), (1e-3, True)):
        spec = RunSpec(config=[*base[:2], (2.0, off), *base[3:]], algorithm="weber", movement="rigid", seed=0)
        runs = run_many(spec, [0, 1, 2])
        assert [r.engine == "batched" for r in runs] == [batched] * 3, off
        assert [r.to_dict()["outcome"] for r in runs] == [gatherlab.simulate(
            [*base[:2], (2.0, off), *base[3:]], algorithm="weber", movement="rigid", seed=s).outcome for s in range(3)]
