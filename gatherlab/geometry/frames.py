"""Similarity frames: how a disoriented robot sees the plane (the geometry of it;
which frame a robot gets is :mod:`gatherlab.model.frames`).

A robot's local frame has its origin at the robot, axes turned by an angle, its
own unit of length, and possibly a mirrored y axis (no common chirality):

    local = scale * R(theta) * M * (global - origin)

Rotations are drawn with a rational cosine and sine, ``(a/c, b/c)`` for a
Pythagorean triple ``a^2 + b^2 = c^2``, and scales are rational, so in exact mode a
frame and its inverse are exact and a destination mapped back is the very point
the robot meant. Float mode uses the same frames converted to floats, so the two
arithmetics see the same views.

>>> from fractions import Fraction as F
>>> f = Frame(origin=(F(1), F(2)), cos=F(3, 5), sin=F(4, 5), scale=F(2), mirror=True)
>>> p = (F(7, 3), F(-1, 2))
>>> f.to_global(f.to_local(p)) == p
True
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

Point = tuple


@dataclass(frozen=True)
class Frame:
    """The map between the global frame and one robot's local frame."""

    origin: Point
    cos: object
    sin: object
    scale: object
    mirror: bool

    def to_local(self, p: Point) -> Point:
        if type(p[0]) is Fraction and type(self.cos) is Fraction:
            return self._to_local_exact(p)
        dx = p[0] - self.origin[0]
        dy = p[1] - self.origin[1]
        if self.mirror:
            dy = -dy
        c, s, k = self.cos, self.sin, self.scale
        return (k * (c * dx - s * dy), k * (s * dx + c * dy))

    def _to_local_exact(self, p: Point) -> Point:
        """``to_local`` on rationals: the same numbers, each coordinate built as one
        fraction of integers (one gcd) instead of eight operations of Fractions;
        the frame's own integers are worked out once per frame."""
        try:
            oxn, oxd, oyn, oyd, cc, ss, dd, mirror = self.__dict__["_exact"]
        except KeyError:
            oxn, oxd, oyn, oyd, cc, ss, dd, mirror = self._exact_constants()
        px, py = p
        pxn, pxd, pyn, pyd = px.numerator, px.denominator, py.numerator, py.denominator
        a, b = pxn * oxd - oxn * pxd, pxd * oxd
        e, f = pyn * oyd - oyn * pyd, pyd * oyd
        if mirror:
            e = -e
        af, eb = a * f, e * b
        den = dd * b * f
        return (Fraction(cc * af - ss * eb, den), Fraction(ss * af + cc * eb, den))

    def _exact_constants(self) -> tuple:
        ox, oy = Fraction(self.origin[0]), Fraction(self.origin[1])
        c, s, k = Fraction(self.cos), Fraction(self.sin), Fraction(self.scale)
        # x = k (c dx - s dy), y = k (s dx + c dy), over one common denominator
        cc = c.numerator * s.denominator * k.numerator
        ss = s.numerator * c.denominator * k.numerator
        dd = c.denominator * s.denominator * k.denominator
        out = (ox.numerator, ox.denominator, oy.numerator, oy.denominator, cc, ss, dd, self.mirror)
        self.__dict__["_exact"] = out  # a cache on a frozen frame: not part of its value
        return out

    def to_global(self, p: Point) -> Point:
        c, s = self.cos, self.sin
        x = p[0] / self.scale
        y = p[1] / self.scale
        dx, dy = c * x + s * y, -s * x + c * y
        if self.mirror:
            dy = -dy
        return (self.origin[0] + dx, self.origin[1] + dy)

    def at(self, origin: Point) -> "Frame":
        """The same axes and unit, centred elsewhere (a robot that moved)."""
        return Frame(origin, self.cos, self.sin, self.scale, self.mirror)

    def converted(self, kernel) -> "Frame":
        """The frame with its numbers in the kernel's type."""
        n = kernel.num
        return Frame(tuple(map(n, self.origin)), n(self.cos), n(self.sin), n(self.scale), self.mirror)


def identity_frame(origin: Point, kernel) -> Frame:
    return Frame(origin, kernel.num(1), kernel.num(0), kernel.num(1), False)
