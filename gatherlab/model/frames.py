"""Which local frame a robot gets at each activation (SPEC §2, disorientation).

A random frame is a pure function of (run key, instant, robot), drawn from the
counter-based slots of :mod:`gatherlab._random`, so the per-robot engine and a
vectorized path hand out the same frames. Rotations have a rational cosine and
sine from a Pythagorean triple and scales are ``k/16``, so an exact frame and its
inverse are exact.
"""
from __future__ import annotations

from fractions import Fraction

import numpy as np

from .._random import Slot, draw, draws, uniform_int, uniform_int_one
from ..errors import GatherlabError, suggest
from ..geometry.frames import Frame, Point, identity_frame

FRAME_POLICIES = {
    "random": "a fresh random frame (rotation, scale, mirror) at every activation",
    "fixed": "one random frame per robot for the whole run (origin follows the robot)",
    "chirality": "a fresh random frame at every activation, never mirrored",
    "global": "the global axes and unit (origin at the robot); for debugging",
}


def frame_parameters(key: int, t: int, robots, *, mirror_allowed: bool = True):
    """The rational frames of ``robots`` at instant ``t``, vectorized:
    arrays (cos numerator, sin numerator, common denominator, scale numerator / 16,
    mirror). A Pythagorean triple of two integers ``1 <= v < u <= 24``, turned into
    any quadrant; scale ``k/16`` for ``k`` in 1..64."""
    robots = np.asarray(robots, dtype=np.int64)
    u = uniform_int(key, t, robots, Slot.FRAME_TRIPLE_U, 2, 24)
    v = (draws(key, t, robots, Slot.FRAME_TRIPLE_V) % (u - 1).astype(np.uint64)).astype(np.int64) + 1
    bits = draws(key, t, robots, Slot.FRAME_BITS)
    a, b, c = u * u - v * v, 2 * u * v, u * u + v * v
    swap = (bits & np.uint64(1)).astype(bool)
    a, b = np.where(swap, b, a), np.where(swap, a, b)
    a = np.where(bits & np.uint64(2), -a, a)
    b = np.where(bits & np.uint64(4), -b, b)
    mirror = ((bits & np.uint64(8)) != 0) & mirror_allowed
    scale = uniform_int(key, t, robots, Slot.FRAME_SCALE, 1, 64)
    return a, b, c, scale, mirror


def frame_parameters_one(key: int, t: int, robot: int, *, mirror_allowed: bool = True):
    """:func:`frame_parameters` of one robot, in Python's integers (the same
    draws, :func:`gatherlab._random.draw`): (a, b, c, scale, mirror)."""
    u = uniform_int_one(key, t, robot, Slot.FRAME_TRIPLE_U, 2, 24)
    v = draw(key, t, robot, Slot.FRAME_TRIPLE_V) % (u - 1) + 1
    bits = draw(key, t, robot, Slot.FRAME_BITS)
    a, b, c = u * u - v * v, 2 * u * v, u * u + v * v
    if bits & 1:
        a, b = b, a
    if bits & 2:
        a = -a
    if bits & 4:
        b = -b
    return a, b, c, uniform_int_one(key, t, robot, Slot.FRAME_SCALE, 1, 64), bool(bits & 8) and mirror_allowed


class FrameSource:
    """Hands each activated robot its frame under one of :data:`FRAME_POLICIES`.

    ``fixed`` frames depend on the robot only; ``global`` is the identity frame
    at the robot's position.
    """

    def __init__(self, policy: str, kernel, key: int = 0):
        if policy not in FRAME_POLICIES:
            raise GatherlabError(f"unknown frame policy {suggest(policy, FRAME_POLICIES)}")
        self.policy = policy
        self.kernel = kernel
        self.key = int(key)

    @property
    def deterministic(self) -> bool:
        """The same robot at the same point always gets the same frame."""
        return self.policy in ("fixed", "global")

    def parameters(self, t: int, robots):
        """Vectorized :func:`frame_parameters` for this policy."""
        return frame_parameters(self.key, -1 if self.policy == "fixed" else t, robots,
                                mirror_allowed=self.policy in ("random", "fixed"))

    def frame(self, robot: int, position: Point, t: int = 0) -> Frame:
        if self.policy == "global":
            return identity_frame(position, self.kernel)
        a, b, c, k, m = frame_parameters_one(self.key, -1 if self.policy == "fixed" else t, int(robot),
                                             mirror_allowed=self.policy in ("random", "fixed"))
        f = Frame(position, Fraction(a, c), Fraction(b, c), Fraction(k, 16), m)
        return f.converted(self.kernel).at(position)
