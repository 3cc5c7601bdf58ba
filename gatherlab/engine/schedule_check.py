"""``check-scheduler`` for every timing: the SSYNC checks of
:mod:`gatherlab.policies.check` for a scheduler of instants, and these for a
scheduler of ASYNC events (the contract's ``create_events``), run on the event
engine itself:

* ``ASYNC: events the model allows``: every event it gives is one the engine
  accepts (a Look of an idle robot, the end of a Compute in the split models, a
  Move of a robot under way, legal stops), in lc-atomic and in full ASYNC;
* ``ASYNC: fairness bound kept``: no correct robot is left out more than
  ``bound`` events in a row;
* ``ASYNC: deterministic for a seed``: two schedulers built from equal seeds give
  the same events;
* ``ASYNC: declared deterministic honest``: one declaring ``deterministic`` gives
  the same events for every seed;
* ``ASYNC: crashed robots left alone``: a robot put in its ``crashed`` set is
  never scheduled again;
* ``ASYNC: declared options honoured``: each example of each ``event_options``
  field is accepted.

The executions are of a rule that never gathers, so the runs last (every robot
to its mirror image through the centre of gravity of what it sees), from a few
exact starts, in lc-atomic, cm-atomic and full ASYNC. A scheduler's
exception, or something that is no event, is a failure of ``events the model
allows``; a raised exception is never a crash of the checker.

>>> check_scheduler("random").ok
True
"""
from __future__ import annotations

from fractions import Fraction

import numpy as np

from ..algorithms.base import get_algorithm
from ..errors import GatherlabError
from ..geometry.kernel import ExactKernel
from ..model.configuration import Configuration
from ..model.frames import FrameSource
from ..policies.check import CHECKS as SSYNC_CHECKS
from ..policies.check import SchedulerCheck, SchedulerReport, check_ssync_scheduler, scheduler_class
from ..policies.timing import Timing
from .asynchrony import AsyncSimulation
from .outcome import Outcome

ASYNC_CHECKS = ("ASYNC: events the model allows", "ASYNC: fairness bound kept", "ASYNC: deterministic for a seed",
                "ASYNC: declared deterministic honest", "ASYNC: crashed robots left alone",
                "ASYNC: declared options honoured")
#: every check, in the order a report lists them
CHECKS = SSYNC_CHECKS + ASYNC_CHECKS
NS = (2, 3, 5)
SEEDS = (0, 1)
EVENTS = 150
TIMINGS = (Timing("lc-atomic"), Timing("cm-atomic"), Timing("full"))
K = ExactKernel()


class _Mirror:
    """Every robot to its mirror image through the centre of gravity of the robots it sees: the
    robots swap sides around it for ever (the check's executions must not end by gathering)."""

    requires = "strong"
    frame_invariant = False  # (declared so: no loop cuts a check's run short)
    claims = ("closure",)

    def compute(self, view, kernel):
        total = sum(view.counts)
        cx = sum(c * p[0] for p, c in zip(view.points, view.counts)) / total
        cy = sum(c * p[1] for p, c in zip(view.points, view.counts)) / total
        me = view.points[view.me]
        return (2 * cx - me[0], 2 * cy - me[1])


MIRROR = get_algorithm(_Mirror())


def _start(n: int) -> Configuration:
    """n distinct exact points, not all on a line."""
    return Configuration(tuple((Fraction(i * i % 7), Fraction(3 * i % 5 + i)) for i in range(n)))


def _examples(cls, option: str, n: int, timing: Timing = TIMINGS[0]) -> list:
    vals = list(getattr(cls, "event_examples", {}).get(option, ()))
    if option == "events":  # the replay scheduler's events, built for n and the model
        cycle = (["look", 0], ["compute", 0], ["move", 0, "1", True]) if timing.split else (
            ["look", 0], ["move", 0, "1", True])
        built = {"every robot": [[e[0], r, *e[2:]] for r in range(n) for e in cycle]}
        vals = [built.get(v, v) for v in vals]
    return vals


def _configurations(cls, n: int, timing: Timing) -> list[dict]:
    opts = cls.event_options
    first = {o: (_examples(cls, o, n, timing) or [None])[0] for o in opts}
    out = [dict(first)]
    for o in opts:
        for v in _examples(cls, o, n, timing)[1:]:
            out.append({**first, o: v})
    return out


def _play(cls, n: int, seed: int, timing: Timing, options: dict, crash_at: int | None = None):
    """(the events played, the scheduler, the crashed robot or None)."""
    opts = {k: v for k, v in options.items() if v is not None}
    sched = cls.create_events(n, np.random.default_rng(seed), timing=timing, palette=None, rigid=False, kernel=K,
                              **opts)
    crashes = {crash_at: [0]} if crash_at is not None else None
    sim = AsyncSimulation(_start(n), algorithm=MIRROR, scheduler=sched,
                          frames=FrameSource("random", K, seed), kernel=K, detection="strong", sigma=[Fraction(1, 64)] * n,
                          max_events=EVENTS, max_bits=10 ** 7, parameters={}, spec=None, seed=None, crashes=crashes,
                          timing=timing)
    r = sim.run()
    if r.outcome == Outcome.TOO_LARGE:
        raise GatherlabError("the exact numbers outgrew the check's bound")
    return sim.played, sched


def _robots(ev) -> tuple:
    return tuple(ev[1]) if ev[0] == "looks" else (ev[1],)


def check_async_scheduler(cls) -> list[SchedulerCheck]:
    """The ASYNC checks of a completed scheduler class (see the module docstring)."""
    fails: dict[str, str] = {}
    played = 0

    def fail(check: str, why: str) -> None:
        fails.setdefault(check, why)

    for n in NS:
        for timing in TIMINGS:
            # every example of every option in lc-atomic; the other models with the first of each
            for options in _configurations(cls, n, timing)[:None if timing == TIMINGS[0] else 1]:
                shown = ", ".join(f"{k}={v!r}" for k, v in options.items() if v is not None and k != "events")
                where = f"n = {n}, {timing.model}" + (f", {shown}" if shown else "")
                runs = {}
                for seed in SEEDS:
                    try:
                        events, sched = _play(cls, n, seed, timing, options)
                    except GatherlabError as e:
                        check = "ASYNC: events the model allows" if str(e).startswith("event ") else \
                            "ASYNC: declared options honoured"  # (create_events refused an option's example)
                        fail(check, f"{where}, seed {seed}: {str(e)[:160]}")
                        continue
                    except Exception as e:  # noqa: BLE001 - the scheduler's code: a failure, never a crash
                        fail("ASYNC: declared options honoured", f"{where}, seed {seed}: create_events or next raised "
                                                                 f"{type(e).__name__}: {str(e)[:120]}")
                        continue
                    played += len(events)
                    runs[seed] = events
                    idle = np.zeros(n, dtype=np.int64)
                    for i, ev in enumerate(events):
                        idle += 1
                        idle[list(_robots(ev))] = 0
                        if idle.max() > sched.bound:
                            fail("ASYNC: fairness bound kept", f"{where}, seed {seed}: robot {int(idle.argmax())} is "
                                                               f"left out {int(idle.max())} events in a row by event "
                                                               f"{i} (stated bound {sched.bound})")
                            break
                    if seed != SEEDS[0]:
                        continue  # (a second build and a crash: for the first seed)
                    try:
                        again, _ = _play(cls, n, seed, timing, options)
                    except Exception as e:  # noqa: BLE001
                        fail("ASYNC: deterministic for a seed", f"{where}: a second build raised {type(e).__name__}")
                        continue
                    if again != events:
                        fail("ASYNC: deterministic for a seed", f"{where}: two schedulers of seed {seed} part at "
                                                                f"event {_parting(events, again)}")
                    try:
                        crashed, _ = _play(cls, n, seed, timing, options, crash_at=5)
                    except Exception as e:  # noqa: BLE001
                        fail("ASYNC: crashed robots left alone", f"{where}, seed {seed}: with robot 0 crashed at "
                                                                 f"event 5: {type(e).__name__}: {str(e)[:120]}")
                        continue
                    # in cm-atomic a crash due inside one step of a Compute's end and its Move comes after it
                    at = 6 if timing.compute_moves and len(crashed) > 4 and crashed[4][0] == "compute" else 5
                    late = next((i for i, ev in enumerate(crashed) if i >= at and 0 in _robots(ev)), None)
                    if late is not None:
                        fail("ASYNC: crashed robots left alone", f"{where}, seed {seed}: robot 0 crashed before "
                                                                 f"event 5, yet event {late} is its {crashed[late][0]}")
                if cls.deterministic and len(runs) >= 2 and len({repr(v) for v in runs.values()}) > 1:
                    fail("ASYNC: declared deterministic honest", f"{where}: declared deterministic, but seeds "
                                                                 f"{SEEDS[0]} and {SEEDS[1]} give different events")
    missing = [o for o in cls.event_options if not _examples(cls, o, 3)]
    out = []
    for check in ASYNC_CHECKS:
        if check in fails:
            out.append(SchedulerCheck(check, "fail", fails[check]))
        elif not played:
            out.append(SchedulerCheck(check, "skip", "no event could be played (see the failure above)"))
        elif check == "ASYNC: declared deterministic honest" and not cls.deterministic:
            out.append(SchedulerCheck(check, "skip", "not declared deterministic (random draws)"))
        elif check == "ASYNC: declared options honoured" and missing:
            out.append(SchedulerCheck(check, "skip", f"no example values for {', '.join(missing)} (the class's "
                                                     f"event_examples)"))
        else:
            out.append(SchedulerCheck(check, "pass", f"n in {list(NS)}, seeds {list(SEEDS)}, "
                                                     f"{', '.join(t.model for t in TIMINGS)}, {played:,} events"))
    return out


def _parting(a, b) -> int:
    return next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), min(len(a), len(b)))


def check_scheduler(name_or_cls) -> SchedulerReport:
    """Check a registered scheduler (a name) or a scheduler class in every timing
    it declares: the SSYNC checks (:func:`gatherlab.policies.check.check_ssync_scheduler`)
    for a scheduler of instants, the ASYNC ones (the module docstring) for a
    scheduler of events; the checks of a timing it does not schedule are skipped."""
    cls, name = scheduler_class(name_or_cls)
    if "ssync" in cls.timings:
        ssync = check_ssync_scheduler(cls)
        results, drawn = list(ssync.results), ssync.instants
    else:
        results = [SchedulerCheck(c, "skip", "it schedules ASYNC events only") for c in SSYNC_CHECKS]
        drawn = 0
    if "async" in cls.timings:
        results += check_async_scheduler(cls)
    else:
        results += [SchedulerCheck(c, "skip", "it schedules SSYNC instants only") for c in ASYNC_CHECKS]
    return SchedulerReport(name, tuple(results), drawn)
