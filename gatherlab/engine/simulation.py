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
  moves stop here rather than slow to a halt.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..model.configuration import Configuration
from .transition import Step, transition

OUTCOMES = ("gathered", "not gathered within budget", "cycle detected", "bivalent: impossible",
            "exact numbers too large")


def bits(p) -> int:
    """Size of an exact point: the longest numerator or denominator, in bits."""
    return max(max(c.numerator.bit_length(), c.denominator.bit_length()) for c in p)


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
    final: list = field(default_factory=list)
    trajectory: list | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        d = {k: v for k, v in self.__dict__.items() if k != "trajectory"}
        return d


class Simulation:
    """Run one execution. All randomness comes from the objects passed in, which
    :func:`gatherlab.simulate` builds from one seed."""

    def __init__(self, initial: Configuration, *, algorithm, scheduler, movement, frames,
                 kernel, detection: str = "strong", max_instants: int = 100_000,
                 max_bits: int = 4096,
                 record: bool = False, parameters: dict | None = None, seed=None,
                 check_claims: bool = False):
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

    def step(self, config: Configuration, t: int) -> Step:
        active = self.scheduler.activate(t)
        frames = {r: self.frames.frame(r, config.positions[r], t) for r in active}
        stop = self.movement.stop
        return transition(config, active, frames=frames, algorithm=self.algorithm,
                          kernel=self.kernel, detection=self.detection,
                          stop=lambda r, q, d: stop(r, q, d, t))

    def run(self) -> RunResult:
        n = self.initial.n
        config = self.initial
        out = self.kernel.to_output
        trajectory = [config] if self.record else None
        cases: list[str] = []
        case_instants: dict[str, int] = {}
        violations: list[dict] = []
        distance = 0.0
        activations = 0
        bound = self.scheduler.bound
        idle = [0] * n
        max_idle = 0
        epoch_pending = set(range(n))
        epochs_done = 0
        gathered_at = None
        closure_pending = None
        cycle = None
        outcome = None
        can_cycle = (self.scheduler.deterministic and self.movement.deterministic
                     and (self.frames.policy != "random" and self.frames.policy != "chirality"
                          or getattr(self.algorithm, "frame_invariant", False)))
        invariant = getattr(self.algorithm, "frame_invariant", False)
        # Brent's cycle detection on the state (positions, scheduler phase): one
        # checkpoint, moved at powers of two, so memory stays O(n) on long runs.
        ck_state, ck_t, ck_power = None, 0, 1
        monitors = None
        if self.check_claims:
            from ..claims.monitors import SAFETY, Analysis, check_configuration, check_transition

            # closure has its own epoch-long check below
            monitors = {c: SAFETY[c] for c in SAFETY if c != "closure"}
            analysis = Analysis(config, self.kernel)
            violations.extend(f.to_dict() for f in check_configuration(config, 0, self.kernel, analysis=analysis))
        last_tie = -1
        epoch_tie = epoch_moved = False
        gathered_epochs = 0
        exact = self.kernel.exact
        size = max(bits(p) for p in config.points) if exact else None

        if config.is_bivalent:
            outcome = "bivalent: impossible"
        elif config.is_gathered:
            gathered_at = 0
            closure_pending = set(range(n))

        t = 0
        while outcome is None:
            if gathered_at is not None and not closure_pending:
                outcome = "gathered"
                break
            if t >= self.max_instants:
                outcome = "gathered" if gathered_at is not None else "not gathered within budget"
                break
            if can_cycle and gathered_at is None:
                state = (config.positions, t % self.scheduler.period)
                if ck_state is not None and last_tie < ck_t and state == ck_state:
                    cycle = {"start": ck_t, "length": t - ck_t, "kind": "exact repeat"}
                    outcome = "cycle detected"
                    break
                if ck_state is None or last_tie >= ck_t or t - ck_t >= ck_power:
                    if ck_state is not None and t - ck_t >= ck_power:
                        ck_power *= 2
                    ck_state, ck_t = state, t

            step = self.step(config, t)
            active = {s.robot for s in step.steps}
            activations += len(active)
            for i in range(n):
                idle[i] = 0 if i in active else idle[i] + 1
            worst = max(idle)
            max_idle = max(max_idle, worst)
            if worst >= bound:
                raise FairnessError(
                    f"scheduler {self.scheduler.name} left a robot idle {worst} instants "
                    f"(stated bound {bound})")
            case = step.case
            if gathered_at is None:  # the cases visited on the way to gathering
                if not cases or cases[-1] != case:
                    cases.append(case)
                case_instants[case] = case_instants.get(case, 0) + 1
            if any(s.tie for s in step.steps):
                last_tie = t
                epoch_tie = True
            for s in step.steps:
                if s.stop != config.positions[s.robot]:
                    epoch_moved = True
                    distance += math.sqrt(float(self.kernel.sq_dist(config.positions[s.robot], s.stop)))
                    if exact:
                        size = max(size, bits(s.stop))
            if monitors is not None:
                after = Analysis(step.after, self.kernel)
                violations.extend(f.to_dict() for f in check_transition(
                    step, t, self.kernel, claims=monitors, before=analysis, after=after))
                analysis = after
            config = step.after
            t += 1
            if trajectory is not None:
                trajectory.append(config)
            if exact and size > self.max_bits:
                outcome = "exact numbers too large"
                break

            epoch_pending -= active
            epoch_done_now = not epoch_pending
            if epoch_done_now:
                epochs_done += 1
                epoch_pending = set(range(n))

            if gathered_at is not None:
                if not config.is_gathered:
                    violations.append({"claim": "closure", "label": "Lemma clos: a gathered configuration "
                                       "stays gathered", "instant": t,
                                       "detail": "a gathered configuration did not stay gathered"})
                    gathered_at, closure_pending = None, None
                else:
                    closure_pending -= active
            elif config.is_gathered:
                gathered_at = t
                closure_pending = set(range(n))
                gathered_epochs = epochs_done + (0 if epoch_done_now else 1)

            if epoch_done_now:
                if gathered_at is None and invariant and not epoch_tie and not epoch_moved:
                    cycle = {"start": t, "length": 0, "kind": "fixed point: no robot moved in a whole epoch"}
                    outcome = "cycle detected"
                    break
                epoch_tie = epoch_moved = False

        if monitors is not None and outcome == "cycle detected":
            from ..claims.monitors import progress_failures

            seen = list(case_instants) + [Analysis(config, self.kernel).case]
            violations.extend(f.to_dict() for f in progress_failures(
                n, seen, t, f"{cycle['kind']} (instant {cycle['start']}, length {cycle['length']})",
                self.detection))
        instants = gathered_at if outcome == "gathered" else t
        epochs = gathered_epochs if outcome == "gathered" else epochs_done + (
            0 if epoch_pending == set(range(n)) else 1)
        point = None
        if outcome == "gathered":
            p = config.positions[0]
            point = [out(p[0]), out(p[1])]
        return RunResult(
            outcome=outcome, gathered=outcome == "gathered", instants=instants, epochs=epochs,
            point=point, n=n, seed=self.seed, cases=cases, case_instants=case_instants,
            distance=distance, activations=activations, violations=violations, cycle=cycle,
            fairness={"bound": bound, "max_idle": max_idle}, max_bits=size, parameters=self.parameters,
            final=[[out(x), out(y)] for x, y in config.positions], trajectory=trajectory)
