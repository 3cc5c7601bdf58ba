"""The asynchronous model, ASYNC (CORDA), and k-ASYNC: Look, Compute and Move as
separate events (SPEC §8).

A robot's cycle is a **Look** (it takes a snapshot of every robot's *current*
position — robots under way are seen mid-path — and computes at once: the
result is fixed by the snapshot, however long the robot then waits) followed by
**Move** events: each advances it along the straight segment from where it was
at its Look to its destination, to a fraction λ of it that only grows; the move
ends (and the cycle with it) at λ = 1, or earlier where a non-rigid move may stop
(``λ |d - q| >= σ``, and only when ``|d - q| > σ``). Other robots may Look between
two Move events of a robot: they see it where it is.

The state of an execution is the configuration (each robot where it is now) and
each robot's phase: idle, or moving with its origin, destination, the fraction
travelled, and the decision of its Look. :func:`look` and :func:`move` are the
two events, pure functions of the state; a scheduler (``RandomAsync``,
``RoundRobinAsync``, ``ReplayAsync``) chooses which event comes next, and
:class:`KBound` keeps it k-ASYNC (while one robot completes one cycle, no other
starts more than k) and k-fair (between two Looks of a robot, no other looks
more than k times).

SSYNC is the special case in which the Looks of an instant all precede its Moves
and every move ends in one event: :func:`ssync_instant` plays one SSYNC instant
as events, and the tests check that it is the SSYNC transition.
"""
from __future__ import annotations

import math

import time
from dataclasses import dataclass, replace
from itertools import combinations_with_replacement
from fractions import Fraction
from typing import Callable, Sequence

import numpy as np

from ..algorithms.base import Decision, Plugin, capabilities
from ..errors import GatherlabError
from ..guard import Timeout
from ..model.configuration import Configuration
from ..model.visibility import components
from ..policies.faults import Crashes, gathers_at_crashes
from ..policies.schedulers import add_events
from ..policies.timing import ASYNC_MODELS, LC_ATOMIC, READS, Timing, split_models  # noqa: F401 (re-exported)
from ..geometry.arrays import extent, occupied
from ..geometry.frames import identity_frame
from .backends import fast_unavailable
from .loop import (ClosureWindow, CycleDetector, EpochClock, FairnessCheck, Observer, Trajectory, check_record,
                   float_verdict)
from .outcome import Outcome, RunResult
from .transition import RobotStep, Step, Snap, decide

Point = tuple

IDLE, COMPUTING, MOVING = "idle", "computing", "moving"



def read_options(state: "AsyncState", s: int, palette, reads: str) -> tuple:
    """The colours a Look may read of robot ``s``'s light (:data:`READS`)."""
    now = state.colours[s]
    ph = state.robots[s]
    if not ph.computing or reads == "atomic":
        return (now,)
    if reads == "regular":
        new = ph.decision.colour if ph.decision is not None and ph.decision.colour is not None else now
        return tuple(dict.fromkeys((now, new)))
    return tuple(palette)


def draw_reads(state: "AsyncState", r: int, palette, reads: str, rng) -> dict:
    """The adversary's reads for robot ``r``'s Look, drawn with ``rng``: for each
    other robot whose light may read more than one way, one of its options; only
    the reads that differ from the light shown."""
    out = {}
    for s in range(len(state.robots)):
        opts = read_options(state, s, palette, reads) if s != r else ()
        if len(opts) > 1:
            c = opts[int(rng.integers(len(opts)))]
            if c != state.colours[s]:
                out[s] = c
    return out


@dataclass(frozen=True)
class Phase:
    """One robot's place in its cycle: idle; computing (it has looked, its
    decision is fixed by its snapshot, its new light not shown yet: split ASYNC
    models only); moving (under way)."""

    phase: str = IDLE
    origin: Point | None = None       # where it was at its Look
    target: Point | None = None       # its destination, global, fixed at its Look
    done: object = 0                  # the fraction of [origin, target] travelled
    decision: Decision | None = None
    cycles: int = 0                   # cycles completed

    @property
    def moving(self) -> bool:
        """In a cycle (it has looked and its move has not ended): computing or under way."""
        return self.phase != IDLE

    @property
    def computing(self) -> bool:
        """It has looked and its Compute has not ended (split models)."""
        return self.phase == COMPUTING


@dataclass(frozen=True)
class AsyncState:
    config: Configuration
    robots: tuple[Phase, ...]
    #: luminous robots: each robot's light (its colour), None without lights
    colours: tuple[str, ...] | None = None

    @classmethod
    def start(cls, config: Configuration, colours=None) -> "AsyncState":
        return cls(config, tuple(Phase() for _ in range(config.n)), None if colours is None else tuple(colours))

    @property
    def all_idle(self) -> bool:
        return not any(p.moving for p in self.robots)

    def gathered(self, kernel, crashed=(), at_crashes: bool = False) -> bool:
        """A gathered state: every robot on one point, and every robot under way
        headed there (robots that merely cross one point on their way elsewhere
        are not gathered); with crash faults, of the correct robots only, and with
        ``at_crashes`` (crashes at one location) on the crashed robots' point."""
        if not crashed:
            if not self.config.is_gathered:
                return False
            p = self.config.positions[0]
            return all(kernel.same(ph.target, p) for ph in self.robots if ph.moving)
        correct = [i for i in range(len(self.robots)) if i not in crashed]
        if not correct:
            return False
        p = self.config.positions[min(crashed) if at_crashes else correct[0]]
        return all(kernel.same(self.config.positions[i], p) and (
            not self.robots[i].moving or kernel.same(self.robots[i].target, p)) for i in correct)


def _snap(state: AsyncState, kernel, point):
    """Float mode: a point within eps of an occupied point or of a destination
    under way is that very point (so that robots that meet share coordinates and
    multiplicities form as in the model; the SSYNC engine snaps alike)."""
    if kernel.exact:
        return point
    sn = Snap(kernel.scaled(state.config.points), state.config.points)
    for p in state.robots:
        if p.moving:
            sn.add(p.target)
    return sn.snap(point)


def look(state: AsyncState, robot: int, frame, algorithm, kernel, detection: str, visibility=None, *,
         split: bool = False, reads: dict | None = None) -> AsyncState:
    """Robot ``robot`` (idle) looks at the current configuration (within
    ``visibility`` of it, when limited) and computes: its decision is fixed by
    this snapshot. Without ``split`` its Compute ends here too (LC-atomic: the new
    light is shown at once); with ``split`` it is computing until :func:`compute`.
    ``reads``: robot -> the colour this Look reads of that robot's light, where it
    differs from the light shown (a light being changed, :func:`read_options`)."""
    ph = state.robots[robot]
    if ph.moving:
        raise GatherlabError(f"robot {robot} cannot Look: it is under way (its cycle has not ended)")
    seen = state.colours
    if reads:
        if seen is None:
            raise GatherlabError(f"robot {robot} reads lights, but the robots have none")
        seen = tuple(reads.get(s, c) for s, c in enumerate(seen))
    decision, dest = decide(state.config, robot, frame, algorithm, kernel, detection, seen, visibility)
    dest = _snap(state, kernel, dest)
    q = state.config.positions[robot]
    new = Phase(COMPUTING if split else MOVING, q, dest, kernel.num(0), decision, ph.cycles)
    colours = state.colours
    if not split and colours is not None and decision.colour is not None:  # shown from the end of Compute
        colours = colours[:robot] + (decision.colour,) + colours[robot + 1:]
    return AsyncState(state.config, state.robots[:robot] + (new,) + state.robots[robot + 1:], colours)


def compute(state: AsyncState, robot: int) -> AsyncState:
    """The end of robot ``robot``'s Compute (split models): its new light is
    shown from now on, and it is under way."""
    ph = state.robots[robot]
    if not ph.computing:
        raise GatherlabError(f"robot {robot} cannot end a Compute: it is "
                             + ("idle (it has not looked)" if not ph.moving else "under way (its Compute has ended)"))
    colours = state.colours
    if colours is not None and ph.decision is not None and ph.decision.colour is not None:
        colours = colours[:robot] + (ph.decision.colour,) + colours[robot + 1:]
    return AsyncState(state.config, state.robots[:robot] + (replace(ph, phase=MOVING),) + state.robots[robot + 1:],
                      colours)


def look_together(state: AsyncState, robots, frames, algorithm, kernel, detection: str,
                  visibility=None) -> AsyncState:
    """Robots ``robots`` (idle) look at the same instant: every one's snapshot
    is the state before any of them computed, so none sees another's new light
    (an SSYNC instant's Looks). Without lights this is the same as looking one
    after the other: nothing moves in between."""
    before = state
    for r, frame in zip(robots, frames):
        mid = look(AsyncState(before.config, state.robots, before.colours), r, frame, algorithm, kernel, detection,
                   visibility)
        colours = state.colours
        if colours is not None and mid.colours is not None and mid.colours[r] != before.colours[r]:
            colours = colours[:r] + (mid.colours[r],) + colours[r + 1:]
        state = AsyncState(state.config, mid.robots, colours)
    return state


#: floats: the relative rounding a stop at the σ floor may carry (λ = σ/|d - q| computed, then λ·|d - q|)
_FLOOR_SLACK = 1e-12


def may_end(lam, d2, sigma, kernel) -> bool:
    """Whether a move may end at the fraction ``lam`` of a path of squared length
    ``d2`` under the floor ``sigma``: at its end, or after at least σ of a path
    longer than σ."""
    if lam == 1:
        return True
    s2 = sigma * sigma
    if not kernel.compare_sq(d2, s2) > 0:
        return False
    if not kernel.exact:  # floats: the floor's own λ = σ/|d - q| travels σ up to one rounding
        return float(lam) * math.sqrt(float(d2)) >= float(sigma) * (1 - _FLOOR_SLACK)
    return kernel.compare_sq(lam * lam * d2, s2) >= 0


def move(state: AsyncState, robot: int, lam, end: bool, sigma, kernel) -> AsyncState:
    """Robot ``robot`` (under way) moves on to the fraction ``lam`` of its path;
    with ``end`` its move, and its cycle, end there."""
    ph = state.robots[robot]
    if not ph.moving:
        raise GatherlabError(f"robot {robot} cannot Move: it has not looked (it is idle)")
    if ph.computing:
        raise GatherlabError(f"robot {robot} cannot Move: its Compute has not ended")
    if not ph.done <= lam <= 1:
        raise GatherlabError(f"robot {robot}: a move goes forward, to a fraction in [{ph.done}, 1], got {lam}")
    q, d = ph.origin, ph.target
    d2 = kernel.sq_dist(q, d)
    if end and not kernel.same(q, d) and not may_end(lam, d2, sigma, kernel):
        raise GatherlabError(f"robot {robot}: its move may not end at {lam} of the way (before σ)")
    p = kernel.interpolate(q, d, lam) if not kernel.same(q, d) else d
    if lam != 1:
        p = _snap(state, kernel, p)
    positions = list(state.config.positions)
    positions[robot] = p
    new = Phase(cycles=ph.cycles + 1) if end else replace(ph, done=lam)
    return AsyncState(state.config.moved(positions), state.robots[:robot] + (new,) + state.robots[robot + 1:],
                      state.colours)


def ssync_instant(state: AsyncState, active, frames, algorithm, kernel, detection: str, stops, sigma):
    """One SSYNC instant as ASYNC events: every active robot looks (all at the same
    configuration), then each moves once, to its stop, and ends its cycle."""
    for r in sorted(active):
        state = look(state, r, frames[r], algorithm, kernel, detection)
    for r in sorted(active):
        q, d = state.robots[r].origin, state.robots[r].target
        lam = kernel.num(1) if kernel.same(q, d) else stops(r, q, d)
        state = move(state, r, lam, True, sigma[r], kernel)
    return state


class KBound:
    """The ASYNC scheduler's bounds: **k-ASYNC** (``k``: while one robot completes
    one cycle, no other starts more than k) and **k-fair** (``k_fair``: between
    two consecutive Looks of a robot — from the start before its first — no other
    robot looks more than k times).

    ``starts[r][s]`` counts the cycles robot s started since robot r's current
    cycle began (its Look); ``since[r][s]`` the Looks of s since r's last Look. A
    Look by s is allowed when every robot r under way has seen fewer than k
    starts of s and every other robot fewer than k_fair Looks of s. The two never
    block every robot: the robot whose last Look is the oldest may always look
    once it is idle, and robots under way may always move on."""

    def __init__(self, n: int, k: int | None, k_fair: int | None = None):
        for name, v in (("k (k-ASYNC)", k), ("k_fair (k-fair)", k_fair)):
            if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
                raise GatherlabError(f"{name} must be a whole number >= 1, got {v!r}")
        self.n, self.k, self.k_fair = n, k, k_fair
        self.bounded = k is not None or k_fair is not None
        # n x n counters, kept only under a bound (10,000 robots: 10^8 of them)
        m = n if self.bounded else 0
        self.starts = np.zeros((m, m), dtype=np.int64)
        self.since = np.zeros((m, m), dtype=np.int64)

    def may_look(self, state: AsyncState, s: int) -> bool:
        if not self.bounded:
            return True
        return bool(self.able(_moving(state))[s])

    def able(self, moving: np.ndarray) -> np.ndarray:
        """Which robots may Look now (every robot, under no bound)."""
        ok = np.ones(self.n, dtype=bool)
        if self.k is not None:
            late = (self.starts >= self.k) & moving[:, None]
            np.fill_diagonal(late, False)
            ok &= ~late.any(axis=0)
        if self.k_fair is not None:
            late = self.since >= self.k_fair
            np.fill_diagonal(late, False)
            ok &= ~late.any(axis=0)
        return ok

    def looked(self, state: AsyncState, s: int) -> None:
        if not self.bounded:
            return
        moving = _moving(state)
        self.starts[s, :] = 0
        self.since[s, :] = 0
        self.since[:, s] += 1
        self.since[s, s] = 0
        col = moving.copy()
        col[s] = False
        self.starts[col, s] += 1

    def counters(self) -> tuple:
        return self.starts.tolist(), self.since.tolist()


def _moving(state) -> np.ndarray:
    """Which robots are under way, as a mask."""
    if isinstance(state, ArrayState):
        return state.moving
    return np.array([p.moving for p in state.robots], dtype=bool)


# -- how events are computed: the faithful reference, and arrays -------------------------
class FaithfulEvents:
    """The reference: every Look through the robot's own frame, on its own view
    (:func:`look`, :func:`move`), exact or float."""

    name = "async"

    def __init__(self, *, algorithm, kernel, detection: str, frames, colours=None, visibility=None,
                 timing: Timing = LC_ATOMIC):
        self.algorithm, self.kernel, self.detection, self.frames = algorithm, kernel, detection, frames
        self.colours, self.visibility, self.timing = colours, visibility, timing
        self._split, self._atomic_moves = timing.split, timing.atomic_moves  # read at every event
        self._cm: int | None = None  # cm-atomic: the robot whose Compute ended, whose move must come next

    def start(self, config: Configuration) -> AsyncState:
        self._cm = None
        return AsyncState.start(config, self.colours)

    def _one_step(self, what: str) -> None:
        """cm-atomic: nothing comes between the end of a robot's Compute and its move."""
        if self._cm is not None:
            raise GatherlabError(f"{what}: in cm-atomic the end of robot {self._cm}'s Compute and its whole Move are "
                                 f"one step, so its ending move must come next")

    def look(self, state: AsyncState, r: int, e: int, reads=None) -> AsyncState:
        self._one_step(f"robot {r} cannot Look")
        frame = self.frames.frame(r, state.config.positions[r], e)
        if reads:
            palette = capabilities(self.algorithm).palette or ()
            for s, c in reads.items():
                if s == r or c not in read_options(state, s, palette, self.timing.reads):
                    raise GatherlabError(f"robot {r} cannot read robot {s}'s light as {str(c)[:40]!r}: with "
                                         f"{self.timing.reads} reads it reads one of "
                                         f"{', '.join(read_options(state, s, palette, self.timing.reads))}")
        return look(state, r, frame, self.algorithm, self.kernel, self.detection, self.visibility,
                    split=self._split, reads=reads)

    def compute(self, state: AsyncState, r: int, e: int) -> AsyncState:
        if not self.timing.split:
            raise GatherlabError(f"robot {r}: a Compute ends at its Look in {self.timing.model}")
        self._one_step(f"robot {r} cannot end a Compute")
        state = compute(state, r)
        if self.timing.compute_moves:
            self._cm = r
        return state

    def look_together(self, state: AsyncState, robots, e: int) -> AsyncState:
        if not self.timing.joint_looks:
            raise GatherlabError(f"robots look at the same instant only in lc-atomic (the model is "
                                 f"{self.timing.model})")
        frames = [self.frames.frame(r, state.config.positions[r], e) for r in robots]
        return look_together(state, robots, frames, self.algorithm, self.kernel, self.detection, self.visibility)

    def move(self, state: AsyncState, r: int, lam, end: bool, sigma) -> AsyncState:
        if self._cm is not None and r != self._cm:
            self._one_step(f"robot {r} cannot Move")
        if self._atomic_moves:
            ph = state.robots[r]
            if ph.moving and not ph.computing and (ph.done != 0 or not end):
                raise GatherlabError(f"robot {r}: in {self.timing.model} a Move is one event, from the start of its "
                                     f"path to its end (end true)")
        state = move(state, r, lam, end, sigma, self.kernel)
        self._cm = None
        return state

    @staticmethod
    def case(state: AsyncState, r: int) -> str:
        return state.robots[r].decision.case

    @staticmethod
    def position(state: AsyncState, r: int):
        return state.config.positions[r]

    def gathered(self, state: AsyncState) -> bool:
        return state.gathered(self.kernel)

    @staticmethod
    def positions(state: AsyncState):
        return state.config.positions

    @staticmethod
    def configuration(state: AsyncState) -> Configuration:
        """Every robot where it is (under way: where its last move left it)."""
        return state.config

    @staticmethod
    def on_one_point(state: AsyncState) -> bool:
        return state.config.is_gathered

    @staticmethod
    def cycles(state: AsyncState) -> list:
        return [p.cycles for p in state.robots]


class ArrayState:
    """An ASYNC state on float arrays, changed in place by :class:`VectorEvents`:
    positions ``P``, and per robot whether it is under way, the origin ``O`` and
    destination ``T`` of its Look, the fraction travelled, its case and cycles.
    ``robots[r]`` is robot r's :class:`Phase` (for the schedulers)."""

    def __init__(self, P: np.ndarray):
        n = len(P)
        self.P = P
        self.moving = np.zeros(n, dtype=bool)
        self.O = np.zeros((n, 2))
        self.T = np.zeros((n, 2))
        self.done = np.zeros(n)
        self.cycles = np.zeros(n, dtype=np.int64)
        self.cases: list = [None] * n
        self.robots = _ArrayRobots(self)
        self.version = 0  # counts the changes of P: what is read off P is kept per version
        self._seen: tuple | None = None


class _ArrayRobots:
    def __init__(self, st: ArrayState):
        self.st = st

    def __len__(self) -> int:
        return len(self.st.P)

    def __getitem__(self, r: int) -> Phase:
        st = self.st
        if not st.moving[r]:
            return Phase(cycles=int(st.cycles[r]))
        return Phase(MOVING, (float(st.O[r, 0]), float(st.O[r, 1])), (float(st.T[r, 0]), float(st.T[r, 1])),
                     float(st.done[r]), None, int(st.cycles[r]))


class VectorEvents:
    """Float arrays and the algorithm's vectorized path: a Look reads the robot's
    destination off the path's table for the configuration it sees, worked out
    once for every robot (the path's rules commute with similarities, so the
    robot's frame changes nothing; where the table holds a choice in a robot's own
    frame — a tie — the robot's frame at its Look decides it); a Move is a few
    array writes. Points within eps of an occupied
    point or of a destination under way are snapped to it, as the faithful
    events do (eps = the float tolerance times the extent of the occupied
    points). The tests check both give the same executions."""

    name = "async-fast"
    _cm = None  # lc-atomic only: never inside cm-atomic's one step

    def __init__(self, *, algorithm, kernel, detection: str, frames, colours=None, visibility=None,
                 timing: Timing = LC_ATOMIC):
        self.path = algorithm.vectorized
        self.kernel, self.rel_tol, self.frames = kernel, kernel.rel_tol, frames
        self.tied = False  # the last Look's configuration had a frame-dependent choice

    def start(self, config: Configuration) -> ArrayState:
        return ArrayState(np.array(config.positions, dtype=np.float64).reshape(-1, 2))

    def _read(self, st: ArrayState):
        """``(occupied points, eps, [destination table, case])`` of the current
        positions, worked out once per version of them (Looks in a row, with no
        move in between, see the same configuration)."""
        if st._seen is None or st._seen[0] != st.version:
            pts = occupied(st.P)[0]
            st._seen = (st.version, pts, self.rel_tol * extent(pts), [])
        return st._seen[1:]

    def _snap(self, st: ArrayState, p: np.ndarray) -> np.ndarray:
        pts, eps, _ = self._read(st)
        if eps <= 0:
            return p
        cands = np.concatenate([pts, st.T[st.moving]]) if st.moving.any() else pts
        d = np.hypot(cands[:, 0] - p[0], cands[:, 1] - p[1])
        i = int(d.argmin())
        return cands[i].copy() if d[i] <= eps else p

    def look(self, st: ArrayState, r: int, e: int, reads=None) -> ArrayState:
        if st.moving[r]:
            raise GatherlabError(f"robot {r} cannot Look: it is under way (its cycle has not ended)")
        table = self._read(st)[2]
        with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
            if not table:  # every robot's destination in this configuration, read off the path once
                table += self.path.float_decide(st.P, e, np.arange(len(st.P)), self.frames, self.rel_tol)[:3]
            dest, case, tie = table
            self.tied = bool(tie)  # (a frame-dependent choice in this configuration: no fixed point across it)
            if tie:  # a choice in the robot's own frame (a tie): its frame at this Look decides
                one = self.path.float_decide(st.P, e, np.array([r]), self.frames, self.rel_tol)[0]
                dest = None if one is None else {r: one[0]}
            d = st.P[r].copy() if dest is None else self._snap(st, dest[r])
        st.moving[r] = True
        st.O[r], st.T[r], st.done[r], st.cases[r] = st.P[r], d, 0.0, case
        return st

    def look_together(self, st: ArrayState, robots, e: int) -> ArrayState:
        for r in robots:  # no lights on arrays: looking together is looking one after the other
            st = self.look(st, r, e)
        return st

    def move(self, st: ArrayState, r: int, lam, end: bool, sigma) -> ArrayState:
        if not st.moving[r]:
            raise GatherlabError(f"robot {r} cannot Move: it has not looked (it is idle)")
        lam = float(lam)
        if not st.done[r] <= lam <= 1:
            raise GatherlabError(f"robot {r}: a move goes forward, to a fraction in [{st.done[r]}, 1], got {lam}")
        q, d = st.O[r], st.T[r]
        if end and lam != 1 and not (q == d).all():
            qt, dt = (float(q[0]), float(q[1])), (float(d[0]), float(d[1]))
            if not self.kernel.same(qt, dt) and not may_end(lam, self.kernel.sq_dist(qt, dt), sigma, self.kernel):
                raise GatherlabError(f"robot {r}: its move may not end at {lam} of the way (before σ)")
        if lam == 1 or (q == d).all():
            p = d.copy()
        else:
            p = self._snap(st, q + lam * (d - q))
        if not (st.P[r] == p).all():
            st.P[r] = p
            st.version += 1
        if end:
            st.moving[r] = False
            st.cycles[r] += 1
        else:
            st.done[r] = lam
        return st

    @staticmethod
    def case(st: ArrayState, r: int) -> str:
        return st.cases[r]

    @staticmethod
    def position(st: ArrayState, r: int):
        return (float(st.P[r, 0]), float(st.P[r, 1]))

    @staticmethod
    def gathered(st: ArrayState) -> bool:
        P = st.P
        if not (P == P[0]).all():
            return False
        return bool((st.T[st.moving] == P[0]).all())

    @staticmethod
    def positions(st: ArrayState):
        return st.P

    @staticmethod
    def configuration(st: ArrayState) -> Configuration:
        """Every robot where it is, as a :class:`Configuration` of floats."""
        return Configuration(tuple((float(x), float(y)) for x, y in st.P))

    @staticmethod
    def on_one_point(st: ArrayState) -> bool:
        return bool((st.P == st.P[0]).all())

    @staticmethod
    def cycles(st: ArrayState) -> list:
        return st.cycles.tolist()


def async_events(engine: str, **parts):
    """The events' computation for ``engine`` (after :func:`async_engine`)."""
    return VectorEvents(**parts) if engine == "fast" else FaithfulEvents(**parts)


def async_engine(engine: str, algorithm, kernel_exact: bool, detection: str, limited: bool = False,
                 timing: Timing = LC_ATOMIC, needs_steps: bool = False) -> str:
    """``auto``: the array events where the algorithm has a vectorized path that
    supports the model and the arithmetic is float; the faithful ones elsewhere
    (and where an observer, the claim monitor, reads the exact configurations).
    ``fast`` where that is not so is an error saying why; ``events`` is the
    faithful events."""
    if engine == "events":
        return "faithful"
    why = fast_unavailable(algorithm, detection) or (
        "the claims are checked on the faithful events (--check-claims)" if needs_steps else None) or (
        "the ASYNC array events are float only (exact ASYNC runs are faithful)" if kernel_exact else
        "the vectorized paths see every robot (limited visibility runs on the faithful events)" if limited else
        f"the ASYNC array events are lc-atomic (ASYNC model {timing.model} runs on the faithful events)"
        if timing != LC_ATOMIC else None)
    if engine == "fast" and why:
        raise GatherlabError(f"engine fast is not available for this ASYNC run: {why} (use engine faithful)")
    if engine == "auto":
        return "faithful" if why else "fast"
    return engine


# -- schedulers: which event comes next ------------------------------------------------
class RandomAsync:
    """A random fair ASYNC scheduler: at every event a robot drawn uniformly among
    those that may act (under way, or idle and allowed to Look by the k-bound;
    with lights, an idle robot's Look is, one time in four, together with some
    of the other idle robots: one snapshot, lights included, as in SSYNC);
    an idle robot Looks, a robot under way moves on: with probability 1/2 its move
    ends (at its destination, or non-rigid at a random legal point beyond σ),
    otherwise it stops at a random point further on its path (rigid moves too: the
    others may Look while it is under way). A robot left out ``fairness_bound``
    events in a row (4n by default) is due and acts next, so the schedule is
    fair. One robot acts per event, so robots due at once act in turn: the bound
    it keeps and states (``bound``, in events) is ``fairness_bound + n - 1``
    (in cm-atomic, where a Compute's end and its move are two events of one
    step, ``fairness_bound + 2(n - 1)``);
    under the k bounds a robot due to Look may also have to wait for the cycles
    under way to end, which are then ended first (each in at most two events,
    the end of its Compute and the end of its move): ``+ 2n`` more."""

    name = "async-random"
    deterministic = False

    @classmethod
    def create_events(cls, n: int, rng, *, timing: Timing = LC_ATOMIC, palette=None, rigid: bool = False,
                      kernel=None, k=None, k_fair=None, fairness_bound=None, **options) -> "RandomAsync":
        """The ASYNC side of the registered ``random`` scheduler."""
        return cls(n, rng, k=k, rigid=rigid, bound=fairness_bound, k_fair=k_fair, timing=timing, palette=palette)

    @staticmethod
    def check_events(n: int, *, fairness_bound=None, **options) -> None:
        """Its options for n robots: a fairness bound of at least n."""
        if fairness_bound is not None and fairness_bound < n:
            raise GatherlabError(f"fairness_bound {fairness_bound} is below n = {n}: in ASYNC one robot acts per "
                                 f"event, so a robot due to act may wait for the n - 1 others (give at least n)")

    def __init__(self, n: int, rng, *, k: int | None = None, rigid: bool = False, bound: int | None = None,
                 k_fair: int | None = None, timing: Timing = LC_ATOMIC, palette=None):
        self.n, self.rng, self.rigid = n, rng, rigid
        self.kbound = KBound(n, k, k_fair)
        self.check_events(n, fairness_bound=bound)
        self.due_after = bound or 4 * n  # a robot left out this many events is due to act
        # robots due at once act in turn, each in one event (in cm-atomic two: its Compute's end and its move)
        self.bound = self.due_after + (n - 1) * (2 if timing.compute_moves else 1) + (
            2 * n if self.kbound.bounded else 0)
        self.idle_for = np.zeros(n, dtype=np.int64)
        self.crashed: set = set()  # crash faults: set by the run
        # the ASYNC model: split Computes are ended by events of their own, cm-atomic's with the whole move
        self.timing, self.palette = timing, tuple(palette or ())
        self._joint, self._reads, self._cm = timing.joint_looks, timing.reads != "atomic", timing.compute_moves
        self._atomic_moves = timing.atomic_moves
        self.forced: int | None = None

    def next(self, state: AsyncState, sigma, kernel):
        """The next event: ("look", r) (split models with a light being changed:
        ("look", r, reads)), ("compute", r) (split models), ("looks", robots)
        (lc-atomic, lights) or ("move", r, λ, end)."""
        if self.forced is not None:  # cm-atomic: the end of a Compute and the whole Move are one step
            r, self.forced = self.forced, None
            if r not in self.crashed:
                self.idle_for += 1  # an event like any other: the others wait one more
                self.idle_for[r] = 0
                return self._move(state, r, sigma, kernel)
        if self.kbound.bounded:
            moving = _moving(state)
            able = np.flatnonzero(moving | self.kbound.able(moving))
        else:  # every robot may act: an idle one looks, one under way moves on
            able = np.arange(self.n)
        if self.crashed:
            able = np.array([r for r in able if int(r) not in self.crashed], dtype=np.int64)
            if not len(able):
                return None
        due = able[self.idle_for[able] >= self.due_after]
        finish = False
        if len(due):
            r = int(due[0])
        elif self.kbound.bounded and any(self.idle_for[s] >= self.due_after for s in range(self.n)
                                         if s not in self.crashed):
            # a robot due to Look is held back by the k bounds: the cycles under way end first
            moving = [int(s) for s in able if state.robots[int(s)].moving]
            r = max(moving, key=lambda s: self.idle_for[s]) if moving else int(able[int(self.rng.integers(len(able)))])
            finish = bool(moving)
        else:
            r = int(able[int(self.rng.integers(len(able)))])
        self.idle_for += 1
        self.idle_for[r] = 0
        ph = state.robots[r]
        lights = getattr(state, "colours", None) is not None
        if not ph.moving:
            group = [r]
            if lights and self._joint and self.rng.random() < 0.25:
                # lights: robots may look at the same time, each seeing the others' old lights
                group += [s for s in range(self.n) if s != r and s not in self.crashed
                          and not state.robots[s].moving and self.kbound.may_look(state, s) and self.rng.random() < 0.5]
            for s in group:
                self.kbound.looked(state, s)
                self.idle_for[s] = 0
            if lights and self._reads:  # a light being changed: the adversary picks the read
                reads = draw_reads(state, r, self.palette, self.timing.reads, self.rng)
                if reads:
                    return ("look", r, reads)
            return ("look", r) if len(group) == 1 else ("looks", tuple(sorted(group)))
        if ph.phase == COMPUTING:
            if self._cm:
                self.forced = r
            return ("compute", r)
        return self._move(state, r, sigma, kernel, finish)

    def _move(self, state, r: int, sigma, kernel, finish: bool = False):
        """Robot r's next move event (in cm-atomic and move-atomic, or ``finish``, it ends the move)."""
        ph = state.robots[r]
        one = kernel.num(1)
        q, d = ph.origin, ph.target
        if kernel.same(q, d) or finish:
            return ("move", r, one, True)
        grid = 64
        pick = lambda lo: max(lo, kernel.num(int(self.rng.integers(1, grid + 1))) / grid)  # noqa: E731
        if self._atomic_moves or self.rng.random() < 0.5:  # the move ends
            if self.rigid:
                return ("move", r, one, True)
            lam = pick(ph.done)
            return ("move", r, lam, True) if may_end(lam, kernel.sq_dist(q, d), sigma[r], kernel) else (
                "move", r, one, True)
        lam = pick(ph.done)
        return ("move", r, lam, lam == 1)


class RoundRobinAsync:
    """Robots take turns, 0, 1, ..., n - 1, 0, ...; a turn is one event of that
    robot: its Look if it is idle, the end of its Compute if it is computing (split
    models; in cm-atomic with the whole move), else the whole rest of its move. So
    every robot first looks at the start, then each moves on snapshots as old as
    n - 1 events."""

    name = "async-round-robin"
    deterministic = True

    @classmethod
    def create_events(cls, n: int, rng, *, timing: Timing = LC_ATOMIC, **parts) -> "RoundRobinAsync":
        """The ASYNC side of the registered ``round-robin`` scheduler."""
        return cls(n, timing)

    def __init__(self, n: int, timing: Timing = LC_ATOMIC):
        self.n = n
        self.turn = 0
        self.bound = 2 * n if not timing.split else 3 * n
        self.crashed: set = set()
        self.timing = timing
        self.forced: int | None = None

    def cycle_key(self):
        """Its state, for the run's cycle detection: the next turn (its moves are whole, so it is deterministic)."""
        return (self.turn, self.forced)

    def next(self, state: AsyncState, sigma, kernel):
        if len(self.crashed) >= self.n:
            return None
        if self.forced is not None:  # cm-atomic: its move, in the same step
            r, self.forced = self.forced, None
            if r not in self.crashed:
                return ("move", r, kernel.num(1), True)
        r = self.turn
        while r in self.crashed:  # a crashed robot's turn passes
            r = (r + 1) % self.n
        self.turn = (r + 1) % self.n
        if state.robots[r].computing:
            if self.timing.compute_moves:
                self.forced = r
            return ("compute", r)
        if state.robots[r].moving:
            return ("move", r, kernel.num(1), True)
        return ("look", r)


class InstantEvents:
    """SSYNC instants played as ASYNC events: each instant an SSYNC scheduler's
    activation set Looks together (one ``("looks", robots)`` event: all at the same
    configuration and lights, :func:`look_together`), then each active robot
    moves once, to its stop policy's stop, and ends its cycle — SSYNC itself (the
    property tests check that such a schedule is the SSYNC transition). It runs
    SSYNC for luminous robots, whose lights live on the event engine."""

    def __init__(self, scheduler, stops, n: int, max_instants: int | None = None):
        self.scheduler, self.stops, self.n = scheduler, stops, n
        #: with a budget of instants (``engine="events"``: the SSYNC engine's budget), no instant past it
        self.max_instants = max_instants
        self.name = f"{scheduler.name} (SSYNC instants as events)"
        self.bound = 2 * n * scheduler.bound  # in events: an instant is at most 2n of them
        self.instant = -1
        self.queue: list = []
        self.crashed: set = set()

    def cycle_key(self):
        """Its state between instants, for the run's cycle detection: the phase of a deterministic
        SSYNC scheduler with a deterministic stop policy (None: inside an instant, or not so)."""
        if self.queue or not (self.scheduler.deterministic and self.stops.deterministic):
            return None
        return (self.instant + 1) % self.scheduler.period if self.scheduler.period else None

    def next(self, state, sigma, kernel):
        self.queue = [ev for ev in self.queue if ev[0] == "looks" or ev[1] not in self.crashed]
        empty = 0
        while not self.queue:
            # an instant whose active robots have all crashed is one where nothing happens; a fair
            # scheduler activates a correct robot within its bound, so more empty instants than
            # that mean none will come (a replay of the crashed robots only): the run ends
            if len(self.crashed) >= self.n or empty > 2 * max(self.n, min(self.scheduler.bound, 10 ** 6)):
                return None
            if self.max_instants is not None and self.instant + 1 >= self.max_instants:
                return None  # the budget of instants is spent
            self.instant += 1
            active = sorted(int(r) for r in self.scheduler.activate(self.instant) if int(r) not in self.crashed)
            if not active:
                empty += 1
                continue
            self.queue = [("looks", tuple(active))] + [("end", r) for r in active]
        ev = self.queue.pop(0)
        if ev[0] == "looks":
            return ev
        ph = state.robots[ev[1]]
        q, d = ph.origin, ph.target
        lam = kernel.num(1) if kernel.same(q, d) else self.stops.stop(ev[1], q, d, self.instant)
        return ("move", ev[1], lam, True)


_KINDS = {"look": (2, 3), "compute": (2,), "looks": (2,), "move": (4,)}


def lights_keep_gathering(state, algorithm, kernel, detection: str, crashed=(), limit: int = 5000) -> bool:
    """Whether luminous robots gathered at one point stay there whatever lights they
    show: every view a robot can have there (its own light and the multiset of the
    others', each a colour of the algorithm's palette) decides a destination on the
    point. Then no schedule, no read of a light being changed and no light the
    robots choose breaks the gathering, and the closure window need not wait for the
    lights. False when some view leaves (or is not judged: crashed robots, a
    palette unknown, more than ``limit`` views).

    All robots are on one point, so a view is the same in every frame: the
    identity frame decides it."""
    palette = tuple(capabilities(algorithm).palette or ())
    config = state.config
    n = config.n
    if crashed or not palette or getattr(state, "colours", None) is None or len(set(config.positions)) != 1:
        return False
    # a built-in algorithm's answer is the same on every point (a view on one point is the same
    # anywhere): asked once per process (a plugin, whose code may change, at every gathering)
    builtin = type(algorithm).__module__.startswith("gatherlab.algorithms.") and not isinstance(algorithm, Plugin)
    key = (type(algorithm), n, detection, kernel.exact, palette) if builtin else None
    if key is not None and key in _KEEPS:
        return _KEEPS[key]
    views = [(own, others) for own in palette for others in combinations_with_replacement(palette, n - 1)]
    keeps = len(views) <= limit
    point = config.positions[0]
    frame = identity_frame(point, kernel)
    for own, others in views if keeps else ():
        _, dest = decide(config, 0, frame, algorithm, kernel, detection, (own, *others))
        if not kernel.same(dest, point):
            keeps = False
            break
    if key is not None:
        _KEEPS[key] = keeps
    return keeps


#: :func:`lights_keep_gathering` of the built-in algorithms, by (class, n, detection, exact, palette)
_KEEPS: dict = {}


def well_formed(ev, n: int, e: int, scheduler) -> None:
    """An event as the contract states it (the engine then checks that the model allows it)."""
    def robot(r) -> bool:
        return isinstance(r, (int, np.integer)) and not isinstance(r, bool) and 0 <= r < n
    ok = isinstance(ev, tuple) and len(ev) >= 2 and ev[0] in _KINDS and len(ev) in _KINDS[ev[0]] and (
        (ev[0] == "looks" and isinstance(ev[1], (tuple, list)) and len(ev[1]) > 0 and all(map(robot, ev[1]))
         and len(set(ev[1])) == len(ev[1])) or (ev[0] != "looks" and robot(ev[1])))
    if ok and ev[0] == "move":
        ok = isinstance(ev[3], (bool, np.bool_))
    if not ok:
        raise GatherlabError(f"event {e}: scheduler {getattr(scheduler, 'name', '?')} gave {str(ev)[:80]}, not an "
                             f"event: ('look', r), ('compute', r), ('looks', robots) or ('move', r, λ, end), r in "
                             f"0..{n - 1}")


def _state_key(state: AsyncState) -> tuple:
    """An event state as a value: the positions, each robot's phase (its Look's origin and destination,
    the fraction travelled, the light it will show), the lights; not the cycles counted."""
    return (state.config.positions, tuple((p.phase, p.origin, p.target, p.done,
                                           p.decision.colour if p.decision is not None else None)
                                          for p in state.robots), state.colours)


@dataclass(frozen=True)
class EventReport:
    """What observers learn of one event, the event loop's
    :class:`~gatherlab.engine.backends.InstantReport`: the event as played, its
    kind (``look``, ``compute`` or ``move``), the robots acting, whether it moved
    one and how far, and the case of the last Look's decision. Observers are
    handed the configurations before and after it: every robot where it is,
    robots under way mid-path (with SSYNC as instants, only the configurations
    between instants: a state with part of an instant's moves made is none of the
    execution's, and ``before`` is the one the instant started from)."""

    unit = "event"

    event: tuple
    kind: str
    robots: tuple
    moved: bool
    distance: float
    case: str
    # with SSYNC as instants, at an instant's end: the instant's per-robot Step (what the SSYNC
    # claims read: each active robot's decision, destination and stop); None for an ASYNC event
    step: Step | None = None
    tie: bool = False


def run_async(config: Configuration, *, algorithm, scheduler, frames, kernel, detection: str, sigma,
              max_events: int = 100_000) -> dict:
    """One ASYNC execution (:class:`AsyncSimulation`) as a plain dict: the outcome,
    the events and epochs it took, the cycles completed by each robot, the final
    positions and the events played (for a replay)."""
    sim = AsyncSimulation(config, algorithm=algorithm, scheduler=scheduler, frames=frames, kernel=kernel,
                          detection=detection, sigma=sigma, max_events=max_events, max_bits=10 ** 9,
                          parameters={}, spec=None, seed=None)
    r = sim.run()
    return {"outcome": str(r.outcome), "events": r.instants, "epochs": r.epochs,
            "cycles": sim.events.cycles(sim.state), "final": [sim.events.position(sim.state, i) for i in range(config.n)],
            "played": sim.played, "violations": r.violations}


class AsyncSimulation:
    """An ASYNC run for :func:`gatherlab.simulate` and ``gatherlab run``: the
    events of :func:`run_async`, reported as a :class:`~gatherlab.engine.RunResult`
    (``instants`` counts events; ``activations`` counts Looks, one per cycle
    started; the fairness bound is in events). A gathered configuration that comes
    apart is a closure violation (a gathered state: every robot on one point, the
    robots under way headed there; one that only crosses it is not). In floats,
    destinations and stops within eps of an occupied point or of a destination
    under way are snapped to it, and the run stops with ``float precision
    exhausted`` where the SSYNC engine would."""

    def __init__(self, initial: Configuration, *, algorithm, scheduler, frames, kernel, detection: str, sigma,
                 max_events: int, max_bits: int, parameters: dict, spec: dict | None, seed, engine: str = "faithful",
                 colours=None, visibility=None, crashes=None, timing: Timing = LC_ATOMIC,
                 observers: "Sequence[Observer]" = (), record: bool = False):
        self.initial, self.algorithm, self.scheduler, self.frames = initial, algorithm, scheduler, frames
        self.observers, self.record = list(observers), record
        if record:
            check_record(initial.n)
        self.kernel, self.detection, self.sigma = kernel, detection, sigma
        self.max_events, self.max_bits = max_events, max_bits
        self.parameters, self.spec, self.seed = parameters, spec, seed
        self.events = async_events(engine, algorithm=algorithm, kernel=kernel, detection=detection, frames=frames,
                                   colours=colours, visibility=visibility, timing=timing)
        self.timing = timing
        self.visibility = visibility
        #: crash faults (:class:`~gatherlab.policies.faults.Crashes`, or a plan {event: robots} of the default
        #: fault model): the robots that crash before each event (they never act again, are still seen)
        self.crashes = crashes if isinstance(crashes, Crashes) else Crashes(None, crashes)
        self.crashed: set = set()
        scheduler.crashed = self.crashed  # the contract: the run keeps the scheduler's crashed set
        # the built-in event schedulers give well-formed events; any other's are checked one by one
        self._trusted = type(scheduler) in (RandomAsync, RoundRobinAsync, ReplayAsync, InstantEvents)
        #: called after every event with (event index, the event, the state before, the state after,
        #: the events backend): a trace's writer (:mod:`gatherlab.viz.trace`)
        self.on_event: Callable | None = None

    def _gathered(self, state) -> bool:
        """A gathered state; with crash faults, of the correct robots only (every
        correct robot on one point, every one under way headed there)."""
        if not self.crashed:
            return self.events.gathered(state)
        correct = [i for i in range(self.initial.n) if i not in self.crashed]
        if not correct:
            return False
        at = {self.events.position(state, i) for i in correct}
        if len(at) != 1:
            return False
        p = next(iter(at))
        if gathers_at_crashes(self.crashes.model) and not self.kernel.same(
                p, self.events.position(state, min(self.crashed))):
            return False  # crashes at one location: the correct robots gather on the crashed robots' point
        return all(self.kernel.same(state.robots[i].target, p) for i in correct if state.robots[i].moving)

    @staticmethod
    def _event(play, e: int, *args):
        """One event; a refused one (a replayed event the model does not allow)
        names its index."""
        try:
            return play(*args)
        except Timeout:  # (kept as it is: a time limit, no error of this event)
            raise
        except GatherlabError as err:
            raise GatherlabError(f"event {e}: {err}") from None

    def run(self) -> RunResult:
        wall = time.perf_counter()
        k, ev_ = self.kernel, self.events
        state = ev_.start(self.initial)
        epochs = EpochClock(self.initial.n)
        cases: list[str] = []
        case_counts: dict[str, int] = {}
        distance = 0.0
        looks = 0
        outcome: Outcome | None = None
        fairness = FairnessCheck(self.initial.n, self.scheduler.bound, self.scheduler.name, enforce=False)
        last_case = ""  # the case of the last Look's decision
        # exact repeats of the whole state (positions, each robot's phase, the lights, the scheduler's own state)
        # under a deterministic schedule, deterministic frames (or frame-invariant decisions) and no tie taken in
        # between: the SSYNC loop's CycleDetector, checked between events (with SSYNC as instants, between instants)
        instants = isinstance(self.scheduler, InstantEvents)  # SSYNC as instants
        key_of = getattr(self.scheduler, "cycle_key", None)
        repeats = key_of is not None and (self.frames.deterministic or capabilities(self.algorithm).frame_invariant) \
            and isinstance(ev_, FaithfulEvents)
        # a fixed point: a whole epoch in which no robot moved and no tie was taken (frame-invariant decisions,
        # robots without lights, no crash still to come): every later Look sees the same configuration and
        # decides to stay, under any schedule
        fixed = capabilities(self.algorithm).frame_invariant and not capabilities(self.algorithm).luminous
        cycles = CycleDetector(repeats=repeats, fixed_points=fixed, period=1)
        cycle = None
        window = ClosureWindow(self.initial.n)  # closure, confirmed as the SSYNC loop confirms it
        lit = capabilities(self.algorithm).luminous and isinstance(state, AsyncState)
        gathered_at = 0  # the event (with SSYNC as instants, the instant) at which the robots gathered
        gathered_states: set = set()  # luminous robots gathered under a deterministic schedule: their states
        restarts = False  # luminous robots gathered, some of whose lights there would make a robot leave
        self.played: list[tuple] = []
        violations: list[dict] = []
        biggest = 0
        e = 0
        graph = [[0, components(ev_.positions(state), self.visibility)]] if self.visibility is not None else None
        watched = ev_.configuration(state) if self.observers or self.record else None  # the last one observed
        watched_at = 0
        for o in self.observers:
            violations.extend(o.start(watched, ev_))
        trajectory = Trajectory(self.initial.n, watched) if self.record else None
        epoch_closed = False  # an epoch ended since the last judgement of a fixed point
        instant_steps: dict = {}  # SSYNC as instants: the instant's decisions and destinations, by robot
        instant_stops: dict = {}  # ... and where each stopped, with its fraction
        if instants and self.scheduler.scheduler.any_fair and not self.crashes and \
                isinstance(state, AsyncState) and state.colours is None and self.visibility is None and \
                state.config.is_bivalent:
            # as the SSYNC loop has it: a scheduler that stands for any fair one keeps a bivalent start apart
            outcome = Outcome.BIVALENT
        elif self._gathered(state):
            window.open(0, 0)
            restarts = lit and not lights_keep_gathering(state, self.algorithm, k, self.detection, self.crashed)
        elif not k.exact:
            outcome = float_verdict(ev_.positions(state), k.rel_tol)
        while outcome is None:
            if e >= self.max_events:
                # as the SSYNC loop has it: a gathering the budget cuts inside its closure window is a gathering
                outcome = Outcome.GATHERED if window.at is not None else Outcome.BUDGET
                break
            if repeats and (window.at is None or restarts) and not self.crashes.pending():
                phase = key_of()
                if phase is not None:
                    key = (_state_key(state), tuple(sorted(self.crashed)), phase)
                    if window.at is None:
                        cycle = cycles.before(e, key)
                        if cycle:
                            outcome = Outcome.CYCLE
                            break
                    elif key in gathered_states:
                        # gathered luminous robots whose whole state repeats under a deterministic schedule: the
                        # execution is periodic from here, every robot on the one point for ever
                        outcome = Outcome.GATHERED
                        break
                    else:
                        gathered_states.add(key)
            crash_ended = False
            # (cm-atomic: nothing comes between the end of a Compute and its move; a crash due here comes after it)
            due = self.crashes.due(e, ev_.positions(state), self.crashed) if self.crashes and ev_._cm is None else ()
            for r in due:  # crash faults, before this event
                if r not in self.crashed:
                    self.crashed.add(r)
                    self.scheduler.crashed = self.crashed
                    crash_ended = epochs.crash(r, e) or crash_ended
                    window.crash(r)
                    ph = state.robots[r]
                    if ph.moving and isinstance(state, AsyncState):
                        # it stays where it is, its cycle never ends and its light never changes again
                        # (as the hunt and the certifier have it): no Look reads a light it is changing
                        state = AsyncState(state.config, state.robots[:r] + (Phase(cycles=ph.cycles),)
                                           + state.robots[r + 1:], state.colours)
            try:
                ev = self.scheduler.next(state, self.sigma, k)
            except GatherlabError:
                raise
            except Exception as err:  # noqa: BLE001 - a scheduler's code: one line, never a traceback
                raise GatherlabError(f"event {e}: scheduler {getattr(self.scheduler, 'name', '?')} raised "
                                     f"{type(err).__name__}: {str(err)[:120]}") from None
            if ev is None:  # a replay or the budget of instants ran out, or every robot crashed
                outcome = Outcome.GATHERED if window.at is not None else Outcome.BUDGET
                break
            if not self._trusted:
                well_formed(ev, self.initial.n, e, self.scheduler)
            self.played.append(ev)
            state_before = state
            group = ev[1] if ev[0] == "looks" else (ev[1],)
            r = group[0]
            fairness.tick(sorted(set(group) | set(self.crashed)))  # a crashed robot is not owed a turn
            ended = False
            moved = 0.0
            if ev[0] == "compute":  # split models: the end of a Compute (its new light shown)
                state = self._event(ev_.compute, e, state, r, e)
            elif ev[0] in ("look", "looks"):
                state = (self._event(ev_.look, e, state, r, e, dict(ev[2]) if len(ev) > 2 else None)
                         if ev[0] == "look" else self._event(
                             ev_.look_together, e, state, group,
                             # SSYNC instants: each robot's frame is that instant's, as the SSYNC engine draws it
                             self.scheduler.instant if instants else e))
                if window.at is not None and not instants and not self._gathered(state):
                    violations.append(window.broken(e, f"robot {r} looked at the gathered robots and heads away"))
                if instants and self.observers:  # the instant's decisions, for its Step
                    instant_steps = {r: (state.robots[r].decision, state.robots[r].target) for r in group}
                for r in group:
                    epochs.look(r, e)
                    looks += 1
                    if (repeats or fixed) and (getattr(ev_, "tied", False) or (
                            state.robots[r].decision is not None and state.robots[r].decision.tie)):
                        cycles.note(e, EventReport(ev, ev[0], tuple(group), False, 0.0, "", tie=True))
                        gathered_states.clear()  # (a tie taken: no repeat of the states before it)
                    case = last_case = ev_.case(state, r)
                    if window.at is None:
                        if not cases or cases[-1] != case:
                            cases.append(case)
                        case_counts[case] = case_counts.get(case, 0) + 1
            else:
                before = ev_.position(state, r)
                state = self._event(ev_.move, e, state, r, ev[2], ev[3], self.sigma[r])
                after = ev_.position(state, r)
                if instants and self.observers:
                    instant_stops[r] = (after, ev[2])
                moved = float(k.sq_dist(before, after)) ** 0.5
                distance += moved
                if after != before:
                    cycles.epoch_moved = True
                if ev[3]:
                    ended = epochs.end(r, e)
                    window.cycle(r, int(epochs.looked[r]))
                if k.exact:
                    biggest = max(biggest, *(max(x.numerator.bit_length(), x.denominator.bit_length())
                                             for x in after))
                    if biggest > self.max_bits:
                        if self.on_event is not None:  # the event that outgrew the bound is in a trace too
                            self.on_event(e, ev, state_before, state, ev_)
                        e += 1
                        outcome = Outcome.TOO_LARGE
                        break
            if self.on_event is not None:
                self.on_event(e, ev, state_before, state, ev_)
            e += 1
            if restarts and window.at is not None and state.colours != state_before.colours:
                # a light changed while the robots are gathered, and some lights there would make a robot leave:
                # a new state, which each must see
                window.restart(e, self.crashed)
            # with SSYNC as instants, the configurations of the execution are those between instants
            between = not (instants and self.scheduler.queue)
            if watched is not None and between:
                now_at = ev_.configuration(state)
                # moved: the configuration changed (with SSYNC as instants, over the whole instant)
                step = None
                if instants and instant_steps:  # an instant ended: its Step, as the SSYNC loop hands it
                    step = Step(watched, now_at, tuple(
                        RobotStep(r, d.case, d.action, d.tie, target, *instant_stops.get(r, (now_at.positions[r], 0)))
                        for r, (d, target) in sorted(instant_steps.items()) if d is not None))
                    instant_steps, instant_stops = {}, {}
                report = EventReport(ev, "looks" if ev[0] == "looks" else ev[0], tuple(group), now_at != watched,
                                     moved, last_case, step=step or None)
                for o in self.observers:
                    violations.extend(o.step(e - 1, watched, now_at, report))
                watched, watched_at = now_at, e
                if trajectory is not None and ev[0] == "move" and trajectory.keeps(e):
                    trajectory.add(e, now_at)
            gathered = self._gathered(state)
            if not k.exact:
                # float: no deciding by round-off (the same guard as the SSYNC engine's; with SSYNC as instants
                # judged, as it is there, on the configurations between instants, but a position out of float
                # range stops the run at once: no later move may compute with it)
                verdict = float_verdict(ev_.positions(state), k.rel_tol, ev_.on_one_point(state))
                if verdict is not None and (between or verdict == Outcome.RANGE):
                    outcome = verdict
                    break
            # the visibility graph, after every move (SSYNC instants: at the instant's end, its moves being
            # simultaneous: a state with some of them made is no configuration of the execution)
            if not between:
                continue  # (its gathered state, closure and visibility graph are judged at the instant's end)
            if self.visibility is not None and ev[0] == "move":
                now = components(ev_.positions(state), self.visibility)
                if now != graph[-1][1]:
                    if graph[-1][1] == 1 and capabilities(self.algorithm).keeps_connectivity:
                        violations.append({"claim": "connectivity", "instant": e - 1, "detail": f"robot {r}'s move "
                                           f"splits the connected visibility graph into {now} components"})
                    graph.append([e, now])
            if window.at is None and gathered:
                # confirmed once every correct robot has looked at the gathered state and ended its move (a
                # cycle begun at the gathering or after it): Looks under way may be of the configuration before it
                # (with SSYNC as instants, the epochs begun, as the SSYNC loop counts them)
                window.open(e, epochs.started if instants else epochs.done, self.crashed)
                gathered_states.clear()
                restarts = lit and not lights_keep_gathering(state, self.algorithm, k, self.detection, self.crashed)
                # (with SSYNC as instants, the run's instants are counted in instants: this one ended instant i)
                gathered_at = self.scheduler.instant + 1 if instants else e
            elif window.at is not None and not gathered:  # a gathered state came apart: closure broken
                violations.append(window.broken(e - 1, f"robot {r} left the gathering point at event {e - 1}"))
            if window.complete:
                outcome = Outcome.GATHERED
            epoch_closed = epoch_closed or ended or crash_ended
            if fixed and epoch_closed and outcome is None:  # (judged between instants, as the rest)
                epoch_closed = False
                found = cycles.epoch_end(e, window.at is not None)
                if found and not self.crashes.pending():
                    cycle, outcome = found, Outcome.CYCLE
        done = outcome == Outcome.GATHERED
        played = self.scheduler.instant + 1 if instants else e  # (SSYNC as instants: the instants played)
        for o in self.observers:
            violations.extend(o.finish(outcome, e, cycle, list(case_counts)))
        self.state = state
        out = k.to_output
        final = [ev_.position(state, i) for i in range(self.initial.n)]
        first = min(set(range(self.initial.n)) - self.crashed, default=0)  # the gathering point: a correct robot's
        colours = list(state.colours) if getattr(state, "colours", None) is not None else None
        return RunResult(
            outcome=outcome, gathered=done, instants=gathered_at if done else played,
            epochs=window.epochs if done else epochs.started if instants else epochs.done,
            point=[out(final[first][0]), out(final[first][1])] if done else None, n=self.initial.n, seed=self.seed,
            cases=cases, case_instants=case_counts, distance=distance, activations=looks, violations=violations,
            cycle=cycle, fairness={"bound": fairness.bound, "max_idle": fairness.max_idle},
            max_bits=biggest if k.exact else None, parameters=self.parameters, engine=ev_.name,
            wall_seconds=round(time.perf_counter() - wall, 6), final=k.to_outputs(final),
            spec=self.spec, colours=colours,
            visibility=None if graph is None else {"V": out(self.visibility), "components": graph},
            # (with SSYNC as instants, a run cut inside an instant ends its trajectory where that instant began)
            trajectory=None if trajectory is None else trajectory.finish(watched, watched_at))


class ReplayAsync:
    """A given list of events, played in order: ``("look", r)`` and
    ``("move", r, λ, end)`` (λ a number or a string such as "1/2"). Each is checked
    when it is played (a Look while under way, a Move before a Look, a move that
    goes back or ends before σ are errors naming the event); when the list runs
    out the run ends (``not gathered within budget``)."""

    name = "async-replay"
    deterministic = True

    @classmethod
    def create_events(cls, n: int, rng, *, kernel, rigid: bool = False, events=None, **parts) -> "ReplayAsync":
        """The ASYNC side of the registered ``replay`` scheduler."""
        if events is None:
            raise GatherlabError("the ASYNC replay scheduler needs events (--events FILE)")
        return cls(n, [list(ev) for ev in events], kernel, rigid=rigid)

    def __init__(self, n: int, events, kernel, *, rigid: bool = False):
        self.n, self.rigid = n, rigid
        self.crashed: set = set()
        self.events = []
        for i, ev in enumerate(events):
            ok = isinstance(ev, (list, tuple)) and len(ev) >= 2 and isinstance(ev[1], int) \
                and not isinstance(ev[1], bool) and 0 <= ev[1] < n
            if ok and ev[0] in ("look", "compute") and len(ev) == 2:
                self.events.append((ev[0], ev[1]))
            elif ok and ev[0] == "look" and len(ev) == 3 and isinstance(ev[2], (list, tuple, dict)):
                self.events.append(("look", ev[1], tuple(sorted(dict(ev[2]).items()))))
            elif ok and ev[0] == "move" and len(ev) == 4 and isinstance(ev[3], bool):
                try:
                    lam = kernel.num(Fraction(str(ev[2])))
                except (ValueError, ZeroDivisionError):
                    raise GatherlabError(f"event {i}: the fraction of a move must be a number, got {ev[2]!r}") from None
                self.events.append(("move", ev[1], lam, ev[3]))
            else:
                raise GatherlabError(f"event {i} must be ['look', robot], ['compute', robot] or ['move', robot, "
                                     f"fraction, end] with a robot from 0 to {n - 1}, got {str(ev)[:80]}")
        self.i = 0
        self.bound = len(self.events) + 1

    def next(self, state: AsyncState, sigma, kernel):
        if self.i >= len(self.events):
            return None
        ev = self.events[self.i]
        self.i += 1
        if ev[1] in self.crashed:
            raise GatherlabError(f"event {self.i - 1}: robot {ev[1]} has crashed: it never acts again")
        if self.rigid and ev[0] == "move" and ev[3] and ev[2] != 1 and state.robots[ev[1]].moving:
            ph = state.robots[ev[1]]
            if not kernel.same(ph.origin, ph.target):
                raise GatherlabError(f"event {self.i - 1}: with rigid moves, robot {ev[1]}'s move ends only at its "
                                     f"destination, got {ev[2]}")
        return ev


# the ASYNC side of the built-in schedulers, in the one registry (policies.schedulers)
add_events("random", RandomAsync.create_events, ("k", "k_fair", "fairness_bound"),
           {"k": (None, 1, 2), "k_fair": (None, 1), "fairness_bound": (None, 8)}, RandomAsync.check_events)
add_events("round-robin", RoundRobinAsync.create_events)
add_events("replay", ReplayAsync.create_events, ("events",), {"events": ("every robot",)})
