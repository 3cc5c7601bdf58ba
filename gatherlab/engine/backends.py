"""Backends: how one instant is computed, behind one Protocol.

* :class:`FaithfulBackend`, the reference: every active robot looks through its
  own frame and computes on its own view (:func:`~gatherlab.engine.transition.decide_step`).
* :class:`ExactBatchBackend`: exact arithmetic, the decisions of all active robots
  from the algorithm's ``vectorized.exact_decide`` (the configuration read once
  per instant); the moves are the faithful backend's.
* :class:`VectorBackend`: float arrays, the decisions from the algorithm's
  ``vectorized.float_decide`` and the stops from the stop policy's ``lambdas``.

A backend is built from the parts of the model it needs (algorithm, kernel,
detection, frames, stop policy), never from a run loop; :func:`make_backend`
picks one because the algorithm provides a vectorized path, never by a name.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Protocol

import numpy as np

from ..errors import GatherlabError, suggest
from ..geometry.arrays import occupied
from ..geometry.kernel import FloatKernel
from ..model.configuration import Configuration
from .transition import Step, Snap, apply_moves, decide_step

#: auto, fast and faithful; ``events``: the event core itself (an SSYNC run as its
#: instants played as events, every robot in its own frame), the reference the
#: SSYNC backends are tested against
ENGINES = ("auto", "fast", "faithful", "events")


def bits(p) -> int:
    """Size of an exact point: the longest numerator or denominator, in bits."""
    return max(max(c.numerator.bit_length(), c.denominator.bit_length()) for c in p)


def _length(a, b) -> float:
    """|a - b| as a float for the bookkeeping (exact points of any size: inf
    beyond the float range, never an OverflowError)."""
    try:
        return math.hypot(float(a[0] - b[0]), float(a[1] - b[1]))
    except OverflowError:
        return math.inf


@dataclass(frozen=True)
class InstantReport:
    """What the run loop needs to know of one instant, from any backend."""

    unit = "instant"  # what observers count (the event loop's reports count events)

    active: np.ndarray
    moved: bool
    distance: float
    case: str
    tie: bool = False
    size: int | None = None   # exact mode: the largest size (bits) of a new stop
    step: Step | None = None  # the per-robot record (faithful backends only)
    destinations: Any = None  # the vectorized float path: the active robots' destinations (k, 2)


class Backend(Protocol):
    """One instant of the model on a backend's own state type."""

    name: str
    records_steps: bool  # hands the per-robot Step to observers

    def start(self, initial: Any) -> Any: ...

    def step(self, state: Any, t: int, active: np.ndarray) -> tuple[Any, InstantReport]: ...

    def gathered(self, state: Any) -> bool: ...

    def bivalent(self, state: Any) -> bool: ...

    def key(self, state: Any) -> Any: ...

    def size(self, state: Any) -> int | None: ...

    def positions(self, state: Any) -> list: ...

    def points(self, state: Any) -> Any: ...

    def case(self, state: Any) -> str: ...

    def configuration(self, state: Any) -> Configuration: ...


class FaithfulBackend:
    """Every active robot looks through its own frame and computes on its own view."""

    name = "faithful"
    records_steps = True

    def __init__(self, *, algorithm, kernel, detection: str, frames, movement):
        self.algorithm, self.kernel, self.detection = algorithm, kernel, detection
        self.frames, self.movement = frames, movement

    def start(self, initial):
        return initial

    def decide(self, config, t: int, active: np.ndarray):
        """(robot, decision, global destination) for every active robot."""
        frames = {int(r): self.frames.frame(int(r), config.positions[r], t) for r in active}
        return decide_step(config, frames.keys(), frames=frames, algorithm=self.algorithm, kernel=self.kernel,
                           detection=self.detection)

    def step(self, config, t: int, active: np.ndarray):
        k = self.kernel
        stop = self.movement.stop
        step = apply_moves(config, self.decide(config, t, active), kernel=k, stop=lambda r, q, d: stop(r, q, d, t))
        moved, distance, size = False, 0.0, None
        for s in step.steps:
            q = config.positions[s.robot]
            if s.stop != q:
                moved = True
                distance += _length(q, s.stop)
                if k.exact:
                    size = max(size or 0, bits(s.stop))
        return step.after, InstantReport(active, moved, distance, step.case, any(s.tie for s in step.steps),
                                         size, step)

    @staticmethod
    def gathered(config) -> bool:
        return config.is_gathered

    @staticmethod
    def bivalent(config) -> bool:
        return config.is_bivalent

    @staticmethod
    def key(config):
        return config.positions

    @staticmethod
    def size(config) -> int:
        return max(bits(p) for p in config.points)

    @staticmethod
    def positions(config) -> list:
        return list(config.positions)

    @staticmethod
    def points(config) -> list:
        return config.points

    def case(self, config) -> str:
        """The case of the algorithm's rules at ``config`` (robot 0's decision)."""
        frame = self.frames.frame(0, config.positions[0], 0)
        return decide_step(config, [0], frames={0: frame}, algorithm=self.algorithm, kernel=self.kernel,
                           detection=self.detection)[0][1].case

    @staticmethod
    def configuration(config):
        return config


class ExactBatchBackend(FaithfulBackend):
    """Exact arithmetic, the configuration read once per instant by the
    algorithm's vectorized path; moves as in the faithful backend."""

    name = "fast"
    records_steps = False

    def decide(self, config, t: int, active):
        return self.algorithm.vectorized.exact_decide(config, t, active, self.frames, self.kernel)


@lru_cache(maxsize=None)
def _earlier(k: int) -> np.ndarray:
    """(k, k): True where column j < row i."""
    return np.tri(k, k, -1, dtype=bool)


class VectorBackend:
    """Float arrays: the algorithm's vectorized decisions, the stop policy's
    vectorized stops."""

    name = "fast"
    records_steps = False

    def __init__(self, *, algorithm, kernel, detection: str, frames, movement):
        self.path = algorithm.vectorized
        self.rel_tol = kernel.rel_tol
        self.frames, self.movement = frames, movement
        # a stop policy of whole moves: every stop the destination (the same numbers, fewer array passes)
        self.whole = bool(getattr(movement, "whole", False))

    def start(self, config):
        if isinstance(config, np.ndarray):
            return config.astype(np.float64, copy=True)
        return np.array(config.positions, dtype=np.float64).reshape(-1, 2)

    def step(self, P: np.ndarray, t: int, active: np.ndarray):
        # an overflow, an invalid operation or a division by zero is an error
        # (FloatingPointError: the run loop stops with ``float range exceeded``),
        # never a NaN or an infinity carried on; underflow to a subnormal is
        # harmless below the tolerance and left to the range guard
        with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
            dest, case, tie, eps = self.path.float_decide(P, t, active, self.frames, self.rel_tol)
            if dest is None:  # every active robot stays
                return P, InstantReport(active, False, 0.0, case, tie)
            new, distance, moved = self.move(P, t, active, dest, eps)
        return new, InstantReport(active, moved, distance, case, tie, destinations=dest)

    def move(self, P, t, active, dest, eps):
        every = len(active) == len(P)  # (the active set is sorted: every robot, in order)
        q = P if every else P.take(active, axis=0)
        delta = dest - q
        dist = np.hypot(delta[:, 0], delta[:, 1])
        if self.whole:
            new = P.copy()
            new[active] = dest
            return new, float(dist.sum()), bool((dist > 0).any())
        lam = self.movement.lambdas(t, active, dist)
        whole = lam == 1
        stop = np.where(whole[:, None], dest, q + lam[:, None] * delta)
        if eps > 0 and not whole.all():
            self._snap_stops(P, active, dest, stop, ~whole, eps)
        if every:
            new = stop
        else:
            new = P.copy()
            new[active] = stop
        way = stop - q
        return new, float(np.hypot(way[:, 0], way[:, 1]).sum()), bool((dist > 0).any())

    #: candidate pairs (stops × points) compared at once; beyond, the faithful engine's spatial hash
    SNAP_PAIRS = 1 << 16
    #: from this many pairs on, a table is built only when a screen on sorted abscissae finds a stop near
    #: something: a table of 100 × 200 pairs cost 0.25 ms an instant, five times the rest of the move
    SNAP_SCREEN = 1 << 10

    @classmethod
    def _snap_stops(cls, P, active, dest, stop, partial, eps) -> None:
        """The faithful engine's snap of the stops (``apply_moves``), in place: a
        stop short of its destination within eps of a destination, of a robot that
        stays or of an earlier such stop (in robot order) is that point."""
        if len(active) == len(P):  # no robot stays
            points = dest
        else:
            idle = np.ones(len(P), dtype=bool)
            idle[active] = False
            points = np.concatenate([dest, P.compress(idle, axis=0)])
        which = partial.nonzero()[0]
        S = stop.take(which, axis=0)
        pairs = len(which) * len(points)
        if pairs >= cls.SNAP_SCREEN and cls._apart(S, points, eps):
            return
        if pairs > cls.SNAP_PAIRS:
            cls._snap_many(points, stop, which, eps)
            return
        e2 = eps * eps
        k, m = len(S), len(points)
        every = np.concatenate([points, S])  # the destinations and the robots that stay, then the stops
        g = S[:, None, :] - every
        near = (g * g).sum(axis=2) <= e2  # (the kernel's same(): squares against eps², x² + y²)
        if np.count_nonzero(near) == k:  # only each stop against itself (a distance of 0): nothing to snap
            return
        near[:, m:] &= _earlier(k)  # a stop is snapped to an earlier stop only
        if not near.any():
            return
        for i in range(k):  # in robot order: the first point within eps, else an earlier stop left as it is
            j = np.flatnonzero(near[i, :m])
            if len(j):
                stop[which[i]] = points[j[0]]
                near[:, m + i] = False  # (a snapped stop is not a point others snap to)
                continue
            j = np.flatnonzero(near[i, m:])
            if len(j):
                stop[which[i]] = stop[which[j[0]]]
                near[:, m + i] = False

    @staticmethod
    def _apart(S: np.ndarray, Q: np.ndarray, eps: float) -> bool:
        """True only if no stop of S is within eps of a point of Q or of another
        stop (by the table's test, squares against eps²): their abscissae differ
        by more than w = 2·eps plus a few units in the last place of the largest
        abscissa, a margin over every rounding of the squares and of the window's
        ends. False says only that the table must look; so does an eps whose
        square is not a normal float (the table's squares then meet it at other
        distances than eps)."""
        if len(S) == 0:  # no stop short of its destination: nothing to snap
            return True
        if not eps * eps >= 2.0 ** -1022:
            return False
        xs, sx = np.sort(Q[:, 0]), np.sort(S[:, 0])
        w = 2 * eps + max(-xs[0], xs[-1], -sx[0], sx[-1]) * 2.0 ** -50
        # the points in each stop's window [x - w, x + w]: none
        if (np.searchsorted(xs, sx - w, "left") != np.searchsorted(xs, sx + w, "right")).any():
            return False
        return len(sx) < 2 or bool(np.diff(sx).min() > w)

    @staticmethod
    def _within(S: np.ndarray, Q: np.ndarray, eps: float):
        """The pairs (i, j) with S[i] within eps of Q[j] (squares against eps²), from
        the points of Q sorted by x: each stop reads only the points whose x is
        within eps of its own; None if those are many (points on one vertical)."""
        order = np.argsort(Q[:, 0], kind="stable")
        xs = Q[order, 0]
        lo = np.searchsorted(xs, S[:, 0] - eps, "left")
        hi = np.searchsorted(xs, S[:, 0] + eps, "right")
        size = hi - lo
        if int(size.sum()) > 8 * (len(S) + len(Q)):
            return None
        i = np.repeat(np.arange(len(S)), size)
        j = order[np.arange(len(i)) - np.repeat(np.cumsum(size) - size, size) + np.repeat(lo, size)]
        g = S[i] - Q[j]
        close = g[:, 0] * g[:, 0] + g[:, 1] * g[:, 1] <= eps * eps
        return i[close], j[close]

    @classmethod
    def _snap_many(cls, points, stop, which, eps) -> None:
        """:meth:`_snap_stops` for many robots, without a (stops × points) table."""
        pairs = cls._within(stop[which], points, eps)
        if pairs is None:  # the faithful engine's spatial hash, stop after stop
            snap = Snap(FloatKernel(0.0, eps), [tuple(p) for p in points.tolist()])
            for r in which.tolist():
                stop[r] = snap.snap(tuple(stop[r].tolist()))
            return
        i, j = pairs
        first = np.full(len(which), len(points))
        np.minimum.at(first, i, j)  # each stop's first point within eps (as the table's argmax)
        hit = first < len(points)
        stop[which[hit]] = points[first[hit]]
        rest = which[~hit]
        if len(rest) > 1:
            near = cls._within(stop[rest], stop[rest], eps)
            if near is None or (near[0] != near[1]).any():  # stops near each other: one after the other
                snap = Snap(FloatKernel(0.0, eps), [])
                for r in rest.tolist():
                    stop[r] = snap.snap(tuple(stop[r].tolist()))

    @staticmethod
    def gathered(P) -> bool:
        return bool((P == P[0]).all())

    @staticmethod
    def bivalent(P) -> bool:
        _, _, cnt = occupied(P)
        return len(cnt) == 2 and cnt[0] == cnt[1]

    @staticmethod
    def key(P):
        return P.tobytes()

    @staticmethod
    def size(P):
        return None

    @staticmethod
    def positions(P) -> list:
        return [tuple(p) for p in P.tolist()]

    @staticmethod
    def points(P):
        return P

    def case(self, P) -> str:
        return self.path.float_case(P, self.rel_tol)

    @staticmethod
    def configuration(P):
        return Configuration(tuple(map(tuple, P.tolist())))


def fast_unavailable(algorithm, detection: str) -> str | None:
    """Why the algorithm has no vectorized path here (None: it has one)."""
    path = getattr(algorithm, "vectorized", None)
    if path is None:
        return f"{algorithm.name} has no fast engine (no vectorized path)"
    return path.unsupported(detection)


def choose_engine(engine: str, algorithm, detection: str, *, needs_steps: bool = False) -> str:
    """``auto``: the fast engine where the algorithm provides a vectorized path
    that supports the model and no observer needs the per-robot steps; the
    faithful one elsewhere."""
    if engine not in ENGINES:
        raise GatherlabError(f"unknown engine {suggest(str(engine), ENGINES)}")
    if engine == "events":
        return engine
    why = fast_unavailable(algorithm, detection)
    if why is None and needs_steps:
        why = "the claim monitors (or an observer) need the per-robot steps of the faithful engine"
    if engine == "fast" and why:
        raise GatherlabError(f"--engine fast is not available here: {why} (use --engine faithful)")
    if engine == "auto":
        return "faithful" if why else "fast"
    return engine


def make_backend(engine: str, *, algorithm, kernel, detection: str, frames, movement):
    """The backend for ``engine`` ("fast" or "faithful", after :func:`choose_engine`)."""
    parts = dict(algorithm=algorithm, kernel=kernel, detection=detection, frames=frames, movement=movement)
    if engine == "fast":
        return ExactBatchBackend(**parts) if kernel.exact else VectorBackend(**parts)
    return FaithfulBackend(**parts)
