"""The fast and faithful engines give the same executions.

Same seed: the same activations, the same frames and the same stop draws (all
counter-based), so the same case sequence, outcome, instants and epochs, and
positions equal within the float tolerance (exactly equal in exact arithmetic).
Degenerate starts are included: the hunt's shapes (co-located, collinear,
co-circular, lopsided, ties between the two maximal points, robots at the centre).
"""
import numpy as np
import pytest

import gatherlab
from gatherlab.experiments.generators import GENERATORS
from gatherlab.search.starts import SHAPES, hunt_start


def same(a, b, tol):
    assert (a.outcome, a.cases, a.case_instants, a.instants, a.epochs, a.activations) == (
        b.outcome, b.cases, b.case_instants, b.instants, b.epochs, b.activations)
    if tol == 0:
        assert a.final == b.final
        return
    for (x, y), (u, v) in zip(a.final, b.final):
        assert abs(x - u) <= tol and abs(y - v) <= tol


@pytest.mark.parametrize("init", sorted(GENERATORS))
@pytest.mark.parametrize("movement", ["rigid", "sigma", "random"])
@pytest.mark.filterwarnings("ignore:n = .* is even")
def test_float_engines_agree_on_generated_starts(init, movement):
    for scheduler in ("fsync", "random", "round-robin"):
        for n, seed in [(5, 0), (9, 1), (12, 2), (21, 3)]:
            kw = dict(n=n, init=init, seed=seed, scheduler=scheduler, movement=movement,
                      **({"sigma": "0.05"} if movement != "rigid" else {}))
            same(gatherlab.simulate(engine="faithful", **kw), gatherlab.simulate(engine="fast", **kw), 1e-9)


@pytest.mark.parametrize("shape", sorted(SHAPES))
@pytest.mark.parametrize("arithmetic", ["float", "exact"])
@pytest.mark.filterwarnings("ignore:n = .* is even")
def test_engines_agree_on_degenerate_starts(shape, arithmetic):
    rng = np.random.default_rng(7)
    for i in range(6):
        start = hunt_start(shape, [5, 7, 8, 9, 11, 6][i], rng)
        for frames in ("random", "fixed", "chirality", "global"):
            movement = ["sigma", "random", "rigid"][i % 3]
            kw = dict(seed=i, scheduler=["random", "fsync", "round-robin"][i % 3], movement=movement,
                      arithmetic=arithmetic, frames=frames, max_instants=3000,
                      **({"sigma": "1/8"} if movement != "rigid" else {}),
                      **({"max_bits": 1024} if arithmetic == "exact" else {}))
            a = gatherlab.simulate(start, engine="faithful", **kw)
            b = gatherlab.simulate(start, engine="fast", **kw)
            same(a, b, 0 if arithmetic == "exact" else 1e-9)


def test_ties_are_decided_in_each_robots_own_frame():
    """Robots equidistant from the two maximal points: the fast engine must follow
    each robot's own frame, as the faithful one does."""
    start = [(0, 0), (0, 0), (4, 0), (4, 0)] + [(2, y) for y in (1, 2, 3, -1, -2)]
    outs = set()
    for seed in range(12):
        kw = dict(seed=seed, scheduler="fsync", movement="rigid", frames="random")
        a, b = gatherlab.simulate(start, engine="faithful", **kw), gatherlab.simulate(start, engine="fast", **kw)
        same(a, b, 1e-12)
        outs.add(tuple(a.point))
    assert len(outs) > 1  # different frames, different tie choices, different gathering points


def test_engine_selection_and_errors():
    r = gatherlab.simulate(n=7, seed=0)
    assert r.engine == "fast" and r.parameters["engine"] == "fast"
    assert gatherlab.simulate(n=7, seed=0, check_claims=True).engine == "faithful"
    assert gatherlab.simulate(n=7, seed=0, algorithm="sec-centre").engine == "fast"
    # a test variant has no vectorized path (none is inherited)
    assert gatherlab.simulate(n=7, seed=0, algorithm="dp-halfway").engine == "faithful"
    with pytest.raises(gatherlab.GatherlabError, match="no fast engine"):
        gatherlab.simulate(n=7, seed=0, algorithm="dp-restless", engine="fast")
    with pytest.raises(gatherlab.GatherlabError, match="did you mean 'fast'"):
        gatherlab.simulate(n=7, seed=0, engine="fats")


FIELD = ["gather-r2", "centre-of-gravity", "weighted-centre-of-gravity", "sec-centre", "centroid",
         "dieudonne-petit-repaired"]


@pytest.mark.parametrize("algorithm", FIELD)
@pytest.mark.parametrize("arithmetic", ["float", "exact"])
@pytest.mark.filterwarnings("ignore:n = .* is even")
def test_every_vectorized_path_gives_its_rules_executions(algorithm, arithmetic):
    """Each algorithm of the field: its vectorized path against its per-robot rules,
    on the hunt's degenerate shapes and on generated starts."""
    rng = np.random.default_rng(11)
    starts = [hunt_start(shape, [5, 7, 8, 9, 6, 3][i % 6], rng) for i, shape in enumerate(sorted(SHAPES))]
    starts += [[(1, 1), (0, 1), (0, 2)], [(0, 0), (4, 0), (1, 2), (2, 1)], [(0, 0), (0, 0), (4, 0), (4, 0), (1, 1)]]
    for i, start in enumerate(starts):
        movement = ["rigid", "sigma", "random"][i % 3]
        kw = dict(seed=i, scheduler=["round-robin", "fsync", "random"][i % 3], movement=movement,
                  arithmetic=arithmetic, frames=["random", "chirality"][i % 2], algorithm=algorithm,
                  max_instants=150 if arithmetic == "exact" else 2000,
                  **({"sigma": "1/8"} if movement != "rigid" else {}),
                  **({"max_bits": 768} if arithmetic == "exact" else {}))
        a = gatherlab.simulate(start, engine="faithful", **kw)
        b = gatherlab.simulate(start, engine="fast", **kw)
        assert b.engine == "fast"
        same(a, b, 0 if arithmetic == "exact" else 1e-9)


@pytest.mark.parametrize("arithmetic", ["float", "exact"])
@pytest.mark.filterwarnings("ignore:n = .* is even")
def test_gather_lines_vectorized_path_gives_its_rules_executions(arithmetic):
    """gather-line: its vectorized path against its per-robot rules, from starts on
    a line (towers, three points, the generic rule with an occupied centre or not)."""
    rng = np.random.default_rng(5)
    starts = [[(0, 0), (1, 0), (3, 0)], [(0, 0), (0, 0), (2, 0), (5, 0)], [(0, 0), (1, 1), (2, 2), (4, 4), (8, 8)],
              [(0, 0), (2, 0), (4, 0), (4, 0), (6, 0), (9, 0)], [(-3, 1), (0, 1), (0, 1), (7, 1)]]
    starts += [[(int(x), 2 * int(x) + 1) for x in rng.integers(-9, 10, size=k)] for k in (3, 5, 7, 9)]
    for i, start in enumerate(starts):
        movement = ["rigid", "sigma", "random"][i % 3]
        kw = dict(seed=i, scheduler=["round-robin", "fsync", "random"][i % 3], movement=movement,
                  arithmetic=arithmetic, frames=["random", "chirality"][i % 2], algorithm="gather-line",
                  max_instants=150 if arithmetic == "exact" else 2000,
                  **({"sigma": "1/8"} if movement != "rigid" else {}),
                  **({"max_bits": 768} if arithmetic == "exact" else {}))
        a = gatherlab.simulate(start, engine="faithful", **kw)
        b = gatherlab.simulate(start, engine="fast", **kw)
        assert b.engine == "fast" and a.engine == "faithful"
        same(a, b, 0 if arithmetic == "exact" else 1e-9)


@pytest.mark.filterwarnings("ignore:n = .* is even")
def test_webers_vectorized_path_gives_its_rules_executions():
    """weber (float only): its vectorized path (the Weber point once per
    configuration, in the global frame) against its per-robot rules (once per
    robot, in its own frame): starts off a line (Weiszfeld's iteration, an optimal
    occupied point), on a line (odd and even n: the median, the even median's
    midpoint), a tower of half the robots, and the hunt's shapes."""
    rng = np.random.default_rng(3)
    starts = [hunt_start(shape, [5, 7, 8, 9, 6, 3][i % 6], rng) for i, shape in enumerate(sorted(SHAPES))]
    starts += [[(0, 0), (1, 0), (-0.9, 0.1)], [(0, 0), (1, 1), (2, 2), (5, 5), (9, 9)],
               [(0, 0), (1, 0), (3, 0), (7, 0)], [(0, 0), (0, 0), (0, 0), (4, 0), (1, 3), (-2, 5)],
               [(int(x), int(y)) for x, y in rng.integers(-9, 10, size=(8, 2))]]
    cases = set()
    for i, start in enumerate(starts):
        movement = ["rigid", "sigma", "random"][i % 3]
        kw = dict(seed=i, scheduler=["round-robin", "fsync", "random"][i % 3], movement=movement,
                  frames=["random", "chirality"][i % 2], algorithm="weber", max_instants=2000,
                  **({"sigma": "1/8"} if movement != "rigid" else {}))
        a = gatherlab.simulate(start, engine="faithful", **kw)
        b = gatherlab.simulate(start, engine="fast", **kw)
        assert (a.engine, b.engine) == ("faithful", "fast")
        same(a, b, 1e-9)
        cases |= set(a.cases)
    assert {"weiszfeld", "tower", "line", "line-even"} <= cases


@pytest.mark.parametrize("pairs", [None, 0])
def test_a_stop_near_another_robot_is_snapped_as_the_faithful_engine_snaps_it(pairs, monkeypatch):
    """A stop short of its destination within eps of another robot's destination,
    of a robot that stays or of an earlier stop is that point, in the fast engine
    as in the faithful one (a review found seed 388910 below: the fast engine left
    robots 1 and 4 a rounding apart at instant 21, ran 39 instants where the
    faithful engine runs 48). ``pairs=0``: the spatial hash the fast engine uses
    for many robots."""
    from gatherlab.engine.backends import VectorBackend

    if pairs is not None:
        monkeypatch.setattr(VectorBackend, "SNAP_PAIRS", pairs)
    o = dict(algorithm="gather-r2", n=5, init="clusters", movement="sigma", sigma="1/8", tolerance=1e-12,
             max_instants=50)
    a = gatherlab.simulate(seed=388910, engine="faithful", **o)
    b = gatherlab.simulate(seed=388910, engine="fast", **o)
    same(a, b, 1e-12)
    assert a.instants == 48
    for seed in range(6):
        kw = dict(n=9, init="clusters", movement="random", seed=seed, max_instants=300)
        same(gatherlab.simulate(engine="faithful", **kw), gatherlab.simulate(engine="fast", **kw), 1e-9)


@pytest.mark.parametrize("screen", ["always", "never"])
def test_the_snap_of_many_stops_is_the_snap_of_few(screen, monkeypatch):
    """The fast engine's two ways of snapping stops (a table of stops × points for
    few robots; points sorted by x, or the faithful engine's spatial hash, for
    many) give the same stops, on lattices where stops fall within eps of
    destinations, of robots that stay and of each other; with the screen that
    skips the table when no stop is near anything, and without it."""
    from gatherlab.engine.backends import VectorBackend

    monkeypatch.setattr(VectorBackend, "SNAP_SCREEN", 0 if screen == "always" else 1 << 62)
    table = VectorBackend.SNAP_PAIRS
    rng = np.random.default_rng(0)
    snapped = 0
    for _ in range(300):
        n = int(rng.integers(2, 40))
        P = np.round(rng.random((n, 2)) * 8) / 8
        k = int(rng.integers(1, n + 1))
        active = np.sort(rng.choice(n, k, replace=False))
        dest = np.round(rng.random((k, 2)) * 8) / 8
        lam = rng.choice([1.0, 0.5, 0.25], k)
        stop = np.where((lam == 1)[:, None], dest, P[active] + lam[:, None] * (dest - P[active]))
        stop += rng.choice([0.0, 1e-12, 3e-10], (k, 1))
        few = stop.copy()
        VectorBackend._snap_stops(P, active, dest, few, lam != 1, 1e-9)
        monkeypatch.setattr(VectorBackend, "SNAP_PAIRS", 0)
        many = stop.copy()
        VectorBackend._snap_stops(P, active, dest, many, lam != 1, 1e-9)
        monkeypatch.setattr(VectorBackend, "SNAP_PAIRS", table)
        assert np.array_equal(few, many)
        snapped += int((few != stop).any())
    assert snapped > 50


def test_a_robot_within_a_huge_sigma_of_its_destination_reaches_it_on_the_fast_engine_too():
    """σ = 1e300 and a robot 3.75e-9 from its destination: it is not short, so it arrives. The fast
    engine once divided σ by that distance for every robot (1e300 / 3.75e-9 overflows) and ended the run
    'float range exceeded' at instant 0; it divides only for the robots that stop short, and the run is
    the faithful engine's (found by a review)."""
    start = [[-1, 0], [1, 0], [0, -1], [0, 1], [3.75e-9, 0]]
    kw = dict(algorithm="centre-of-gravity", scheduler="fsync", movement="sigma", sigma="1e300", seed=1)
    a, b = gatherlab.simulate(start, engine="faithful", **kw), gatherlab.simulate(start, engine="fast", **kw)
    assert (b.engine, b.outcome.value, b.instants) == ("fast", a.outcome.value, a.instants) == ("fast", "gathered", 1)
    assert max(abs(x - y) for x, y in zip(a.point, b.point)) < 1e-12  # (each engine's own rounding of the centre)
