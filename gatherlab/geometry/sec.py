"""The smallest enclosing circle (SEC) with its support points and a checker.

:func:`smallest_enclosing_circle` is Welzl's randomized incremental algorithm
(expected linear time) in its iterative form. The SEC is unique, so the random
order only changes the running time; a fixed internal seed keeps runs
reproducible. :func:`is_enclosing` and :func:`is_minimal` check any circle: a
circle enclosing the points is the SEC exactly when its centre lies in the convex
hull of the points on it (for two points on it: their midpoint).

>>> from gatherlab.geometry.kernel import ExactKernel
>>> k = ExactKernel()
>>> c = smallest_enclosing_circle([k.point(0, 0), k.point(4, 0), k.point(1, 1)], k)
>>> c.centre, c.r2
((Fraction(2, 1), Fraction(0, 1)), Fraction(4, 1))
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass
from itertools import combinations
from typing import Sequence

from .hull import point_in_hull

Point = tuple


@dataclass(frozen=True)
class Circle:
    """A circle by its centre and squared radius, with the points defining it."""

    centre: Point
    r2: object
    support: tuple[Point, ...]


def _circle1(p: Point, k) -> Circle:
    return Circle(p, k.num(0), (p,))


def _circle2(p: Point, q: Point, k) -> Circle:
    c = k.midpoint(p, q)
    return Circle(c, k.sq_dist(c, p), (p, q))


def _circle3(p: Point, q: Point, r: Point, k) -> Circle:
    c = k.circumcentre(p, q, r)
    if c is None:
        # Collinear support can only come from float round-off: the SEC of
        # three collinear points is the circle on their farthest pair.
        a, b = max(combinations((p, q, r), 2), key=lambda ab: k.sq_dist(*ab))
        return _circle2(a, b, k)
    return Circle(c, k.sq_dist(c, p), (p, q, r))


def smallest_enclosing_circle(points: Sequence[Point], kernel, *, seed: int = 0) -> Circle:
    """The SEC of a non-empty set of points (duplicates are ignored).

    On an exact kernel the circle is first looked for in floats: Welzl's
    algorithm on the points rounded to floats names two or three support points,
    their circle is built exactly, and it is taken only if it is proven, exactly,
    to be the SEC (every point inside or on it, and its centre in the hull of its
    support: for two points, their midpoint). The SEC is unique, so this is the
    circle exact Welzl finds; when the proof fails (near-degenerate points),
    exact Welzl decides."""
    pts = list(dict.fromkeys(points))
    if not pts:
        raise ValueError("the smallest enclosing circle of no point is undefined")
    random.Random(seed).shuffle(pts)
    k = kernel
    if k.exact and len(pts) > 3:
        guided = _float_guided(pts, k)
        if guided is not None:
            return guided
    return _welzl(pts, k)


def _float_guided(pts: list, k) -> Circle | None:
    try:
        fl = [(p[0].numerator / p[0].denominator, p[1].numerator / p[1].denominator) for p in pts]
    except (OverflowError, AttributeError):
        return None
    try:
        support = _float_support(fl)
    except (OverflowError, ZeroDivisionError):  # out of the float range: exact Welzl
        return None
    if support is None:
        return None
    sup = [pts[i] for i in support]
    if len(sup) == 2:
        c = _circle2(sup[0], sup[1], k)
    else:
        centre = k.circumcentre(*sup)
        if centre is None:
            return None
        c = Circle(centre, k.sq_dist(centre, sup[0]), tuple(sup))
        o = k.orientation
        a, b, d = sup
        turn = o(a, b, d)
        # the centre in the closed triangle of its support: the circle is minimal
        if turn == 0 or any(o(x, y, centre) * turn < 0 for x, y in ((a, b), (b, d), (d, a))):
            return None
    return c if k.all_in_circle(pts, fl, c.centre, c.r2) else None


def _float_support(fl: list) -> list[int] | None:
    """Indices of the support of the SEC of float points (Welzl in floats, with a
    relative slack so that round-off does not loop), or None."""
    def circ2(i, j):
        (ax, ay), (bx, by) = fl[i], fl[j]
        cx, cy = (ax + bx) / 2, (ay + by) / 2
        return cx, cy, (ax - cx) ** 2 + (ay - cy) ** 2, [i, j]

    def circ3(i, j, m):
        (ax, ay), (bx, by), (cx, cy) = fl[i], fl[j], fl[m]
        bx, by, cx, cy = bx - ax, by - ay, cx - ax, cy - ay
        d = 2 * (bx * cy - by * cx)
        if d == 0:
            return None
        b2, c2 = bx * bx + by * by, cx * cx + cy * cy
        ux, uy = (cy * b2 - by * c2) / d, (bx * c2 - cx * b2) / d
        return ax + ux, ay + uy, ux * ux + uy * uy, [i, j, m]

    def outside(i, c):
        x, y = fl[i]
        return (x - c[0]) ** 2 + (y - c[1]) ** 2 > c[2] * (1 + 1e-10) + 1e-300

    c = (fl[0][0], fl[0][1], 0.0, [0])
    for i in range(1, len(fl)):
        if not outside(i, c):
            continue
        c = (fl[i][0], fl[i][1], 0.0, [i])
        for j in range(i):
            if not outside(j, c):
                continue
            c = circ2(i, j)
            for m in range(j):
                if outside(m, c):
                    c3 = circ3(i, j, m)
                    if c3 is None:
                        return None
                    c = c3
    if len(c[3]) < 2 or not all(math.isfinite(v) for v in c[:3]):
        return None
    return c[3]


def _welzl(pts: list, k) -> Circle:
    c = _circle1(pts[0], k)
    for i in range(1, len(pts)):
        p = pts[i]
        if k.in_circle(p, c.centre, c.r2) <= 0:
            continue
        c = _circle1(p, k)
        for j in range(i):
            q = pts[j]
            if k.in_circle(q, c.centre, c.r2) <= 0:
                continue
            c = _circle2(p, q, k)
            for m in range(j):
                r = pts[m]
                if k.in_circle(r, c.centre, c.r2) > 0:
                    c = _circle3(p, q, r, k)
    return c


def boundary_points(circle: Circle, points: Sequence[Point], kernel) -> list[Point]:
    """The points on the circle (the paper's ``SEC ∩ P``)."""
    return [p for p in points if kernel.in_circle(p, circle.centre, circle.r2) == 0]


def is_enclosing(circle: Circle, points: Sequence[Point], kernel) -> bool:
    """Every point is inside or on the circle."""
    return all(kernel.in_circle(p, circle.centre, circle.r2) <= 0 for p in points)


def is_minimal(circle: Circle, points: Sequence[Point], kernel) -> bool:
    """The circle encloses the points and no smaller circle does.

    Certificate: the centre lies in the convex hull of the points on the circle.
    """
    if not is_enclosing(circle, points, kernel):
        return False
    on = list(dict.fromkeys(boundary_points(circle, points, kernel)))
    if not on:
        return False
    if len(on) == 1:
        return kernel.compare_sq(circle.r2, kernel.num(0)) == 0
    return point_in_hull(circle.centre, on, kernel)


def brute_force_sec(points: Sequence[Point], kernel) -> Circle:
    """The SEC by trying every pair and triple: O(n^4), for tests only."""
    pts = list(dict.fromkeys(points))
    if len(pts) == 1:
        return _circle1(pts[0], kernel)
    best = None
    candidates = [_circle2(p, q, kernel) for p, q in combinations(pts, 2)]
    for p, q, r in combinations(pts, 3):
        if kernel.circumcentre(p, q, r) is not None:
            candidates.append(_circle3(p, q, r, kernel))
    for c in candidates:
        if is_enclosing(c, pts, kernel) and (best is None or kernel.compare_sq(c.r2, best.r2) < 0):
            best = c
    return best
