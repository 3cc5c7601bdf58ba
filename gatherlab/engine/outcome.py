"""What a run ends with: the :class:`Outcome` and the frozen :class:`RunResult`."""
from __future__ import annotations

import math

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any


class Outcome(StrEnum):
    """The answers a run can give; each is issued in one place of the run loop.

    A member compares equal to its text (``Outcome.GATHERED == "gathered"``), which
    is also what ``run --json`` prints.
    """

    GATHERED = "gathered"
    """Every robot on one point; closure then checked for one more whole epoch."""
    BUDGET = "not gathered within budget"
    """``max_instants`` ran out: nothing is claimed from that."""
    CYCLE = "cycle detected"
    """An exact repeat under a deterministic model, or a whole epoch in which no robot moved."""
    BIVALENT = "bivalent: impossible"
    """A bivalent start (n/2 robots on each of two points) under the random
    scheduler: no deterministic algorithm gathers against every fair SSYNC
    scheduler. Under a given schedule (fsync, round-robin, replay) the start is
    run like any other."""
    TOO_LARGE = "exact numbers too large"
    """Exact mode: a numerator or denominator outgrew ``max_bits`` bits."""
    PRECISION = "float precision exhausted"
    """Float mode: the tolerance no longer covers the rounding of the coordinates."""
    RANGE = "float range exceeded"
    """Float mode: squares of coordinates or distances would overflow or underflow."""

    def __repr__(self) -> str:
        return repr(self.value)


OUTCOMES = tuple(o.value for o in Outcome)


class FairnessError(RuntimeError):
    """A scheduler broke the fairness bound it stated (a bug in the scheduler)."""


#: HTML displays installed by a higher layer (:mod:`gatherlab.viz.notebook`): ``"run"`` -> f(result) -> HTML
HTML: dict[str, Any] = {}


@dataclass(frozen=True, repr=False)
class RunResult:
    """What a run reports; ``to_dict`` is the JSON of ``gatherlab run --json``.

    ``spec`` is the :class:`~gatherlab.experiments.RunSpec` (as a dict, seed
    included) that reproduces the run: ``gatherlab run --spec`` re-runs it.
    """

    outcome: Outcome
    gathered: bool
    instants: int
    epochs: int
    point: list | None
    n: int
    seed: int | None
    cases: list[str]
    case_instants: dict[str, int]
    distance: float
    activations: int
    violations: list[dict]
    cycle: dict | None
    fairness: dict
    max_bits: int | None
    parameters: dict
    engine: str = "faithful"
    wall_seconds: float = field(default=0.0, compare=False)
    final: list | None = field(default_factory=list)
    spec: dict | None = None
    trajectory: list | None = field(default=None, repr=False, compare=False)
    #: float runs brought back into range: ``{"instant", "exponent"}`` per rescale
    #: (the engine's coordinates are the true ones times 2**(sum of exponents))
    rescaled: list = field(default_factory=list)
    #: luminous robots: each robot's colour at the end (None without lights)
    colours: list | None = None
    #: limited visibility: V and the components of the visibility graph, as
    #: ``[event, count]`` at the start and wherever the count changed
    visibility: dict | None = None
    #: a float run under a deterministic schedule: a loop up to similarity suspected (not proved: the rounding
    #: may hide a difference), ``{"start", "at", "length", "scale2", "digits"}`` (None when none was seen)
    suspected: dict | None = None

    def __repr__(self) -> str:
        """Short, whatever n (the whole result is ``to_dict()``)."""
        extra = f", cycle={self.cycle.get('kind')!r}" if self.cycle else ""
        return (f"RunResult(outcome={str(self.outcome)!r}, n={self.n}, instants={self.instants}, epochs={self.epochs}, "
                f"seed={self.seed}, engine={self.engine!r}{extra}, violations={len(self.violations)})")

    def _repr_html_(self) -> str:
        show = HTML.get("run")
        return show(self) if show is not None else f"<pre>{self!r}</pre>"

    @property
    def unit(self) -> str:
        """What ``instants`` counts: ``event`` on the event engine, else ``instant``."""
        engine = str(self.parameters.get("engine", "")) if isinstance(self.parameters, dict) else ""
        return "event" if engine.startswith("async") or engine == "events" else "instant"

    def to_dict(self) -> dict[str, Any]:
        d = {k: v for k, v in self.__dict__.items()
             if k != "trajectory" and (k not in ("colours", "visibility", "suspected") or v is not None)}
        d["outcome"] = str(self.outcome)
        if not math.isfinite(self.distance):  # beyond the float range: JSON has no infinity
            d["distance"] = None
        return d
