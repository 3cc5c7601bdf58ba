"""Similarity frames: how a disoriented robot sees the plane.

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

FRAME_POLICIES = {
    "random": "a fresh random frame (rotation, scale, mirror) at every activation",
    "fixed": "one random frame per robot for the whole run (origin follows the robot)",
    "chirality": "a fresh random frame at every activation, never mirrored",
    "global": "the global axes and unit (origin at the robot); for debugging",
}


@dataclass(frozen=True)
class Frame:
    """The map between the global frame and one robot's local frame."""

    origin: Point
    cos: object
    sin: object
    scale: object
    mirror: bool

    def to_local(self, p: Point) -> Point:
        dx = p[0] - self.origin[0]
        dy = p[1] - self.origin[1]
        if self.mirror:
            dy = -dy
        c, s, k = self.cos, self.sin, self.scale
        return (k * (c * dx - s * dy), k * (s * dx + c * dy))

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


def frame_parameters(key: int, t: int, robots, *, mirror_allowed: bool = True):
    """The rational frames of ``robots`` at instant ``t``, vectorized:
    arrays (cos numerator, sin numerator, common denominator, scale numerator / 16,
    mirror). A Pythagorean triple of two integers ``1 <= v < u <= 24``, turned into
    any quadrant; scale ``k/16`` for ``k`` in 1..64."""
    import numpy as np

    from ..engine.streams import draws, uniform_int

    robots = np.asarray(robots, dtype=np.int64)
    u = uniform_int(key, t, robots, 0, 2, 24)
    v = (draws(key, t, robots, 1) % (u - 1).astype(np.uint64)).astype(np.int64) + 1
    bits = draws(key, t, robots, 2)
    a, b, c = u * u - v * v, 2 * u * v, u * u + v * v
    swap = (bits & np.uint64(1)).astype(bool)
    a, b = np.where(swap, b, a), np.where(swap, a, b)
    a = np.where(bits & np.uint64(2), -a, a)
    b = np.where(bits & np.uint64(4), -b, b)
    mirror = ((bits & np.uint64(8)) != 0) & mirror_allowed
    scale = uniform_int(key, t, robots, 3, 1, 64)
    return a, b, c, scale, mirror


class FrameSource:
    """Hands each activated robot its frame under one of :data:`FRAME_POLICIES`.

    A random frame is a pure function of (run key, instant, robot): the same for
    the faithful and the fast engine. ``fixed`` frames depend on the robot only.
    """

    def __init__(self, policy: str, n: int, kernel, rng):
        if policy not in FRAME_POLICIES:
            from ..errors import GatherlabError, suggest

            raise GatherlabError(f"unknown frame policy {suggest(policy, FRAME_POLICIES)}")
        self.policy = policy
        self.kernel = kernel
        self.key = int(rng.integers(0, 2**63)) if rng is not None else 0

    def parameters(self, t: int, robots):
        """Vectorized :func:`frame_parameters` for this policy (fast engine)."""
        return frame_parameters(self.key, -1 if self.policy == "fixed" else t, robots,
                                mirror_allowed=self.policy in ("random", "fixed"))

    def frame(self, robot: int, position: Point, t: int = 0) -> Frame:
        if self.policy == "global":
            return identity_frame(position, self.kernel)
        a, b, c, k, m = (x[0] for x in self.parameters(t, [robot]))
        f = Frame(position, Fraction(int(a), int(c)), Fraction(int(b), int(c)), Fraction(int(k), 16), bool(m))
        return f.converted(self.kernel).at(position)
