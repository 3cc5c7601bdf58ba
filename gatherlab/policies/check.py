"""Conformance checks for a scheduler, as :func:`gatherlab.check_algorithm` is for
an algorithm (and Gymnasium's ``check_env`` for an environment).

:func:`check_ssync_scheduler` builds the scheduler for several robot counts, seeds and
values of its declared options (its ``examples``), draws many instants from
each, and checks what the run loop, the fairness check and the cycle detector
take for granted (the :class:`~gatherlab.policies.schedulers.Scheduler` contract):

* ``non-empty sets of robots``: every instant activates at least one robot, each
  an index in ``0 .. n-1``, as a sorted index array;
* ``active and activate agree``: the array and the frozenset name the same robots;
* ``fairness bound kept``: no robot idles ``bound`` instants in a row (over at
  least twenty times the bound, or 5,000 instants);
* ``deterministic for a seed``: two schedulers built from equal seeds draw the
  same sets;
* ``declared deterministic honest``: a scheduler declaring ``deterministic``
  draws the same sets from different seeds;
* ``declared period honest``: a stated period repeats the sets;
* ``declared options honoured``: each example value of each declared option is
  accepted, and ``describe()`` names the scheduler and its fairness bound (and an
  option's value where it reports one).

A raised exception is a failure of the check in progress, never a crash of the
checker.

>>> check_ssync_scheduler("round-robin").ok
True

:func:`gatherlab.check_scheduler` (``gatherlab check-scheduler``) runs these for a
scheduler of SSYNC instants and the ASYNC ones
(:mod:`gatherlab.engine.schedule_check`) for a scheduler of events.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import GatherlabError, suggest
from .schedulers import SCHEDULERS, complete

CHECKS = ("non-empty sets of robots", "active and activate agree", "fairness bound kept",
          "deterministic for a seed", "declared deterministic honest", "declared period honest",
          "declared options honoured", "declared any_fair")
NS = (1, 2, 3, 4, 5, 8, 13)
SEEDS = (0, 1, 2)


@dataclass(frozen=True)
class SchedulerCheck:
    name: str
    status: str  # "pass", "fail" or "skip"
    detail: str

    def line(self) -> str:
        return f"{'FAIL' if self.status == 'fail' else self.status:<4}  {self.name}: {self.detail}"


@dataclass(frozen=True)
class SchedulerReport:
    scheduler: str
    results: tuple[SchedulerCheck, ...]
    instants: int

    @property
    def ok(self) -> bool:
        return all(r.status != "fail" for r in self.results)

    def lines(self) -> list[str]:
        return [r.line() for r in self.results]

    def __str__(self) -> str:
        head = f"{self.scheduler}: {'ok' if self.ok else 'FAILED'} ({self.instants:,} instants drawn)"
        return "\n".join([head, *self.lines()])


def _example_values(cls, option: str, n: int) -> list:
    """The values ``check-scheduler`` tries for one option (the replay scheduler's
    examples are built for n)."""
    vals = list(getattr(cls, "examples", {}).get(option, ()))
    if option == "replay":
        built = {"every robot": [list(range(n))], "one by one": [[i] for i in range(n)]}
        vals = [built.get(v, v) for v in vals]
    return vals


def _configurations(cls, n: int) -> list[dict]:
    """Option sets to build the scheduler with: each example of each option, the
    others at their first example."""
    opts = cls.options
    first = {o: (_example_values(cls, o, n) or [None])[0] for o in opts}
    out = [dict(first)]
    for o in opts:
        for v in _example_values(cls, o, n)[1:]:
            out.append({**first, o: v})
    return out


MAX_INSTANTS = 5000


def _draw(cls, n: int, seed: int, options: dict, instants: int | None = None):
    """The scheduler of seed ``seed`` and the sets it draws: ``(active(t), the
    same seed's twin's activate(t))`` for each instant (a twin, since a random
    scheduler draws at every call)."""
    opts = {k: v for k, v in options.items() if v is not None}
    sched = cls.create(n, np.random.default_rng(seed), **opts)
    twin = cls.create(n, np.random.default_rng(seed), **opts)
    T = instants or min(max(20 * int(sched.bound), 200), MAX_INSTANTS)
    return sched, [(np.asarray(sched.active(t)), twin.activate(t)) for t in range(T)]


def scheduler_class(name_or_cls) -> tuple[Any, str]:
    """(the class to check, its name): a registered scheduler's, or a copy of a
    class completed as the registry would, so that the user's class is left as it is."""
    if isinstance(name_or_cls, str):
        if name_or_cls not in SCHEDULERS:
            raise GatherlabError(f"unknown scheduler {suggest(name_or_cls[:80], SCHEDULERS)}")
        cls = SCHEDULERS[name_or_cls]
    else:
        label = getattr(name_or_cls, "name", getattr(name_or_cls, "__name__", "scheduler"))
        cls = complete(type(name_or_cls.__name__, (name_or_cls,), {"name": label}), label)
    return cls, getattr(cls, "name", getattr(cls, "__name__", "scheduler"))


def check_ssync_scheduler(name_or_cls, *, ns=NS, seeds=SEEDS) -> SchedulerReport:
    """Check a registered scheduler (a name) or a scheduler class of SSYNC
    instants; see the module docstring."""
    cls, name = scheduler_class(name_or_cls)
    fails: dict[str, str] = {}
    notes: dict[str, str] = {}
    periods: set = set()
    unreached: list = []  # stated bounds beyond the instants drawn
    drawn = 0

    def fail(check: str, why: str) -> None:
        fails.setdefault(check, why)

    for n in ns:
        for options in _configurations(cls, n):
            shown = ", ".join(f"{k}={v!r}" for k, v in options.items() if v is not None and k != "replay")
            where = f"n = {n}" + (f", {shown}" if shown else "")
            runs = {}
            for seed in seeds:
                try:
                    sched, sets = _draw(cls, n, seed, options)
                except Exception as e:  # noqa: BLE001 - the scheduler's code: a failure, never a crash
                    fail("declared options honoured", f"{where}, seed {seed}: create or active raised "
                                                      f"{type(e).__name__}: {str(e)[:120]}")
                    continue
                drawn += len(sets)
                if sched.bound >= len(sets):
                    unreached.append((n, int(sched.bound), len(sets)))
                runs[seed] = [tuple(int(i) for i in a) for a, _ in sets]
                idle = np.zeros(n, dtype=np.int64)
                for t, (a, frozen) in enumerate(sets):
                    ok = a.ndim == 1 and len(a) > 0 and np.issubdtype(a.dtype, np.integer) and \
                        bool(((a >= 0) & (a < n)).all()) and bool((np.diff(a) > 0).all())
                    if not ok:
                        fail("non-empty sets of robots", f"{where}, seed {seed}: instant {t} activates "
                                                         f"{a.tolist()[:10]} (a sorted, non-empty array of robots "
                                                         f"0..{n - 1} is expected)")
                        break
                    if frozen is not None and frozen != frozenset(a.tolist()):
                        fail("active and activate agree", f"{where}, seed {seed}: instant {t}: active gives "
                                                          f"{a.tolist()[:10]}, activate {sorted(frozen)[:10]}")
                    idle += 1
                    idle[a] = 0
                    if idle.max() >= sched.bound:
                        fail("fairness bound kept", f"{where}, seed {seed}: robot {int(idle.argmax())} idles "
                                                    f"{int(idle.max())} instants in a row by instant {t} (stated "
                                                    f"bound {sched.bound})")
                        break
                try:
                    desc = sched.describe()
                    json.dumps(desc)
                except Exception as e:  # noqa: BLE001
                    fail("declared options honoured", f"{where}: describe() raised or is not JSON: "
                                                      f"{type(e).__name__}: {str(e)[:80]}")
                    continue
                if desc.get("scheduler") != name or desc.get("fairness_bound") != sched.bound:
                    fail("declared options honoured", f"{where}: describe() gives {str(desc)[:100]}, without the "
                                                      f"scheduler's name and its fairness bound {sched.bound}")
                for k, v in options.items():
                    if v is not None and k in desc and k != "replay" and desc[k] != v:
                        fail("declared options honoured", f"{where}: option {k}={v!r}, but describe() reports "
                                                          f"{desc[k]!r}")
                if sched.period:
                    seq = runs[seed]
                    p = int(sched.period)
                    if any(seq[t] != seq[t - p] for t in range(p, len(seq))):
                        fail("declared period honest", f"{where}, seed {seed}: the sets do not repeat with the "
                                                       f"stated period {p}")
                    else:
                        periods.add(p)
            if len(runs) >= 2:
                a = runs[seeds[0]]
                try:
                    again = [tuple(int(i) for i in x) for x, _ in _draw(cls, n, seeds[0], options, len(a))[1]]
                except Exception as e:  # noqa: BLE001
                    fail("deterministic for a seed", f"{where}: a second build raised {type(e).__name__}: {e}")
                    continue
                if again != a:
                    t = next(i for i, (x, y) in enumerate(zip(a, again)) if x != y)
                    fail("deterministic for a seed", f"{where}: two schedulers of seed {seeds[0]} part at "
                                                     f"instant {t}")
                if cls.deterministic and any(runs[s] != a for s in runs):
                    s = next(s for s in runs if runs[s] != a)
                    fail("declared deterministic honest", f"{where}: declared deterministic, but seeds "
                                                          f"{seeds[0]} and {s} draw different sets")
    if unreached:
        n0, b0, t0 = unreached[0]
        notes["fairness bound kept"] = (f"not broken in what was drawn, but the stated bound ({b0:,} at n = {n0}) is "
                                        f"beyond the {t0:,} instants drawn: checked only that far")
    if periods:
        notes["declared period honest"] = f"the stated periods ({', '.join(map(str, sorted(periods)))}) repeat"
    missing = [o for o in cls.options if not _example_values(cls, o, 3)]
    results = []
    for check in CHECKS:
        if check in fails:
            results.append(SchedulerCheck(check, "fail", fails[check]))
        elif check == "declared deterministic honest" and not cls.deterministic:
            results.append(SchedulerCheck(check, "skip", "not declared deterministic (random draws)"))
        elif check == "declared period honest" and check not in notes:
            results.append(SchedulerCheck(check, "skip", "no period stated"))
        elif not drawn:
            results.append(SchedulerCheck(check, "skip", "no instant could be drawn (see the failure above)"))
        elif check == "declared any_fair":
            results.append(SchedulerCheck(check, "skip", "declared True: its schedules stand for every fair schedule "
                                          "(a bivalent start is then bivalent: impossible); no finite draw can check "
                                          "that" if cls.any_fair else "not declared (its schedules are run as "
                                          "they are)"))
        elif check == "fairness bound kept" and unreached:
            results.append(SchedulerCheck(check, "skip", notes[check]))
        elif check == "declared options honoured" and missing:
            results.append(SchedulerCheck(check, "skip", f"no example values for {', '.join(missing)} (the "
                                                         f"class's examples)"))
        else:
            results.append(SchedulerCheck(check, "pass", notes.get(check, f"n in {list(ns)}, seeds {list(seeds)}, "
                                                                          f"{drawn:,} instants")))
    return SchedulerReport(name, tuple(results), drawn)
