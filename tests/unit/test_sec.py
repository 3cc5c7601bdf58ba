"""The SEC against a brute force, under both kernels, and its checker."""
import random
from fractions import Fraction

import pytest
from hypothesis import given, settings

from gatherlab.geometry.hull import convex_hull, on_hull, point_in_hull
from gatherlab.geometry.sec import (Circle, boundary_points, brute_force_sec, is_enclosing,
                                    is_minimal, smallest_enclosing_circle)
from tests.strategies import configurations

DEGENERATE = {
    "single point": [(0, 0)],
    "two points": [(0, 0), (2, 0)],
    "duplicates": [(0, 0), (0, 0), (2, 2), (2, 2)],
    "collinear": [(0, 0), (1, 0), (3, 0), (7, 0)],
    "square (co-circular)": [(0, 0), (2, 0), (2, 2), (0, 2)],
    "right triangle": [(0, 0), (4, 0), (0, 4)],
    "obtuse triangle": [(0, 0), (10, 0), (5, 1)],
    "point at centre": [(-2, 0), (2, 0), (0, 0), (0, 2)],
}


def pts(k, raw):
    return [k.point(x, y) for x, y in raw]


@pytest.mark.parametrize("name", DEGENERATE)
def test_degenerate_fixtures(kernel, name):
    p = pts(kernel, DEGENERATE[name])
    c = smallest_enclosing_circle(p, kernel.scaled(p))
    k = kernel.scaled(p)
    assert is_enclosing(c, p, k) and is_minimal(c, p, k)
    b = brute_force_sec(p, k)
    assert k.same(c.centre, b.centre) and k.compare_sq(c.r2, b.r2) == 0


def test_exact_values():
    from gatherlab.geometry.kernel import ExactKernel
    k = ExactKernel()
    c = smallest_enclosing_circle(pts(k, [(0, 0), (10, 0), (5, 1)]), k)
    assert c.centre == (5, 0) and c.r2 == 25
    c = smallest_enclosing_circle(pts(k, [(0, 0), (4, 0), (1, 3)]), k)
    assert c.centre == (2, 1) and c.r2 == 5


@settings(max_examples=150, deadline=None)
@given(configurations(max_size=8))
def test_sec_matches_brute_force_exact(raw):
    from gatherlab.geometry.kernel import ExactKernel
    k = ExactKernel()
    p = pts(k, raw)
    c = smallest_enclosing_circle(p, k, seed=len(raw))
    b = brute_force_sec(p, k)
    assert c.centre == b.centre and c.r2 == b.r2
    assert is_enclosing(c, p, k) and is_minimal(c, p, k)
    assert set(c.support) <= set(p)


@settings(max_examples=100, deadline=None)
@given(configurations(max_size=8))
def test_sec_float_follows_exact(raw):
    from gatherlab.geometry.kernel import ExactKernel, FloatKernel
    e = smallest_enclosing_circle(pts(ExactKernel(), raw), ExactKernel())
    fp = pts(FloatKernel(), raw)
    fk = FloatKernel(1e-9).scaled(fp)
    f = smallest_enclosing_circle(fp, fk)
    assert abs(f.centre[0] - float(e.centre[0])) <= 1e-7 and abs(f.centre[1] - float(e.centre[1])) <= 1e-7
    assert abs(f.r2 ** 0.5 - float(e.r2) ** 0.5) <= 1e-7
    assert is_minimal(f, fp, fk)


def test_random_large_sets_against_brute_force(kernel):
    rng = random.Random(5)
    for trial in range(30):
        raw = [(Fraction(rng.randint(-50, 50), 7), Fraction(rng.randint(-50, 50), 3))
               for _ in range(rng.randint(1, 14))]
        p = pts(kernel, raw)
        k = kernel.scaled(p)
        c, b = smallest_enclosing_circle(p, k, seed=trial), brute_force_sec(p, k)
        assert k.same(c.centre, b.centre) and k.compare_sq(c.r2, b.r2) == 0


def test_checker_rejects_wrong_circles(kernel):
    """Quality: the checker is not a rubber stamp."""
    k = kernel
    p = pts(k, [(0, 0), (4, 0), (0, 4)])
    good = smallest_enclosing_circle(p, k)
    too_big = Circle(good.centre, good.r2 * 2, good.support)
    too_small = Circle(good.centre, good.r2 / 2, good.support)
    off_centre = Circle(k.point(1, 1), k.num(10), ())  # encloses, but not minimal
    assert is_enclosing(too_big, p, k) and not is_minimal(too_big, p, k)
    assert not is_enclosing(too_small, p, k) and not is_minimal(too_small, p, k)
    assert is_enclosing(off_centre, p, k) and not is_minimal(off_centre, p, k)


def test_boundary_points(kernel):
    k = kernel
    p = pts(k, [(-2, 0), (2, 0), (0, 0), (0, 2), (1, 1)])
    c = smallest_enclosing_circle(p, k.scaled(p))
    on = boundary_points(c, p, k.scaled(p))
    assert sorted(on) == sorted(pts(k, [(-2, 0), (2, 0), (0, 2)]))


@settings(max_examples=100, deadline=None)
@given(configurations(max_size=9))
def test_hull_vertices_are_exactly_the_extreme_points(raw):
    from gatherlab.geometry.kernel import ExactKernel
    k = ExactKernel()
    p = list(dict.fromkeys(pts(k, raw)))
    hull = convex_hull(p, k)
    for q in p:
        others = [r for r in p if r != q]
        # a vertex is a point outside the hull of the others
        assert (q in hull) == (not others or not point_in_hull(q, others, k))
        assert point_in_hull(q, p, k)
        if q in hull:
            assert on_hull(q, p, k)
