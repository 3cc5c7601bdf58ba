"""The run loop, in small named parts, and the :class:`Simulation` shell (the loop
of the SSYNC instant backends; the event loop,
:class:`~gatherlab.engine.asynchrony.AsyncSimulation`, is composed of the same parts).

Each part has one job and is a few lines: the :class:`EpochClock`, the
:class:`FairnessCheck`, the :class:`CycleDetector` (Brent's algorithm, constant
memory, plus the fixed point "a whole epoch in which nobody moved"), the
:class:`ClosureWindow` (a gathered configuration must stay gathered for one more
whole epoch before the run says ``gathered``) and the :class:`PrecisionGuard`
(exact numbers too large; float precision exhausted; float range exceeded).
Observers — the claim monitors, a progress line — are handed to the loop; the
closure window is not one of them but a part of the loop, always present, because
closure is the claim the outcome ``gathered`` rests on (its break is recorded as a
violation like any observer's).

Outcomes are issued in :meth:`Simulation.run` only (see :class:`~gatherlab.engine.outcome.Outcome`).
"""
from __future__ import annotations

import math
import time
from typing import Any, Callable, Protocol, Sequence

import numpy as np

from ..errors import GatherlabError
from ..model.configuration import Configuration
from ..policies.schedulers import Fsync, RandomFair, Replay, RoundRobin
from .backends import InstantReport, make_backend
from .outcome import FairnessError, Outcome, RunResult
from ..algorithms.base import capabilities

_ROUNDING = 8 * 2.0 ** -52


class Observer(Protocol):
    """Watches a run; what it returns from ``start``/``step``/``finish`` are
    violations (dicts with ``claim``, ``instant``, ``detail``)."""

    needs_steps: bool  # wants ``report.step`` (the per-robot record): faithful backend

    def start(self, state: Any, backend: Any) -> list[dict]: ...

    def step(self, t: int, before: Any, after: Any, report: InstantReport) -> list[dict]: ...

    def finish(self, outcome: Outcome, t: int, cycle: dict | None, cases_seen: list[str]) -> list[dict]: ...

    # optional: ``rescaled(state, backend)`` is called when a float run was
    # rescaled (:class:`Rescaler`); ``state`` is the new start of what follows



class EpochClock:
    """Epochs, for both loops: an epoch ends once every correct robot has completed
    a whole cycle begun inside it. In SSYNC an activation is a whole cycle
    (:meth:`tick`, one instant's active robots); in the event loop a cycle is a
    Look (:meth:`look`) and, later, the end of its move (:meth:`end`); a crashed
    robot is not waited for (:meth:`crash`)."""

    def __init__(self, n: int):
        self.n = n
        self.pending = np.ones(n, dtype=bool)
        self.left = n
        self.done = 0
        self.since = 0                                    # the unit (instant, event) the epoch began at
        self.looked = np.full(n, -1, dtype=np.int64)      # each robot's last Look (the event loop)
        self.crashed = np.zeros(n, dtype=bool)
        self.begun = False                                # a cycle completed in the current epoch

    def _ended(self, at: int) -> bool:
        self.done += 1
        self.begun = False
        self.since = at
        self.pending[:] = ~self.crashed
        self.left = self.n - int(np.count_nonzero(self.crashed))
        return True

    def tick(self, active: np.ndarray) -> bool:
        """Count the activations of one instant; True when an epoch ends now."""
        if len(active) < self.n:  # (every robot active: the epoch ends, whatever was pending)
            self.left -= int(np.count_nonzero(self.pending[active]))
            self.pending[active] = False
        else:
            self.left = 0
        if self.left:
            self.begun = True
            return False
        self.done += 1
        self.begun = False
        self.pending[:] = True
        self.left = self.n
        return True

    def look(self, r: int, e: int) -> None:
        self.looked[r] = e

    def end(self, r: int, e: int) -> bool:
        """Robot r's move ended at event ``e``, ending its cycle; True when an epoch ends here."""
        if self.pending[r] and self.looked[r] >= self.since:
            self.pending[r] = False
            self.left -= 1
            self.begun = True
        return self.left == 0 and self._ended(e + 1)

    def crash(self, r: int, e: int) -> bool:
        """Robot r crashed before event ``e``: no epoch waits for it; True when that ends one."""
        self.crashed[r] = True
        if self.pending[r]:
            self.pending[r] = False
            self.left -= 1
        return self.left == 0 and self._ended(e)

    @property
    def started(self) -> int:
        """Epochs begun so far (the current one counted once it has an activation: in
        the event loop, once a robot has completed a cycle in it)."""
        return self.done + (1 if self.begun else 0)


class FairnessCheck:
    """The scheduler's stated bound: no robot idles ``bound`` instants in a row.
    ``enforce=False`` (the event loop: an event scheduler's bound is when a robot
    left out acts next, so it may idle exactly ``bound`` events) only measures
    the longest idle stretch."""

    def __init__(self, n: int, bound: int, scheduler_name: str, *, enforce: bool = True):
        self.bound, self.name, self.enforce = bound, scheduler_name, enforce
        self.last = np.full(n, -1, dtype=np.int64)  # the last instant each robot acted (-1: none yet)
        self.t = 0  # instants counted
        self.max_idle = 0

    @property
    def idle(self) -> np.ndarray:
        """Each robot's idle instants in a row, up to the last instant counted."""
        return self.t - 1 - self.last

    def tick(self, active) -> None:
        """One instant (or event) in which the robots ``active`` (distinct) acted."""
        if len(active) < len(self.last):
            self.last[active] = self.t
            worst = self.t - int(self.last.min())
        else:  # every robot
            self.last.fill(self.t)
            worst = 0
        self.t += 1
        if worst > self.max_idle:
            self.max_idle = worst
        if self.enforce and worst >= self.bound:
            raise FairnessError(f"scheduler {self.name} left a robot idle {worst} instants "
                                f"(stated bound {self.bound})")


class CycleDetector:
    """Two ways an execution provably never gathers.

    * An exact repeat of (positions, scheduler phase) under a deterministic
      scheduler, stop policy and frames (or frame-invariant decisions), with no
      frame-dependent tie taken in between: Brent's algorithm, one checkpoint
      moved at powers of two, so memory stays O(n) on long runs.
    * A fixed point: a whole epoch in which no robot moved and no tie was taken
      (frame-invariant algorithms: the same views give the same decisions).
    """

    def __init__(self, *, repeats: bool, fixed_points: bool, period):
        self.repeats, self.fixed_points, self.period = repeats, fixed_points, period
        self.ck_key, self.ck_t, self.power = None, 0, 1
        self.last_tie = -1
        self.epoch_tie = self.epoch_moved = False

    def before(self, t: int, key) -> dict | None:
        """Checked before instant t: has the state of instant t been seen?"""
        if not self.repeats:
            return None
        key = (key, t % self.period)
        if self.ck_key is not None and self.last_tie < self.ck_t and key == self.ck_key:
            return {"start": self.ck_t, "length": t - self.ck_t, "kind": "exact repeat"}
        if self.ck_key is None or self.last_tie >= self.ck_t or t - self.ck_t >= self.power:
            if self.ck_key is not None and t - self.ck_t >= self.power:
                self.power *= 2
            self.ck_key, self.ck_t = key, t
        return None

    def restart(self, t: int) -> None:
        """Forget the checkpoint: the states before ``t`` are in other units."""
        self.ck_key, self.ck_t, self.power = None, t, 1

    def note(self, t: int, report: InstantReport) -> None:
        if report.tie:
            self.last_tie = t
            self.epoch_tie = True
        if report.moved:
            self.epoch_moved = True

    def epoch_end(self, t: int, gathered: bool) -> dict | None:
        found = None
        if self.fixed_points and not gathered and not self.epoch_tie and not self.epoch_moved:
            found = {"start": t, "length": 0, "kind": "fixed point: no robot moved in a whole epoch"}
        self.epoch_tie = self.epoch_moved = False
        return found


class ClosureWindow:
    """Lemma clos, watched, for both loops: once gathered, every correct robot must
    complete one more whole cycle begun at the gathering or after it (in SSYNC:
    be activated once more; in the event loop: look at the gathered state, then end
    its move) with the robots still gathered; then the run says ``gathered``.

    Luminous robots may change their lights while they stay. When the algorithm
    keeps every robot on the point whatever lights they show there (the event
    loop asks it, :func:`~gatherlab.engine.asynchrony.lights_keep_gathering`),
    that is the window. Otherwise a light that changes while they are gathered is
    a new state that each must see (:meth:`restart`), and the event loop also
    confirms a gathered state that repeats exactly under a deterministic schedule."""

    label = "Lemma clos: a gathered configuration stays gathered"

    def __init__(self, n: int):
        self.n = n
        self.at: int | None = None       # the instant (event) it gathered
        self.epochs = 0                  # epochs begun (SSYNC) or done (events) when it gathered
        self.since = 0                   # the Looks that count: at this event or after it
        self.pending: np.ndarray | None = None
        self.left = 0

    def open(self, t: int, epochs: int, crashed=()) -> None:
        self.at, self.epochs = t, epochs
        self.restart(t, crashed)

    def restart(self, t: int, crashed=()) -> None:
        """Every correct robot again, with a Look at ``t`` or after it (the gathering's
        instant and epochs kept)."""
        self.since = t
        self.pending = np.ones(self.n, dtype=bool)
        self.pending[list(crashed)] = False
        self.left = int(np.count_nonzero(self.pending))

    @property
    def complete(self) -> bool:
        return self.at is not None and self.left == 0

    def tick(self, t: int, active: np.ndarray, gathered: bool) -> dict | None:
        """After instant t-1 -> t; a violation when a gathered configuration broke up."""
        if self.at is None:
            return None
        if not gathered:
            return self.broken(t, "a gathered configuration did not stay gathered")
        assert self.pending is not None  # open() made it
        self.left -= int(np.count_nonzero(self.pending[active]))
        self.pending[active] = False
        return None

    def cycle(self, r: int, looked: int) -> None:
        """The event loop: robot r ended a cycle whose Look was at event ``looked``."""
        if self.at is not None and looked >= self.since and self.pending is not None and self.pending[r]:
            self.pending[r] = False
            self.left -= 1

    def crash(self, r: int) -> None:
        """Robot r crashed: the window does not wait for it."""
        self.cycle(r, self.since)

    def broken(self, t: int, detail: str) -> dict:
        """The gathered state came apart at ``t``: the window closes, and the violation."""
        self.at, self.pending, self.left = None, None, 0
        return {"claim": "closure", "label": self.label, "instant": t, "detail": detail}


#: A recorded trajectory holds at most this many positions (robots × kept
#: configurations); past it only every k-th configuration is kept, k a power of two.
RECORD_MAX_POSITIONS = 20_000_000
#: ``record=True`` (``run --plot``) is refused beyond this many robots.
RECORD_MAX_ROBOTS = 10_000


def check_record(n: int) -> None:
    """Refuse to record (``run --plot``) a run of more than :data:`RECORD_MAX_ROBOTS` robots."""
    if n > RECORD_MAX_ROBOTS:
        raise GatherlabError(f"record (run --plot) keeps the configurations: at most {RECORD_MAX_ROBOTS} "
                             f"robots, but n = {n}")


class Trajectory:
    """The configurations of a recorded run, in bounded memory: every one while
    robots × configurations stays within :data:`RECORD_MAX_POSITIONS`, then every
    second one of those kept, and so on (the start and the last are always kept)."""

    def __init__(self, n: int, start):
        self.n, self.stride, self.kept = n, 1, [(0, start)]

    def keeps(self, t: int) -> bool:
        return t % self.stride == 0

    def add(self, t: int, configuration) -> None:
        self.kept.append((t, configuration))
        if len(self.kept) * self.n > RECORD_MAX_POSITIONS:
            self.stride *= 2
            self.kept = [(u, c) for u, c in self.kept if u % self.stride == 0]

    def finish(self, last, t: int) -> list:
        if self.kept[-1][0] != t:
            self.kept.append((t, last))
        return [c for _, c in self.kept]


class Rescaler:
    """Brings a float run whose coordinates leave the range of its predicates
    back into it, where that is exact: every coordinate and σ times ``2**e``
    (``e`` puts the largest coordinate in [1/2, 1)). Scaling by a power of two
    commutes with every float operation (no rounding changes), and a
    frame-invariant algorithm's decisions commute with scaling, so the rescaled
    run is the image of the one that could not be computed. Refused (the run
    stops with ``float range exceeded``) for other algorithms, when a coordinate
    or a σ would not stay exact, or when the range is still exceeded after it.
    """

    def __init__(self, enabled: bool, movement):
        self.enabled, self.movement = enabled, movement
        self.exponent = 0  # the state is the true configuration times 2**exponent
        self.events: list[dict] = []

    def apply(self, backend, state, t: int):
        """The rescaled state, or None (nothing changed)."""
        if not self.enabled:
            return None
        pts = np.asarray(backend.positions(state), dtype=np.float64).reshape(-1, 2)
        e = range_exponent(pts)
        if e is None or not self.movement.rescale(e):
            return None
        self.exponent += e
        self.events.append({"instant": t, "exponent": e})
        scaled = np.ldexp(pts, e)
        if isinstance(state, np.ndarray):
            return backend.start(scaled)
        return Configuration(tuple(map(tuple, scaled.tolist())))

    def length(self, x: float) -> float:
        return _ldexp(x, -self.exponent) if self.exponent else x

    def point(self, p):
        return (_ldexp(p[0], -self.exponent), _ldexp(p[1], -self.exponent)) if self.exponent else p

    def configuration(self, config):
        return Configuration(tuple(map(self.point, config.positions))) if self.exponent else config


def range_exponent(points) -> int | None:
    """The ``e`` for which ``points * 2**e`` has its largest coordinate in [1/2, 1)
    and is back in the float range, when that scaling is exact; else None."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    top = float(np.abs(pts).max()) if len(pts) else 0.0
    if not (0 < top < math.inf):
        return None
    e = -math.frexp(top)[1]
    scaled = np.ldexp(pts, e)
    if not np.array_equal(np.ldexp(scaled, -e), pts) or float_verdict(scaled, 0.0) == Outcome.RANGE:
        return None
    return e


def _ldexp(x: float, e: int) -> float:
    """``x * 2**e``, infinite where that overflows (a distance travelled beyond
    the float range; never a coordinate, which stays in the start's hull)."""
    try:
        return math.ldexp(x, e)
    except OverflowError:
        return math.copysign(math.inf, x)


class PrecisionGuard:
    """Stops a run whose arithmetic can no longer be trusted to decide.

    Exact: a coordinate's numerator or denominator outgrew ``max_bits``. Float:
    the configuration is so small against its distance from the origin that the
    tolerance no longer covers the rounding of the coordinates (bounding-box side
    ``< 8 * 2^-52 * max|coordinate| / rel_tol``).
    """

    def __init__(self, kernel, max_bits: int):
        self.exact = kernel.exact
        self.rel_tol = getattr(kernel, "rel_tol", 0.0)
        self.max_bits = max_bits
        self.size: int | None = None

    def start(self, backend, state) -> Outcome | None:
        """The start's own verdict: too large already (exact), out of float range."""
        if self.exact:
            self.size = backend.size(state)
            return Outcome.TOO_LARGE if self.size is not None and self.size > self.max_bits else None
        return Outcome.RANGE if float_range_exceeded(backend.points(state)) else None

    def check(self, backend, state, report: InstantReport, gathered: bool) -> Outcome | None:
        if self.exact:
            if report.size is not None:
                self.size = max(self.size or 0, report.size)
            if self.size is not None and self.size > self.max_bits:
                return Outcome.TOO_LARGE
            return None
        if gathered:  # the closure window: one point, nothing for a predicate to square
            return None
        return float_verdict(backend.points(state), self.rel_tol)


#: Float predicates square coordinates and distances: beyond this their squares
#: overflow, and distances below the floor have squares that underflow to
#: subnormals or zero. Exact arithmetic has no such range.
FLOAT_MAX, FLOAT_MIN_SIZE = 2.0 ** 500, 2.0 ** -500


def _box(points):
    """(largest |coordinate|, larger side of the bounding box): two reductions."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    x, y = pts[:, 0], pts[:, 1]  # (a column's reduction: a third of the time of one along axis 0)
    x0, y0, x1, y1 = float(x.min()), float(y.min()), float(x.max()), float(y.max())
    if x0 != x0 or y0 != y0 or x1 != x1 or y1 != y1:  # NaN
        return math.nan, math.inf
    top = max(-x0, -y0, x1, y1)
    if not top <= FLOAT_MAX:  # out of range: the span, which could overflow, is not needed
        return top, math.inf
    return top, max(x1 - x0, y1 - y0)


def float_verdict(points, rel_tol: float, gathered: bool = False) -> Outcome | None:
    """``float range exceeded``, ``float precision exhausted`` (not once gathered) or None."""
    if len(points) == 0:
        return None
    top, size = _box(points)
    if not (top <= FLOAT_MAX) or 0 < size < FLOAT_MIN_SIZE:  # (a NaN fails the first test too)
        return Outcome.RANGE
    if not gathered and rel_tol > 0 and 0 < size and size * rel_tol < _ROUNDING * top:
        return Outcome.PRECISION
    return None


def float_range_exceeded(points) -> bool:
    """A coordinate beyond 2^500 (about 3e150), or robots not all at one point whose
    bounding box is below 2^-500 across: float predicates would be wrong here."""
    return float_verdict(points, 0.0) == Outcome.RANGE


def resolution_lost(points, rel_tol: float) -> bool:
    """The float tolerance no longer covers the rounding of these coordinates:
    ``rel_tol * size < 8 * 2^-52 * max|coordinate|``, with size the larger side of
    the bounding box (cheap, and the same for any multiplicities)."""
    if len(points) < 2:
        return False
    return float_verdict(points, rel_tol) == Outcome.PRECISION


class Progress:
    """An observer that reports the run's progress every ``every`` seconds of wall time."""

    needs_steps = False

    def __init__(self, emit: Callable[[str], None], every: float = 5.0):
        self.emit, self.every = emit, every
        self.t0 = self.last = time.monotonic()

    def start(self, state, backend) -> list[dict]:
        return []

    def step(self, t, before, after, report) -> list[dict]:
        now = time.monotonic()
        if now - self.last >= self.every:
            self.last = now
            self.emit(f"[{now - self.t0:6.1f} s] {report.unit} {t}, case {report.case}")
        return []

    def finish(self, outcome, t, cycle, cases_seen) -> list[dict]:
        return []


def _checked_active(scheduler, t: int, n: int) -> np.ndarray:
    """A scheduler of your own's set of instant t, as the contract states it (a sorted, non-empty
    index array of robots 0..n-1); anything else, or an exception, is one line naming the instant."""
    name = getattr(scheduler, "name", type(scheduler).__name__)
    try:
        a = np.asarray(scheduler.active(t))
    except GatherlabError:
        raise
    except Exception as err:  # noqa: BLE001 - a scheduler's code: one line, never a traceback
        raise GatherlabError(f"instant {t}: scheduler {name} raised {type(err).__name__}: {str(err)[:120]}") from None
    if not (a.ndim == 1 and len(a) > 0 and np.issubdtype(a.dtype, np.integer) and bool(((a >= 0) & (a < n)).all())
            and bool((np.diff(a) > 0).all())):
        raise GatherlabError(f"instant {t}: scheduler {name} activates {str(a.tolist())[:60]}, not a sorted, "
                             f"non-empty set of robots 0..{n - 1} (gatherlab check-scheduler {name} checks it)")
    return a


class Simulation:
    """Run one execution. All randomness comes from the objects passed in, which
    :func:`gatherlab.simulate` builds from one seed (:mod:`gatherlab._random`).

    ``engine`` is ``"faithful"`` or ``"fast"`` (the algorithm's vectorized path,
    for algorithms that provide one); ``observers`` watch every instant.
    """

    def __init__(self, initial, *, algorithm, scheduler, movement, frames, kernel, detection: str = "strong",
                 max_instants: int = 100_000, max_bits: int = 4096, record: bool = False,
                 parameters: dict | None = None, spec: dict | None = None, seed=None,
                 observers: Sequence[Observer] = (), engine: str = "faithful", loops=None):
        self.initial = initial
        self.algorithm, self.scheduler, self.movement, self.frames = algorithm, scheduler, movement, frames
        self.kernel, self.detection = kernel, detection
        self.max_instants, self.max_bits = int(max_instants), int(max_bits)
        self.record = record
        self.parameters = parameters or {}
        self.spec = spec
        self.seed = seed
        self.observers = list(observers)
        #: a recogniser of loops up to similarity (``after(t, positions, active, report)`` -> a cycle record
        #: or None, :mod:`gatherlab.experiments.loops`), asked after every instant before the robots gather
        self.loops = loops
        self.backend = make_backend(engine, algorithm=algorithm, kernel=kernel, detection=detection,
                                    frames=frames, movement=movement)
        n = len(initial) if isinstance(initial, np.ndarray) else initial.n
        if record:
            check_record(n)
        if not self.backend.records_steps and any(o.needs_steps for o in self.observers):
            raise GatherlabError("an observer needs the per-robot steps, which only the faithful engine records "
                                 "(engine='faithful')")

    def run(self) -> RunResult:
        try:
            return self._run()
        finally:  # a rescaled run scaled its stop policy's σ: the next run starts from the one given
            unscale = getattr(self.movement, "unscale", None)
            if unscale is not None:
                unscale()

    def _run(self) -> RunResult:
        wall = time.perf_counter()
        be = self.backend
        n = len(self.initial) if isinstance(self.initial, np.ndarray) else self.initial.n
        state = be.start(self.initial)
        violations: list[dict] = []
        for o in self.observers:
            violations.extend(o.start(state, be))
        trajectory = None
        cases: list[str] = []
        case_instants: dict[str, int] = {}
        distance, activations = 0.0, 0
        invariant = capabilities(self.algorithm).frame_invariant
        clock = EpochClock(n)
        fairness = FairnessCheck(n, self.scheduler.bound, self.scheduler.name)
        cycles = CycleDetector(
            repeats=(self.scheduler.deterministic and self.movement.deterministic
                     and (self.frames.deterministic or invariant)),
            fixed_points=invariant, period=self.scheduler.period)
        closure = ClosureWindow(n)
        guard = PrecisionGuard(self.kernel, self.max_bits)
        # the built-in schedulers give sorted non-empty sets of robots; any other's are checked at every instant
        trusted = type(self.scheduler) in (Fsync, RoundRobin, RandomFair, Replay)
        cycle = None
        outcome: Outcome | None = guard.start(be, state)  # not one instant computed on such a start
        rescaler = Rescaler(not self.kernel.exact and invariant, self.movement)
        if outcome == Outcome.RANGE:
            state, outcome = self._rescale(rescaler, be, state, 0, guard)
        # a scheduler that declares any_fair (the random one) stands for any fair SSYNC
        # scheduler, which can keep a bivalent start from gathering; a given schedule
        # (fsync, round-robin, replay) is run as it is (under fsync the centre of gravity gathers there)
        if outcome is None and be.bivalent(state) and self.scheduler.any_fair:
            outcome = Outcome.BIVALENT
        elif outcome is None and be.gathered(state):
            closure.open(0, 0)

        if self.record:
            trajectory = Trajectory(n, rescaler.configuration(be.configuration(state)))
        t = 0
        while outcome is None:
            if closure.complete:
                outcome = Outcome.GATHERED
                break
            if t >= self.max_instants:
                outcome = Outcome.GATHERED if closure.at is not None else Outcome.BUDGET
                break
            if closure.at is None:
                cycle = cycles.before(t, be.key(state))
                if cycle:
                    outcome = Outcome.CYCLE
                    break
            active = self.scheduler.active(t) if trusted else _checked_active(self.scheduler, t, n)
            before = state
            try:
                state, report = be.step(state, t, active)
            except (FloatingPointError, OverflowError):
                if self.kernel.exact:
                    raise
                outcome = Outcome.RANGE  # a float operation overflowed or was invalid
                break
            activations += len(active)
            fairness.tick(active)
            if closure.at is None:  # the cases visited on the way to gathering
                if not cases or cases[-1] != report.case:
                    cases.append(report.case)
                case_instants[report.case] = case_instants.get(report.case, 0) + 1
            cycles.note(t, report)
            if report.moved:
                distance += rescaler.length(report.distance)
            for o in self.observers:
                violations.extend(o.step(t, before, state, report))
            t += 1
            if trajectory is not None and trajectory.keeps(t):
                trajectory.add(t, rescaler.configuration(be.configuration(state)))
            outcome = guard.check(be, state, report, closure.at is not None)
            if outcome == Outcome.RANGE:
                state, outcome = self._rescale(rescaler, be, state, t, guard)
                if outcome is None:
                    cycles.restart(t)
            if outcome:
                break
            epoch_ended = clock.tick(active)
            gathered = be.gathered(state)
            if closure.at is not None:
                broken = closure.tick(t, active, gathered)
                if broken:
                    violations.append(broken)
            elif gathered:
                closure.open(t, clock.done + (0 if epoch_ended else 1))
            if epoch_ended:
                cycle = cycles.epoch_end(t, closure.at is not None)
                if cycle:
                    outcome = Outcome.CYCLE
                    break
            if self.loops is not None and closure.at is None and not rescaler.exponent:
                cycle = self.loops.after(t, be.positions(state), active, report)
                if cycle:
                    outcome = Outcome.CYCLE
                    break

        seen = list(case_instants) + ([be.case(state)] if outcome == Outcome.CYCLE else [])
        for o in self.observers:
            violations.extend(o.finish(outcome, t, cycle, seen))
        gathered_run = outcome == Outcome.GATHERED
        final = [rescaler.point(p) for p in be.positions(state)] if rescaler.exponent else be.positions(state)
        out = self.kernel.to_output
        point = [out(final[0][0]), out(final[0][1])] if gathered_run else None
        assert outcome is not None and (closure.at is not None or not gathered_run)
        return RunResult(
            outcome=outcome, gathered=gathered_run, instants=closure.at if closure.at is not None and gathered_run else t,
            epochs=closure.epochs if gathered_run else clock.started,
            point=point, n=n, seed=self.seed, cases=cases, case_instants=case_instants,
            distance=distance, activations=activations, violations=violations, cycle=cycle,
            fairness={"bound": fairness.bound, "max_idle": fairness.max_idle}, max_bits=guard.size,
            parameters=self.parameters, engine=be.name, wall_seconds=round(time.perf_counter() - wall, 6),
            # a million positions would swamp the JSON: beyond 100,000 robots only
            # the outcome and the gathering point are reported
            final=self.kernel.to_outputs(final) if n <= 100_000 else None,
            spec=self.spec, rescaled=rescaler.events, suspected=getattr(self.loops, "suspected", None),
            trajectory=None if trajectory is None else trajectory.finish(
                rescaler.configuration(be.configuration(state)), t))

    def _rescale(self, rescaler: Rescaler, be, state, t: int, guard: PrecisionGuard):
        """(state, outcome) after an attempt to rescale a float run out of range."""
        new = rescaler.apply(be, state, t)
        if new is None:
            return state, Outcome.RANGE
        for o in self.observers:
            hook = getattr(o, "rescaled", None)
            if hook is not None:
                hook(new, be)
        return new, guard.start(be, new)
