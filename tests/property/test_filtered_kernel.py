"""The exact kernel's float-filtered predicates give the answers of the plain
rational ones, on the inputs where a filter is most likely to be wrong: exactly
collinear and co-circular points, duplicates, huge and tiny magnitudes, and
points a hair off a line or a circle."""
from fractions import Fraction

from hypothesis import given, settings
from hypothesis import strategies as st

from gatherlab.geometry.hull import convex_hull, on_hull
from gatherlab.geometry.kernel import ExactKernel, PlainExactKernel
from gatherlab.geometry.sec import smallest_enclosing_circle
from tests.strategies import point, rational_frames

FILTERED, PLAIN = ExactKernel(), PlainExactKernel()
# magnitudes from 2^-600 to 2^600: the filters' range guards are crossed both ways
scale = st.integers(-600, 600).map(lambda e: Fraction(2) ** e) | st.fractions(
    min_value=Fraction(1, 10**6), max_value=10**6, max_denominator=10**6).filter(lambda s: s > 0)
hair = st.integers(1, 40).map(lambda e: Fraction(1, 2**e * 3))


def _scaled(p, s):
    return (p[0] * s, p[1] * s)


@st.composite
def triples(draw):
    """Three points, often collinear (or duplicated), sometimes a hair off it."""
    a, b = draw(point), draw(point)
    kind = draw(st.sampled_from(["free", "collinear", "duplicate", "near"]))
    if kind == "free":
        c = draw(point)
    elif kind == "duplicate":
        c = draw(st.sampled_from([a, b]))
    else:
        t = draw(st.fractions(min_value=-3, max_value=3, max_denominator=50))
        c = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
        if kind == "near":
            c = (c[0], c[1] + draw(hair))
    s = draw(scale)
    return _scaled(a, s), _scaled(b, s), _scaled(c, s)


@settings(max_examples=400, deadline=None)
@given(triples())
def test_orientation(t):
    a, b, c = t
    assert FILTERED.orientation(a, b, c) == PLAIN.orientation(a, b, c)


@st.composite
def circle_cases(draw):
    """A point exactly on, or a hair off, a circle through rational points."""
    c = draw(point)
    # (3, 4, 5)-style rational points of the circle of radius r around c
    u, v = draw(st.integers(1, 20)), draw(st.integers(0, 20))
    r = draw(st.fractions(min_value=Fraction(1, 64), max_value=64, max_denominator=64).filter(lambda x: x > 0))
    k = u * u + v * v
    p = (c[0] + r * Fraction(u * u - v * v, k), c[1] + r * Fraction(2 * u * v, k))
    off = draw(st.sampled_from([0, 0, 1, -1])) * draw(hair)
    p = (p[0] + off, p[1])
    s = draw(scale)
    return _scaled(p, s), _scaled(c, s), r * r * s * s


@settings(max_examples=400, deadline=None)
@given(circle_cases())
def test_in_circle(case):
    p, c, r2 = case
    assert FILTERED.in_circle(p, c, r2) == PLAIN.in_circle(p, c, r2)


def _fl(p):
    try:
        return (p[0].numerator / p[0].denominator, p[1].numerator / p[1].denominator)
    except OverflowError:
        return (float("inf"), float("inf"))


@settings(max_examples=300, deadline=None)
@given(st.lists(circle_cases(), min_size=1, max_size=6), st.data())
def test_all_in_circle(cases, data):
    # several points on or a hair off one circle (the first case's), the others scattered
    _, c, r2 = cases[0]
    pts = [p for p, _, _ in cases] + data.draw(st.lists(st.tuples(
        st.sampled_from([p for p, _, _ in cases]), hair).map(lambda t: (t[0][0] - t[1], t[0][1])), max_size=3))
    floats = [_fl(p) for p in pts]
    assert FILTERED.all_in_circle(pts, floats, c, r2) == all(PLAIN.in_circle(p, c, r2) <= 0 for p in pts)
    assert PLAIN.all_in_circle(pts, floats, c, r2) == all(PLAIN.in_circle(p, c, r2) <= 0 for p in pts)


@settings(max_examples=300, deadline=None)
@given(st.fractions(max_denominator=10**9), st.sampled_from([0, 0, 1, -1]), hair, scale)
def test_compare_sq(s, sign, h, k):
    s = abs(s) * k
    t = s + sign * h * k
    assert FILTERED.compare_sq(s, t) == PLAIN.compare_sq(s, t)


@st.composite
def point_sets(draw):
    """Points of a small grid (collinear and co-circular everywhere), repeated, scaled."""
    pts = draw(st.lists(st.tuples(st.integers(-3, 3), st.integers(-3, 3)), min_size=1, max_size=10))
    s = draw(scale)
    return [(Fraction(x) * s, Fraction(y) * s) for x, y in pts]


@settings(max_examples=200, deadline=None)
@given(point_sets())
def test_constructions_built_on_the_predicates(pts):
    """The hull, the SEC and on-hull answers are the same with either kernel."""
    assert convex_hull(pts, FILTERED) == convex_hull(pts, PLAIN)
    a, b = smallest_enclosing_circle(pts, FILTERED), smallest_enclosing_circle(pts, PLAIN)
    assert (a.centre, a.r2) == (b.centre, b.r2)
    assert [on_hull(p, pts, FILTERED) for p in pts] == [on_hull(p, pts, PLAIN) for p in pts]


def test_the_filter_decides_in_floats_when_it_can():
    """Not a stub: a clear case never reaches the rational fallback."""
    import gatherlab.geometry.kernel as kernel

    calls = []
    original = kernel._exact_orientation
    kernel._exact_orientation = lambda *a: calls.append(a) or original(*a)
    try:
        F = Fraction
        assert FILTERED.orientation((F(0), F(0)), (F(1, 3), F(0)), (F(0), F(1, 7))) == 1
        assert not calls
        assert FILTERED.orientation((F(0), F(0)), (F(1, 3), F(0)), (F(2, 3), F(0))) == 0
        assert calls  # an exact zero: decided on the rationals
    finally:
        kernel._exact_orientation = original


@st.composite
def sec_sets(draw):
    """More than three points, often co-circular (integer points of one circle),
    duplicated and scaled: where a float-guided SEC would pick a wrong support."""
    ring = [(5, 0), (4, 3), (3, 4), (0, 5), (-3, 4), (-4, 3), (-5, 0), (-4, -3), (-3, -4), (0, -5), (3, -4),
            (4, -3), (0, 0), (1, 1), (-2, 1)]
    pts = draw(st.lists(st.sampled_from(ring) | st.tuples(st.integers(-6, 6), st.integers(-6, 6)),
                        min_size=4, max_size=14))
    s = draw(scale)
    shift = draw(point)
    return [(Fraction(x) * s + shift[0], Fraction(y) * s + shift[1]) for x, y in pts]


@settings(max_examples=300, deadline=None)
@given(sec_sets())
def test_the_float_guided_sec_is_exact_welzl_s(pts):
    from gatherlab.geometry.sec import _welzl

    guided = smallest_enclosing_circle(pts, FILTERED)
    plain = _welzl(list(dict.fromkeys(pts)), PLAIN)
    assert (guided.centre, guided.r2) == (plain.centre, plain.r2)


@settings(max_examples=300, deadline=None)
@given(rational_frames(), point, point)
def test_the_exact_frame_change_is_the_generic_one(frame, p, q):
    import dataclasses
    import pickle

    fresh = dataclasses.replace(frame)
    for pt in (p, q):  # the second through the frame's cached integers
        dx, dy = pt[0] - frame.origin[0], pt[1] - frame.origin[1]
        if frame.mirror:
            dy = -dy
        c, s, k = frame.cos, frame.sin, frame.scale
        assert frame.to_local(pt) == (k * (c * dx - s * dy), k * (s * dx + c * dy))
    # the cache is not part of the frame's value
    assert frame == fresh and hash(frame) == hash(fresh) and pickle.loads(pickle.dumps(frame)) == fresh
    assert frame.at(q).to_local(q) == (0, 0)
