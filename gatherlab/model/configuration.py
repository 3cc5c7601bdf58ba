"""The configuration: a frozen, hashable multiset of robot positions.

Robots carry indices only for bookkeeping (schedulers, traces, per-robot σ); an
algorithm never sees them. Two robots share a point exactly when their coordinates
are equal: the engine makes robots that meet (within the float kernel's tolerance)
land on the very same coordinates, so the multiset is well defined in both modes.

>>> from fractions import Fraction as F
>>> c = Configuration(((F(0), F(0)), (F(1), F(0)), (F(0), F(0))))
>>> c.multiplicity((F(0), F(0))), len(c.max_points), c.is_gathered
(2, 1, False)
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from functools import cached_property

from ..errors import GatherlabError

Point = tuple


@dataclass(frozen=True)
class Configuration:
    """Positions of robots ``0..n-1``; equality and hash are those of the tuple."""

    positions: tuple[Point, ...]

    def __post_init__(self):
        if not isinstance(self.positions, tuple):
            raise GatherlabError(f"Configuration takes a tuple of (x, y) points, got {type(self.positions).__name__}")
        if not self.positions:
            raise GatherlabError("a configuration needs at least one robot")

    @property
    def n(self) -> int:
        return len(self.positions)

    @cached_property
    def counts(self) -> dict[Point, int]:
        """Occupied point -> multiplicity ``|p|``, in first-occupied order."""
        return dict(Counter(self.positions))

    @property
    def points(self) -> list[Point]:
        """The distinct occupied points."""
        return list(self.counts)

    def multiplicity(self, p: Point) -> int:
        return self.counts.get(p, 0)

    @cached_property
    def max_multiplicity(self) -> int:
        return max(self.counts.values())

    @cached_property
    def max_points(self) -> list[Point]:
        """The paper's ``MaxP``: the occupied points of maximal multiplicity."""
        m = self.max_multiplicity
        return [p for p, k in self.counts.items() if k == m]

    @property
    def is_gathered(self) -> bool:
        return len(self.counts) == 1

    @property
    def is_bivalent(self) -> bool:
        """Two occupied points with n/2 robots each (only for even n)."""
        return len(self.counts) == 2 and len(self.max_points) == 2

    def moved(self, new_positions) -> "Configuration":
        return Configuration(tuple(new_positions))

    def __repr__(self) -> str:
        return f"Configuration(n={self.n}, points={len(self.counts)}, max={self.max_multiplicity})"
