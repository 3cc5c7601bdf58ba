"""The Algorithm protocol and the registry of algorithms by name.

An algorithm is a pure function of a :class:`~gatherlab.model.View` (and the
kernel that computes on it). It returns a :class:`Decision`: a destination, either
the index of one of the view's points (so the engine maps it back to that very
occupied point) or a point in the robot's own frame, and the case of its rules
that it took.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

from ..errors import GatherlabError, suggest

Point = tuple


@dataclass(frozen=True)
class Decision:
    """What one robot computed.

    target:  an ``int`` (index into ``view.points``) or a local point.
    case:    the configuration-level case, the same for every robot of a
             configuration (e.g. ``"maxp1"``).
    action:  what this robot's rule said (e.g. ``"move-carefully"``, ``"blocked"``).
    tie:     True when a frame-dependent tie was broken (the only place where
             two robots at one point may decide differently).
    """

    target: int | Point
    case: str
    action: str
    tie: bool = False


class Algorithm(Protocol):
    name: str
    requires: str  # minimal multiplicity detection: "strong", "weak" or "none"
    summary: str
    cases: tuple[str, ...]
    frame_invariant: bool  # decisions commute with similarities (ties excepted)

    def compute(self, view, kernel) -> Decision: ...


_REGISTRY: dict[str, Callable[[], Algorithm]] = {}


def register(name: str):
    """Class decorator: make an algorithm available by ``name``."""

    def deco(cls):
        if name in _REGISTRY:
            raise ValueError(f"algorithm {name!r} registered twice")
        cls.name = name
        _REGISTRY[name] = cls
        return cls

    return deco


def get_algorithm(name: str) -> Algorithm:
    """A fresh instance of the algorithm registered as ``name``."""
    if isinstance(name, str) and name in _REGISTRY:
        return _REGISTRY[name]()
    if not isinstance(name, str) and hasattr(name, "compute"):
        return name
    raise GatherlabError(f"unknown algorithm {suggest(str(name), _REGISTRY)}")


def algorithm_names() -> list[str]:
    return sorted(_REGISTRY)
