"""The thin stateful shell around :func:`transition`: clocks, checks, outcome.

Outcomes (issued in one place, :meth:`Simulation.run`):

* ``gathered``: every robot on one point; closure is then checked for at least one
  more whole epoch (a break is recorded in ``violations`` and the run goes on);
* ``not gathered within budget``: ``max_instants`` ran out;
* ``cycle detected``: a configuration repeated exactly (``cycle.start`` is an
  instant whose configuration recurs ``cycle.length`` instants later), with the
  scheduler in the same phase, under a deterministic scheduler and movement, with no
  frame-dependent tie taken in between; or a whole epoch passed without any robot
  moving and without a tie (a fixed point, under any scheduler);
* ``bivalent: impossible``: the start is bivalent (two points, n/2 robots each),
  from where no deterministic algorithm can gather;
* ``exact numbers too large``: exact mode only, a coordinate's numerator or
  denominator outgrew ``max_bits`` bits. Each new SEC centre computed from moved
  robots can double the size of the numbers, so long exact runs with non-rigid
  moves stop here rather than slow to a halt;
* ``float precision exhausted``: float mode only, the configuration has become so
  small against its distance from the origin that the tolerance no longer
  covers the rounding of the coordinates (bounding-box side
  ``< 8 * 2^-52 * max|coordinate| / rel_tol``): from there on float
  predicates decide by round-off, and the run stops rather than report an
  artefact as an outcome.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..model.configuration import Configuration
from .transition import apply_moves, decide_step

OUTCOMES = ("gathered", "not gathered within budget", "cycle detected", "bivalent: impossible",
            "exact numbers too large", "float precision exhausted")
_ROUNDING = 8 * 2.0 ** -52


def bits(p) -> int:
    """Size of an exact point: the longest numerator or denominator, in bits."""
    return max(max(c.numerator.bit_length(), c.denominator.bit_length()) for c in p)


def resolution_lost(points, rel_tol: float) -> bool:
    """The float tolerance no longer covers the rounding of these coordinates:
    ``rel_tol * size < 8 * 2^-52 * max|coordinate|``, with size the larger side of
    the bounding box (cheap, and the same for any multiplicities)."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(pts) < 2 or rel_tol <= 0:
        return False
    size = float((pts.max(axis=0) - pts.min(axis=0)).max())
    return 0 < size and size * rel_tol < _ROUNDING * float(np.abs(pts).max())


class FairnessError(RuntimeError):
    """A scheduler broke the fairness bound it stated (a bug in the scheduler)."""


@dataclass
class RunResult:
    """What a run reports; ``to_dict`` is the JSON of ``gatherlab run --json``."""

    outcome: str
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
    wall_seconds: float = 0.0
    final: list | None = field(default_factory=list)
    trajectory: list | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        d = {k: v for k, v in self.__dict__.items() if k != "trajectory"}
        return d


@dataclass
class Summary:
    """What the run loop needs to know of one instant, from any engine."""

    active: np.ndarray
    moved: bool
    distance: float
    case: str
    tie: bool = False
    size: int | None = None
    failures: list = field(default_factory=list)


class FaithfulBackend:
    """Every active robot looks through its own frame and computes on its own view."""

    name = "faithful"

    def __init__(self, sim: "Simulation"):
        self.sim = sim
        self.monitors = None
        if sim.check_claims:
            from ..claims.monitors import SAFETY

            # closure has its own epoch-long check in the run loop
            self.monitors = {c: SAFETY[c] for c in SAFETY if c != "closure"}

    def start(self, config):
        self.analysis = None
        failures = []
        if self.monitors is not None:
            from ..claims.monitors import Analysis, check_configuration

            self.analysis = Analysis(config, self.sim.kernel)
            failures = [f.to_dict() for f in check_configuration(config, 0, self.sim.kernel, analysis=self.analysis)]
        return config, failures

    def decide(self, config, t: int, active: np.ndarray):
        """(robot, decision, global destination) for every active robot."""
        sim = self.sim
        frames = {int(r): sim.frames.frame(int(r), config.positions[r], t) for r in active}
        return decide_step(config, frames.keys(), frames=frames, algorithm=sim.algorithm, kernel=sim.kernel,
                           detection=sim.detection)

    def step(self, config, t: int, active: np.ndarray):
        sim = self.sim
        k = sim.kernel
        stop = sim.movement.stop
        step = apply_moves(config, self.decide(config, t, active), kernel=k, stop=lambda r, q, d: stop(r, q, d, t))
        moved, distance, size = False, 0.0, None
        for s in step.steps:
            q = config.positions[s.robot]
            if s.stop != q:
                moved = True
                distance += math.sqrt(float(k.sq_dist(q, s.stop)))
                if k.exact:
                    size = max(size or 0, bits(s.stop))
        failures = []
        if self.monitors is not None:
            from ..claims.monitors import Analysis, check_transition

            after = Analysis(step.after, k)
            failures = [f.to_dict() for f in check_transition(step, t, k, claims=self.monitors,
                                                              before=self.analysis, after=after)]
            self.analysis = after
        return step.after, Summary(active, moved, distance, step.case, any(s.tie for s in step.steps),
                                   size, failures)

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
        from ..claims.monitors import Analysis

        return Analysis(config, self.sim.kernel).case

    def configuration(self, config):
        return config


class Simulation:
    """Run one execution. All randomness comes from the objects passed in, which
    :func:`gatherlab.simulate` builds from one seed. ``engine`` is ``"faithful"``
    or ``"fast"`` (:mod:`gatherlab.engine.fast`, for algorithms that have one)."""

    def __init__(self, initial: Configuration, *, algorithm, scheduler, movement, frames,
                 kernel, detection: str = "strong", max_instants: int = 100_000,
                 max_bits: int = 4096, record: bool = False, parameters: dict | None = None, seed=None,
                 check_claims: bool = False, engine: str = "faithful"):
        self.initial = initial
        self.algorithm = algorithm
        self.scheduler = scheduler
        self.movement = movement
        self.frames = frames
        self.kernel = kernel
        self.detection = detection
        self.max_instants = int(max_instants)
        self.max_bits = int(max_bits)
        self.record = record
        self.parameters = parameters or {}
        self.seed = seed
        self.check_claims = check_claims
        if engine == "fast":
            from .fast import ExactGlobalBackend, FastBackend

            self.backend = ExactGlobalBackend(self) if kernel.exact else FastBackend(self)
        else:
            self.backend = FaithfulBackend(self)

    def run(self) -> RunResult:
        wall = time.perf_counter()
        be = self.backend
        n = len(self.initial) if isinstance(self.initial, np.ndarray) else self.initial.n
        out = self.kernel.to_output
        state, violations = be.start(self.initial)
        trajectory = [be.configuration(state)] if self.record else None
        cases: list[str] = []
        case_instants: dict[str, int] = {}
        distance = 0.0
        activations = 0
        bound = self.scheduler.bound
        idle = np.zeros(n, dtype=np.int64)
        max_idle = 0
        epoch_pending = np.ones(n, dtype=bool)
        epoch_left = n
        epochs_done = 0
        gathered_at = None
        closure_pending = closure_left = None
        cycle = None
        outcome = None
        can_cycle = (self.scheduler.deterministic and self.movement.deterministic
                     and (self.frames.policy not in ("random", "chirality")
                          or getattr(self.algorithm, "frame_invariant", False)))
        invariant = getattr(self.algorithm, "frame_invariant", False)
        # Brent's cycle detection on the state (positions, scheduler phase): one
        # checkpoint, moved at powers of two, so memory stays O(n) on long runs.
        ck_state, ck_t, ck_power = None, 0, 1
        last_tie = -1
        epoch_tie = epoch_moved = False
        gathered_epochs = 0
        exact = self.kernel.exact
        size = be.size(state) if exact else None

        if be.bivalent(state):
            outcome = "bivalent: impossible"
        elif be.gathered(state):
            gathered_at = 0
            closure_pending, closure_left = np.ones(n, dtype=bool), n

        t = 0
        while outcome is None:
            if gathered_at is not None and not closure_left:
                outcome = "gathered"
                break
            if t >= self.max_instants:
                outcome = "gathered" if gathered_at is not None else "not gathered within budget"
                break
            if can_cycle and gathered_at is None:
                key = (be.key(state), t % self.scheduler.period)
                if ck_state is not None and last_tie < ck_t and key == ck_state:
                    cycle = {"start": ck_t, "length": t - ck_t, "kind": "exact repeat"}
                    outcome = "cycle detected"
                    break
                if ck_state is None or last_tie >= ck_t or t - ck_t >= ck_power:
                    if ck_state is not None and t - ck_t >= ck_power:
                        ck_power *= 2
                    ck_state, ck_t = key, t

            active = self.scheduler.active(t)
            state, sm = be.step(state, t, active)
            activations += len(active)
            idle += 1
            idle[active] = 0
            worst = int(idle.max())
            max_idle = max(max_idle, worst)
            if worst >= bound:
                raise FairnessError(
                    f"scheduler {self.scheduler.name} left a robot idle {worst} instants "
                    f"(stated bound {bound})")
            if gathered_at is None:  # the cases visited on the way to gathering
                if not cases or cases[-1] != sm.case:
                    cases.append(sm.case)
                case_instants[sm.case] = case_instants.get(sm.case, 0) + 1
            if sm.tie:
                last_tie = t
                epoch_tie = True
            if sm.moved:
                epoch_moved = True
                distance += sm.distance
            if exact and sm.size is not None:
                size = max(size, sm.size)
            violations.extend(sm.failures)
            t += 1
            if trajectory is not None:
                trajectory.append(be.configuration(state))
            if exact and size > self.max_bits:
                outcome = "exact numbers too large"
                break
            if not exact and gathered_at is None and resolution_lost(be.points(state), self.kernel.rel_tol):
                outcome = "float precision exhausted"
                break

            epoch_left -= int(epoch_pending[active].sum())
            epoch_pending[active] = False
            epoch_done_now = epoch_left == 0
            if epoch_done_now:
                epochs_done += 1
                epoch_pending[:] = True
                epoch_left = n

            if gathered_at is not None:
                if not be.gathered(state):
                    violations.append({"claim": "closure", "label": "Lemma clos: a gathered configuration "
                                       "stays gathered", "instant": t,
                                       "detail": "a gathered configuration did not stay gathered"})
                    gathered_at = closure_pending = closure_left = None
                else:
                    closure_left -= int(closure_pending[active].sum())
                    closure_pending[active] = False
            elif be.gathered(state):
                gathered_at = t
                closure_pending, closure_left = np.ones(n, dtype=bool), n
                gathered_epochs = epochs_done + (0 if epoch_done_now else 1)

            if epoch_done_now:
                if gathered_at is None and invariant and not epoch_tie and not epoch_moved:
                    cycle = {"start": t, "length": 0, "kind": "fixed point: no robot moved in a whole epoch"}
                    outcome = "cycle detected"
                    break
                epoch_tie = epoch_moved = False

        if self.check_claims and outcome == "cycle detected":
            from ..claims.monitors import progress_failures

            seen = list(case_instants) + [be.case(state)]
            violations.extend(f.to_dict() for f in progress_failures(
                n, seen, t, f"{cycle['kind']} (instant {cycle['start']}, length {cycle['length']})",
                self.detection))
        instants = gathered_at if outcome == "gathered" else t
        epochs = gathered_epochs if outcome == "gathered" else epochs_done + (0 if epoch_left == n else 1)
        final = be.positions(state)
        point = None
        if outcome == "gathered":
            p = final[0]
            point = [out(p[0]), out(p[1])]
        return RunResult(
            outcome=outcome, gathered=outcome == "gathered", instants=instants, epochs=epochs,
            point=point, n=n, seed=self.seed, cases=cases, case_instants=case_instants,
            distance=distance, activations=activations, violations=violations, cycle=cycle,
            fairness={"bound": bound, "max_idle": max_idle}, max_bits=size, parameters=self.parameters,
            engine=be.name, wall_seconds=round(time.perf_counter() - wall, 6),
            # a million positions would swamp the JSON: beyond 100,000 robots only
            # the outcome and the gathering point are reported
            final=[[out(x), out(y)] for x, y in final] if n <= 100_000 else None,
            trajectory=trajectory)
