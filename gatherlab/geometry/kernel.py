"""Geometry kernels: the predicates and constructions every algorithm uses.

As in CGAL, predicates (decisions that must be right) are separated from
constructions (new points), and distances are compared squared. Two kernels share
one interface:

* :class:`ExactKernel` computes on :class:`fractions.Fraction`; every predicate is
  exact. The SEC centre of rational points is rational (a midpoint or a
  circumcentre), so the whole of Algorithm 1 stays rational.
* :class:`FloatKernel` computes on Python floats. Its equality predicates (same
  point, on a circle, on a segment, collinear, equal distances) accept an error of
  ``eps = rel_tol * extent``, where ``extent`` is the largest distance from the
  centroid of the points the kernel was :meth:`~FloatKernel.scaled` to. A kernel that was
  never scaled has ``eps = 0`` and is exact on its (float) inputs.

Points are plain ``(x, y)`` tuples of the kernel's number type.

>>> k = ExactKernel()
>>> k.circumcentre(k.point(0, 0), k.point(2, 0), k.point(0, 2))
(Fraction(1, 1), Fraction(1, 1))
>>> f = FloatKernel(rel_tol=1e-9).scaled([(0.0, 0.0), (1.0, 0.0)])
>>> f.same((0.5, 0.0), (0.5 + 1e-12, 0.0))
True
"""
from __future__ import annotations

import math
import sys
from fractions import Fraction
from typing import Iterable, Sequence

import numpy as np

from ..errors import GatherlabError, suggest
from ..inputs import MAX_DIGITS, parse_number  # noqa: F401  (re-exported: the one number parser)

Point = tuple  # (x, y) of the kernel's number type


#: A relative tolerance beyond this makes points a thousandth of the configuration
#: apart "the same": the predicates would no longer be the model's.
MAX_TOLERANCE = 1e-3


class _Common:
    """Constructions and predicates written once for both number types."""

    name: str
    exact: bool

    def to_outputs(self, points) -> list:
        """``[[to_output(x), to_output(y)], ...]`` of points."""
        out = self.to_output
        return [[out(x), out(y)] for x, y in points]

    def num(self, x):  # pragma: no cover - overridden
        raise NotImplementedError

    def point(self, x, y) -> Point:
        return (self.num(x), self.num(y))

    # -- constructions -------------------------------------------------------
    @staticmethod
    def sq_dist(a: Point, b: Point):
        dx = a[0] - b[0]
        dy = a[1] - b[1]
        return dx * dx + dy * dy

    def midpoint(self, a: Point, b: Point) -> Point:
        half = self.num(1) / 2
        return ((a[0] + b[0]) * half, (a[1] + b[1]) * half)

    def circumcentre(self, a: Point, b: Point, c: Point) -> Point | None:
        """Centre of the circle through a, b, c; None when they are collinear."""
        bx, by = b[0] - a[0], b[1] - a[1]
        cx, cy = c[0] - a[0], c[1] - a[1]
        d = 2 * (bx * cy - by * cx)
        if self.orientation(a, b, c) == 0 or d == 0:
            return None
        b2 = bx * bx + by * by
        c2 = cx * cx + cy * cy
        ux = (cy * b2 - by * c2) / d
        uy = (bx * c2 - cx * b2) / d
        return (a[0] + ux, a[1] + uy)

    @staticmethod
    def interpolate(q: Point, d: Point, lam) -> Point:
        """q + lam (d - q); lam = 1 returns d itself, so full moves land exactly."""
        if lam == 1:
            return d
        return (q[0] + lam * (d[0] - q[0]), q[1] + lam * (d[1] - q[1]))

    # -- predicates built on the primitive ones -----------------------------
    def on_segment(self, p: Point, a: Point, b: Point) -> bool:
        """p lies on the closed segment [a, b] (a == b: p is that point)."""
        if self.same(a, b):
            return self.same(p, a)
        if self.orientation(a, b, p) != 0:
            return False
        # Collinear: p between a and b, both ends included.
        dot = (p[0] - a[0]) * (b[0] - a[0]) + (p[1] - a[1]) * (b[1] - a[1])
        ab2 = self.sq_dist(a, b)
        return self._nonneg(dot, ab2) and self._nonneg(ab2 - dot, ab2)

    def in_circle(self, p: Point, centre: Point, r2) -> int:
        """-1 strictly inside, 0 on, +1 strictly outside the circle (centre, r2)."""
        return self.compare_sq(self.sq_dist(p, centre), r2)

    def all_in_circle(self, points, floats, centre: Point, r2) -> bool:
        """Whether every point is inside or on the circle (``floats``: the points
        rounded to floats, for the kernels that filter)."""
        return all(self.in_circle(p, centre, r2) <= 0 for p in points)

    def lex_key(self, p: Point):
        return (p[0], p[1])


class ExactKernel(_Common):
    """Predicates and constructions on rationals: every decision is exact."""

    name = "exact"
    exact = True
    eps = 0

    def num(self, x) -> Fraction:
        return x if isinstance(x, Fraction) else parse_number(x)

    def scaled(self, points: Iterable[Point]) -> "ExactKernel":
        return self

    def same(self, a: Point, b: Point) -> bool:
        return a[0] == b[0] and a[1] == b[1]

    # The predicates are filtered, in the manner of CGAL's filtered kernel: the
    # expression is evaluated in floats with a proven bound on its error, and
    # only when the float value is within the bound of 0 is it evaluated on the
    # rationals. The answer is the exact one either way (PlainExactKernel, which
    # always computes exactly, is the reference the tests compare with).
    @staticmethod
    def orientation(a: Point, b: Point, c: Point) -> int:
        """+1 if a, b, c turn counter-clockwise, -1 clockwise, 0 collinear."""
        try:
            ax, ay, bx, by, cx, cy = (_f(a[0]), _f(a[1]), _f(b[0]), _f(b[1]), _f(c[0]), _f(c[1]))
        except OverflowError:
            return _exact_orientation(a, b, c)
        m = max(abs(ax), abs(ay), abs(bx), abs(by), abs(cx), abs(cy))
        if _LO < m < _HI:
            v = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
            if abs(v) > _ORIENT_ERR * m * m:
                return 1 if v > 0 else -1
        return _exact_orientation(a, b, c)

    @staticmethod
    def compare_sq(s, t) -> int:
        """Compare two squared distances: -1, 0 or +1."""
        try:
            fs, ft = _f(s), _f(t)
        except OverflowError:
            return (s > t) - (s < t)
        big = max(abs(fs), abs(ft))
        if _LO2 < big < _HI2 and abs(fs - ft) > _CMP_ERR * big:
            return 1 if fs > ft else -1
        return (s > t) - (s < t)

    def in_circle(self, p: Point, centre: Point, r2) -> int:
        """-1 strictly inside, 0 on, +1 strictly outside the circle (centre, r2)."""
        try:
            px, py, cx, cy, fr = _f(p[0]), _f(p[1]), _f(centre[0]), _f(centre[1]), _f(r2)
        except OverflowError:
            return _exact_in_circle(p, centre, r2)
        m = max(abs(px), abs(py), abs(cx), abs(cy))
        if _LO < m < _HI and abs(fr) < _HI2:
            dx, dy = px - cx, py - cy
            v = dx * dx + dy * dy - fr
            if abs(v) > _CIRCLE_ERR * (m * m + abs(fr)):
                return 1 if v > 0 else -1
        return _exact_in_circle(p, centre, r2)

    def all_in_circle(self, points, floats, centre: Point, r2) -> bool:
        """``in_circle(p) <= 0`` for every point, filtered as ``in_circle`` is,
        with the centre and radius rounded once and the points' floats given
        (each the float nearest to its coordinate)."""
        try:
            cx, cy, fr = _f(centre[0]), _f(centre[1]), _f(r2)
        except OverflowError:
            return _Common.all_in_circle(self, points, floats, centre, r2)
        mc = max(abs(cx), abs(cy))
        if not (mc < _HI and abs(fr) < _HI2):
            return _Common.all_in_circle(self, points, floats, centre, r2)
        for p, (px, py) in zip(points, floats):
            m = max(abs(px), abs(py), mc)
            if _LO < m < _HI:
                dx, dy = px - cx, py - cy
                v = dx * dx + dy * dy - fr
                if abs(v) > _CIRCLE_ERR * (m * m + abs(fr)):
                    if v > 0:
                        return False
                    continue
            if _exact_in_circle(p, centre, r2) > 0:
                return False
        return True

    @staticmethod
    def _nonneg(v, _ab2) -> bool:
        return v >= 0

    def to_output(self, x) -> str:
        """A coordinate as the exact string users read and files carry."""
        return exact_str(x)


class PlainExactKernel(ExactKernel):
    """The exact kernel without its float filters: every predicate computed on
    the rationals. The reference the filtered predicates are tested against."""

    name = "exact"

    @staticmethod
    def orientation(a: Point, b: Point, c: Point) -> int:
        return _exact_orientation(a, b, c)

    @staticmethod
    def compare_sq(s, t) -> int:
        return (s > t) - (s < t)

    def in_circle(self, p: Point, centre: Point, r2) -> int:
        return _Common.in_circle(self, p, centre, r2)

    def all_in_circle(self, points, floats, centre: Point, r2) -> bool:
        return _Common.all_in_circle(self, points, floats, centre, r2)


# -- the float filters' error bounds ------------------------------------------------
# Each rational input is rounded once to the nearest float (relative error at
# most u = 2^-53). With m the largest input magnitude, a difference of two inputs
# is within 4 u m of the exact one, and the orientation determinant, two
# products of such differences subtracted, within 48 u m²; in_circle's
# (dx² + dy²) - r2 within 48 u m² + 2 u |r2|; compare_sq within 3 u max(|s|, |t|).
# The bounds used are larger (64 u, 4 u). Magnitudes are kept far from overflow
# and from the subnormal range, where the relative error bound of a float fails;
# outside it the exact expression decides.
_U = 2.0 ** -53
_ORIENT_ERR = 64 * _U
_CIRCLE_ERR = 64 * _U
_CMP_ERR = 4 * _U
_LO, _HI = 1e-140, 1e140      # coordinates: their squares stay normal floats
_LO2, _HI2 = 1e-280, 1e280    # squared distances


def _f(x) -> float:
    """The float nearest to a rational (an int or a Fraction): correctly rounded."""
    return x.numerator / x.denominator


def _exact_orientation(a: Point, b: Point, c: Point) -> int:
    """The orientation on integers: each difference of rationals as an
    unreduced numerator over a positive denominator (no gcd is taken)."""
    an0, ad0, an1, ad1 = a[0].numerator, a[0].denominator, a[1].numerator, a[1].denominator
    bn0, bd0, bn1, bd1 = b[0].numerator, b[0].denominator, b[1].numerator, b[1].denominator
    cn0, cd0, cn1, cd1 = c[0].numerator, c[0].denominator, c[1].numerator, c[1].denominator
    p1, q1 = bn0 * ad0 - an0 * bd0, bd0 * ad0  # b.x - a.x
    p2, q2 = cn1 * ad1 - an1 * cd1, cd1 * ad1  # c.y - a.y
    p3, q3 = bn1 * ad1 - an1 * bd1, bd1 * ad1  # b.y - a.y
    p4, q4 = cn0 * ad0 - an0 * cd0, cd0 * ad0  # c.x - a.x
    v = p1 * p2 * q3 * q4 - p3 * p4 * q1 * q2
    return (v > 0) - (v < 0)


def _exact_in_circle(p: Point, centre: Point, r2) -> int:
    """sign(|p - centre|² - r2) on integers."""
    pn0, pd0, pn1, pd1 = p[0].numerator, p[0].denominator, p[1].numerator, p[1].denominator
    cn0, cd0, cn1, cd1 = centre[0].numerator, centre[0].denominator, centre[1].numerator, centre[1].denominator
    x, q = pn0 * cd0 - cn0 * pd0, pd0 * cd0
    y, t = pn1 * cd1 - cn1 * pd1, pd1 * cd1
    q2, t2 = q * q, t * t
    v = (x * x * t2 + y * y * q2) * r2.denominator - r2.numerator * q2 * t2
    return (v > 0) - (v < 0)


class FloatKernel(_Common):
    """Float predicates with the explicit tolerance ``eps = rel_tol * extent``.

    Parameters
    ----------
    rel_tol:
        Relative tolerance; the absolute one is ``rel_tol`` times the extent
        (largest distance from the centroid) of the points given to :meth:`scaled`.
    """

    name = "float"
    exact = False

    def __init__(self, rel_tol: float = 1e-9, eps: float = 0.0):
        if isinstance(rel_tol, bool) or not isinstance(rel_tol, (int, float)) or not 0 <= rel_tol <= MAX_TOLERANCE:
            raise GatherlabError(f"tolerance must be a number from 0 to {MAX_TOLERANCE:g} (a relative tolerance), "
                                 f"got {rel_tol!r}")
        self.rel_tol = float(rel_tol)
        self.eps = float(eps)

    def __repr__(self) -> str:
        return f"FloatKernel(rel_tol={self.rel_tol!r}, eps={self.eps!r})"

    def num(self, x) -> float:
        if isinstance(x, float):
            return x
        if isinstance(x, (int, Fraction)) and not isinstance(x, bool):
            return float(x)
        return float(parse_number(x))

    def scaled(self, points: Iterable[Point]) -> "FloatKernel":
        """This kernel with its tolerance bound to the extent of ``points``."""
        return FloatKernel(self.rel_tol, self.rel_tol * extent(points))

    def same(self, a: Point, b: Point) -> bool:
        return self.sq_dist(a, b) <= self.eps * self.eps

    def orientation(self, a: Point, b: Point, c: Point) -> int:
        """Sign of the turn a -> b -> c; 0 when c is within eps of line ab
        (or a and b coincide within eps)."""
        ab = math.hypot(b[0] - a[0], b[1] - a[1])
        v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        if ab <= self.eps or abs(v) <= self.eps * ab:
            return 0
        return 1 if v > 0 else -1

    def compare_sq(self, s, t) -> int:
        """Compare squared distances through their roots, within eps."""
        d = math.sqrt(max(s, 0.0)) - math.sqrt(max(t, 0.0))
        if abs(d) <= self.eps:
            return 0
        return 1 if d > 0 else -1

    def _nonneg(self, v, ab2) -> bool:
        # v is a dot product with (b - a): compare its projection with eps.
        return v >= -self.eps * math.sqrt(ab2)

    def to_output(self, x) -> float:
        return float(x)

    def to_outputs(self, points) -> list:
        """``[[to_output(x), to_output(y)], ...]`` of points, in one conversion (anything but
        an (n, 2) array of numbers: each coordinate, as the base class converts it)."""
        try:
            a = np.asarray(points, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            a = None
        if a is None or a.ndim != 2 or a.shape[1] != 2:
            return super().to_outputs(points)
        return a.tolist()


def exact_str(x: Fraction) -> str:
    """``str`` of a rational of any size (Python caps int-to-str at 4300 digits)."""
    try:
        return str(x)
    except ValueError:
        limit = sys.get_int_max_str_digits()
        sys.set_int_max_str_digits(0)
        try:
            return str(x)
        finally:
            sys.set_int_max_str_digits(limit)


def extent(points: Iterable[Point]) -> float:
    """The size that float tolerances are relative to: the largest distance of a
    point from the centroid of the points (0 for none or one point).

    It is invariant under rotation and reflection and scales with the unit, so a
    robot's view and the global configuration get the same relative tolerance.
    """
    pts = [(float(p[0]), float(p[1])) for p in points]
    if len(pts) < 2:
        return 0.0
    cx = math.fsum(p[0] for p in pts) / len(pts)
    cy = math.fsum(p[1] for p in pts) / len(pts)
    return max(math.hypot(x - cx, y - cy) for x, y in pts)


KERNELS = ("exact", "float")


def make_kernel(arithmetic: str, *, tolerance: float = 1e-9):
    """The kernel for ``--arithmetic exact|float``."""
    if arithmetic == "exact":
        return ExactKernel()
    if arithmetic == "float":
        return FloatKernel(tolerance)
    raise GatherlabError(f"unknown arithmetic {suggest(arithmetic, KERNELS)}")


def as_points(kernel, pairs: Sequence) -> list[Point]:
    return [kernel.point(x, y) for x, y in pairs]
