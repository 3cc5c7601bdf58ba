"""Predicates on named degenerate fixtures, under both kernels."""
import math
from fractions import Fraction

import pytest
from hypothesis import given, settings, strategies as st

from gatherlab.errors import GatherlabError
from gatherlab.geometry.kernel import ExactKernel, FloatKernel, make_kernel, parse_number


def P(k, x, y):
    return k.point(x, y)


def test_orientation_and_collinear(kernel):
    k = kernel
    assert k.orientation(P(k, 0, 0), P(k, 1, 0), P(k, 0, 1)) == 1
    assert k.orientation(P(k, 0, 0), P(k, 0, 1), P(k, 1, 0)) == -1
    assert k.orientation(P(k, 0, 0), P(k, 1, 1), P(k, 3, 3)) == 0
    assert k.orientation(P(k, 0, 0), P(k, 0, 0), P(k, 3, 3)) == 0


@pytest.mark.parametrize("p, expected", [
    ((0, 0), True), ((4, 0), True), ((2, 0), True),  # both ends and the middle
    ((5, 0), False), ((-1, 0), False), ((2, 1), False),
])
def test_on_closed_segment(kernel, p, expected):
    k = kernel
    assert k.on_segment(P(k, *p), P(k, 0, 0), P(k, 4, 0)) is expected


def test_on_degenerate_segment(kernel):
    k = kernel
    assert k.on_segment(P(k, 1, 1), P(k, 1, 1), P(k, 1, 1))
    assert not k.on_segment(P(k, 1, 2), P(k, 1, 1), P(k, 1, 1))


def test_in_circle(kernel):
    k = kernel
    c, r2 = P(k, 0, 0), k.num(25)
    assert k.in_circle(P(k, 3, 4), c, r2) == 0
    assert k.in_circle(P(k, 3, 3), c, r2) == -1
    assert k.in_circle(P(k, 4, 4), c, r2) == 1


def test_circumcentre(kernel):
    k = kernel
    c = k.circumcentre(P(k, 0, 0), P(k, 4, 0), P(k, 0, 2))
    assert k.same(c, P(k, 2, 1))
    assert k.circumcentre(P(k, 0, 0), P(k, 1, 1), P(k, 2, 2)) is None


def test_float_tolerance_is_relative_to_extent():
    k = FloatKernel(1e-9).scaled([(0.0, 0.0), (2000.0, 0.0)])
    assert k.eps == pytest.approx(1e-6)  # 1e-9 times the distance 1000 from the centroid
    assert k.same((1.0, 1.0), (1.0 + 5e-7, 1.0))
    assert not k.same((1.0, 1.0), (1.0 + 5e-6, 1.0))
    assert k.orientation((0.0, 0.0), (1000.0, 0.0), (500.0, 5e-7)) == 0
    assert k.orientation((0.0, 0.0), (1000.0, 0.0), (500.0, 5e-6)) == 1
    # an unscaled float kernel has no tolerance at all
    assert not FloatKernel(1e-9).same((1.0, 1.0), (1.0 + 1e-15, 1.0))


def test_exact_kernel_is_exact_where_floats_are_not():
    k = ExactKernel()
    third = Fraction(1, 3)
    a, b = k.point(0, 0), k.point(3, 1)
    assert k.on_segment((third * 3, third), a, b)
    assert not k.on_segment((Fraction(1), third + Fraction(1, 10**30)), a, b)


@pytest.mark.parametrize("text, value", [("-3/4", Fraction(-3, 4)), ("2", Fraction(2)),
                                         ("0.1", Fraction(1, 10)), (3, Fraction(3))])
def test_parse_number(text, value):
    assert parse_number(text) == value


@pytest.mark.parametrize("bad", ["nan", "inf", "abc", "1/0", float("nan"), float("inf"), None, True, [1]])
def test_parse_number_rejects(bad):
    with pytest.raises(GatherlabError):
        parse_number(bad)


def test_make_kernel_suggests():
    with pytest.raises(GatherlabError, match="did you mean 'exact'"):
        make_kernel("exakt")


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.floats(allow_nan=False, allow_infinity=False), st.floats(allow_nan=False,
                                                                                      allow_infinity=False)),
                min_size=1, max_size=20))
def test_to_outputs_is_to_output_of_each_coordinate(points):
    """A run's positions written in one conversion are each coordinate's output, as Python's numbers
    (-0.0 and the largest floats included); the exact kernel writes each coordinate's exact text."""
    fk, ek = FloatKernel(1e-9), ExactKernel()
    out = fk.to_outputs(points)
    assert out == [[fk.to_output(x), fk.to_output(y)] for x, y in points]
    assert all(type(v) is float and math.copysign(1, v) == math.copysign(1, w)
               for row, p in zip(out, points) for v, w in zip(row, p))
    exact = [(Fraction(x), Fraction(y)) for x, y in points]
    assert ek.to_outputs(exact) == [[ek.to_output(x), ek.to_output(y)] for x, y in exact]
    with pytest.raises(ValueError):  # a row that is not a pair is refused, as each coordinate's conversion refuses it
        fk.to_outputs([(1.0, 2.0, 3.0), (4.0, 5.0, 6.0)])
