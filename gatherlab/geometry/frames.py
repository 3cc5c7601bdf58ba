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


def random_rational_frame(rng, origin: Point, *, mirror_allowed: bool = True) -> Frame:
    """A random frame with a rational rotation and scale (exact inverse).

    The rotation comes from the Pythagorean triple of two random integers
    ``1 <= v < u <= 24``, turned into any quadrant; the scale is ``k/16`` for
    ``k`` in 1..64 (units between 1/16 and 4 of the global one).
    """
    u = int(rng.integers(2, 25))
    v = int(rng.integers(1, u))
    a, b, c = u * u - v * v, 2 * u * v, u * u + v * v
    if rng.random() < 0.5:
        a, b = b, a
    cos = Fraction(a, c) * (1 if rng.random() < 0.5 else -1)
    sin = Fraction(b, c) * (1 if rng.random() < 0.5 else -1)
    scale = Fraction(int(rng.integers(1, 65)), 16)
    mirror = bool(mirror_allowed and rng.random() < 0.5)
    return Frame(origin, cos, sin, scale, mirror)


class FrameSource:
    """Hands each activated robot its frame under one of :data:`FRAME_POLICIES`."""

    def __init__(self, policy: str, n: int, kernel, rng):
        if policy not in FRAME_POLICIES:
            from ..errors import GatherlabError, suggest

            raise GatherlabError(f"unknown frame policy {suggest(policy, FRAME_POLICIES)}")
        self.policy = policy
        self.kernel = kernel
        self.rng = rng
        self._fixed = None
        if policy == "fixed":
            self._fixed = [random_rational_frame(rng, (0, 0)).converted(kernel) for _ in range(n)]

    def frame(self, robot: int, position: Point) -> Frame:
        if self.policy == "global":
            return identity_frame(position, self.kernel)
        if self.policy == "fixed":
            return self._fixed[robot].at(position)
        f = random_rational_frame(self.rng, position, mirror_allowed=self.policy == "random")
        return f.converted(self.kernel).at(position)
