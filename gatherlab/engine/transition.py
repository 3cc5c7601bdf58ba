"""One instant of the SSYNC model as a pure function.

``transition`` takes a configuration, the set of active robots, each active
robot's frame and a stop rule, and returns the next configuration with what every
active robot decided. Everything stateful (random draws, clocks, traces) lives in
:class:`~gatherlab.engine.loop.Simulation`; the verifier drives the same
function with its own choices.
"""
from __future__ import annotations

import math

from dataclasses import dataclass
from typing import Callable, Mapping

from ..algorithms.base import Decision, capabilities
from ..model.configuration import Configuration
from ..model.view import sense

Point = tuple


@dataclass(frozen=True)
class RobotStep:
    robot: int
    case: str
    action: str
    tie: bool
    destination: Point  # global
    stop: Point         # global, where it ended
    lam: object         # fraction of the way travelled


@dataclass(frozen=True)
class Step:
    before: Configuration
    after: Configuration
    steps: tuple[RobotStep, ...]

    @property
    def case(self) -> str:
        return self.steps[0].case


def decide(config: Configuration, robot: int, frame, algorithm, kernel, detection: str, colours=None,
           visibility=None):
    """Look and Compute for one robot: its decision and global destination
    (``colours``: the lights of luminous robots, one per robot, seen as the
    algorithm's ``lights`` declare; ``visibility``: the radius V of limited
    visibility)."""
    lights = capabilities(algorithm).lights if colours is not None else "full"
    view, sources = sense(config, robot, frame, detection, colours, visibility, lights)
    decision: Decision = algorithm.compute(view, kernel)
    target = decision.target
    if isinstance(target, int):
        destination = sources[target]  # one of the occupied points, exactly
    else:
        destination = frame.to_global(target)
    return decision, destination


class Snap:
    """Float mode: points within eps become the very same coordinates.

    The model's multiplicities need robots that meet to share coordinates; float
    round-off in different local frames would otherwise leave them 1e-16 apart.
    A spatial hash with cells of side eps finds the neighbours.
    """

    def __init__(self, kernel, points):
        self.k = kernel
        self.eps = kernel.eps
        self.cells: dict[tuple, list[Point]] = {}
        for p in points:
            self.add(p)

    def _cell(self, p):
        return (self._key(p[0]), self._key(p[1]))

    def _key(self, x):
        c = x / self.eps
        if abs(c) < 2.0 ** 62:
            return math.floor(c)
        # eps is below the spacing of floats this large: only this very value is
        # within eps of it (and it is far from every integer cell)
        return ("value", x)

    @staticmethod
    def _near(key):
        return (key,) if isinstance(key, tuple) else (key - 1, key, key + 1)

    def add(self, p):
        if self.eps > 0:
            self.cells.setdefault(self._cell(p), []).append(p)

    def snap(self, p) -> Point:
        if self.eps <= 0:
            return p
        kx, ky = self._cell(p)
        for cx in self._near(kx):
            for cy in self._near(ky):
                for r in self.cells.get((cx, cy), ()):
                    if self.k.same(p, r):
                        return r
        self.add(p)
        return p


def decide_step(config: Configuration, active, *, frames: Mapping[int, object], algorithm, kernel,
                detection: str) -> list[tuple[int, Decision, Point]]:
    """Look and Compute for every active robot: ``(robot, decision, global destination)``.

    In float mode destinations within eps of an occupied point or of each other
    are given the very same coordinates.
    """
    snap = Snap(kernel.scaled(config.points), config.points) if not kernel.exact else None
    decided = []
    for r in sorted(active):
        decision, d = decide(config, r, frames[r], algorithm, kernel, detection)
        if snap is not None:
            d = snap.snap(d)
        decided.append((r, decision, d))
    return decided


def apply_moves(config: Configuration, decided, *, kernel, stop: Callable[[int, Point, Point], object]) -> Step:
    """Move: robot r of ``decided`` travels the fraction ``stop(r, q, d)`` of [q, d]."""
    active = {r for r, _, _ in decided}
    snap = None
    if not kernel.exact:
        # Stops are snapped against the destinations and the robots that stay.
        snap = Snap(kernel.scaled(config.points), [d for _, _, d in decided] + [
            config.positions[i] for i in range(config.n) if i not in active])
    positions = list(config.positions)
    out = []
    for r, decision, d in decided:
        q = config.positions[r]
        lam = kernel.num(1) if kernel.same(q, d) else stop(r, q, d)
        p = d if lam == 1 else kernel.interpolate(q, d, lam)
        if snap is not None and lam != 1:
            p = snap.snap(p)
        positions[r] = p
        out.append(RobotStep(r, decision.case, decision.action, decision.tie, d, p, lam))
    return Step(config, config.moved(positions), tuple(out))


def transition(config: Configuration, active, *, frames: Mapping[int, object], algorithm,
               kernel, detection: str, stop: Callable[[int, Point, Point], object]) -> Step:
    """All active robots look at ``config``, compute and move; the next configuration.

    ``frames[r]`` is robot r's local frame for this activation; ``stop(r, q, d)``
    returns the fraction λ of the segment ``[q, d]`` that r travels.
    """
    decided = decide_step(config, active, frames=frames, algorithm=algorithm, kernel=kernel,
                          detection=detection)
    return apply_moves(config, decided, kernel=kernel, stop=stop)
