"""Schedulers: one registry, one contract, for every timing.

In SSYNC a scheduler picks a non-empty set of robots at every instant and states
the fairness bound ``k`` it guarantees: no robot stays inactive for ``k`` instants
in a row (``k = 1`` is fully synchronous). The engine checks that bound on every
execution. In ASYNC it picks the next event (a robot's Look, the end of its
Compute, a piece of its Move) from the state of the execution.

A scheduler is one class registered with :func:`scheduler`: its ``summary``, the
timings it schedules (``timings``), the :class:`~gatherlab.experiments.RunSpec`
fields it reads (``options`` in SSYNC, ``event_options`` in ASYNC) and its
constructors (``create(n, rng, **options)`` for SSYNC instants,
``create_events(n, rng, *, timing, palette, rigid, kernel, **options)`` for ASYNC
events). The registry is what the CLI lists, what a RunSpec validates against,
and what builds it: nothing dispatches on a name. The built-in random,
round-robin and replay schedulers get their ASYNC side from the event engine
(:func:`add_events`, called by :mod:`gatherlab.engine.asynchrony`).
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from typing import Any, Protocol, runtime_checkable

from ..errors import GatherlabError, suggest
from ..inputs import load_json, read_text
from .registry import registrar

SCHEDULERS: dict[str, Any] = {}  # name -> a class keeping the Scheduler contract


@runtime_checkable
class Scheduler(Protocol):
    """The contract of an SSYNC scheduler (every registered one keeps it, and
    :func:`gatherlab.check_scheduler` checks it, in every timing it declares).

    Declared on the class:

    summary:        one line for ``gatherlab schedulers``
    options:        the RunSpec fields it reads (given to ``create`` by name)
    examples:       optional: for each option, values that ``check-scheduler`` tries
    deterministic:  its activation sets are the same for every seed (so a repeated
                    configuration at the same phase is a cycle)
    any_fair:       its schedules stand for every fair schedule (the random
                    scheduler): a bivalent start is then ``bivalent: impossible``
                    rather than run as it is

    timings:        the timings it schedules, ``("ssync",)`` by default; with
                    ``"async"`` it defines ``create_events`` (below)
    event_options:  the RunSpec fields ``create_events`` reads (ASYNC)
    event_examples: optional: for each event option, values ``check-scheduler`` tries
    check_events:   optional: ``check_events(n, **options)`` refuses options (one line) when
                    a RunSpec is made, before any run is built (a sweep checks every point)

    and on an SSYNC instance (built by ``create(n, rng, **options)``):

    bound:          the fairness bound k it keeps: no robot idles k instants in a row
    period:         the length after which its sets repeat, or None
    active(t):      the active robots at instant t (t = 0, 1, ... in turn), a sorted
                    numpy index array, never empty
    activate(t):    the same set, as a frozenset
    describe():     its parameters for a result (``scheduler`` and ``fairness_bound``)

    A class registered with :func:`scheduler` that defines only one of
    ``active``/``activate`` gets the other, and ``describe`` by default.

    An ASYNC instance (built by ``create_events(n, rng, *, timing, palette,
    rigid, kernel, **options)``: the ASYNC model, the light's colours or None,
    whether moves are rigid, the run's kernel) has ``name``, ``bound`` (a robot
    left out ``bound`` events in a row acts next), ``crashed`` (a set the run
    keeps up to date: a crashed robot is never scheduled) and ``next(state, sigma,
    kernel)``: the next event — ``("look", r)``, ``("look", r, reads)``,
    ``("compute", r)``, ``("looks", robots)`` or ``("move", r, λ, end)`` — for the
    :class:`~gatherlab.engine.asynchrony.AsyncState` ``state``, or None when it has
    no more. The engine refuses an event the model does not allow, naming it.
    A deterministic one may state ``cycle_key()``, its own state as a value: its
    events are then a function of that key and the robots' phases (never of their
    coordinates), so a state that repeats up to similarity with the same key, every
    robot mapped onto itself, repeats its events for ever (the run's cycle
    detection, the ASYNC hunt's loops and the certifier read it so).
    """

    name: str
    summary: str
    options: tuple[str, ...]
    deterministic: bool
    any_fair: bool
    bound: int
    period: int | None

    @classmethod
    def create(cls, n: int, rng, **options) -> Any: ...

    def active(self, t: int) -> Any: ...

    def activate(self, t: int) -> frozenset[int]: ...

    def describe(self) -> dict: ...


class _Defaults:
    """What a registered scheduler gets when it defines only part of the contract."""

    def active(self, t: int) -> np.ndarray:
        return np.array(sorted(self.activate(t)), dtype=np.int64)  # type: ignore[attr-defined]

    def activate(self, t: int) -> frozenset[int]:
        return frozenset(int(i) for i in self.active(t))

    def describe(self) -> dict:
        return {"scheduler": self.name, "fairness_bound": self.bound}  # type: ignore[attr-defined]


_register = registrar(SCHEDULERS, "scheduler")


def scheduler(name: str):
    """Class decorator: ``@scheduler("name")`` registers a scheduler under that
    name, after checking that the class declares the :class:`Scheduler`
    contract (a one-line error names what is missing)."""

    def deco(cls: type) -> type:
        return _register(name)(complete(cls, name))

    return deco


def complete(cls: type, name: str) -> type:
    """``cls`` checked against the :class:`Scheduler` contract, with the
    defaults it may leave out filled in (``any_fair``, ``activate`` from
    ``active`` or the other way round, ``describe``)."""
    for attr, kind in (("summary", str), ("deterministic", bool)):
        if not isinstance(getattr(cls, attr, None), kind):
            raise GatherlabError(f"scheduler {name!r} must declare {attr} ({kind.__name__})")
    timings = getattr(cls, "timings", ("ssync",))
    if isinstance(timings, str) or not isinstance(timings, (tuple, list)) or not timings or \
            not set(timings) <= set(SCHEDULED_TIMINGS):
        raise GatherlabError(f"scheduler {name!r}: timings must be a tuple of {' and '.join(SCHEDULED_TIMINGS)}, "
                             f"got {str(timings)[:40]}")
    cls.timings = tuple(t for t in SCHEDULED_TIMINGS if t in timings)
    for attr in ("options", "event_options"):
        opts = getattr(cls, attr, ())
        if isinstance(opts, str) or not isinstance(opts, (tuple, list)) or not all(isinstance(o, str) for o in opts):
            raise GatherlabError(f"scheduler {name!r}: {attr} must be a tuple of RunSpec field names")
        setattr(cls, attr, tuple(opts))
    if not isinstance(getattr(cls, "any_fair", False), bool):
        raise GatherlabError(f"scheduler {name!r}: any_fair must be True or False")
    cls.any_fair = getattr(cls, "any_fair", False)
    if "async" in cls.timings and not callable(getattr(cls, "create_events", None)):
        raise GatherlabError(f"scheduler {name!r} schedules ASYNC events: it must define "
                             f"create_events(n, rng, *, timing, palette, rigid, kernel, **options)")
    if "ssync" not in cls.timings:
        return cls
    if not callable(getattr(cls, "create", None)):
        raise GatherlabError(f"scheduler {name!r} must define create(n, rng, **options)")
    has = [m for m in ("active", "activate") if callable(getattr(cls, m, None))]
    if not has:
        raise GatherlabError(f"scheduler {name!r} must define active(t) or activate(t)")
    for method in ("active", "activate", "describe"):
        if not callable(getattr(cls, method, None)):
            setattr(cls, method, getattr(_Defaults, method))
    return cls


#: The timings a scheduler may schedule: SSYNC instants (FSYNC is one of them) and ASYNC events.
SCHEDULED_TIMINGS = ("ssync", "async")


def add_events(name: str, create_events, event_options=(), event_examples=None, check_events=None) -> None:
    """Give the registered SSYNC scheduler ``name`` its ASYNC side: the event
    scheduler ``create_events`` builds (the contract's ``create_events``), reading
    the RunSpec fields ``event_options``. The event engine does this for its
    random, round-robin and replay schedulers, which live beside the events they
    choose."""
    cls = SCHEDULERS[name]
    cls.create_events = staticmethod(create_events)
    cls.event_options = tuple(event_options)
    cls.event_examples = dict(event_examples or {})
    if check_events is not None:  # check_events(n, **options): its options refused before a run is built
        cls.check_events = staticmethod(check_events)
    cls.timings = tuple(t for t in SCHEDULED_TIMINGS if t in (*cls.timings, "async"))


def schedulers_of(timing: str) -> list[str]:
    """The names of the registered schedulers of ``timing`` (``ssync`` or ``async``)."""
    return [k for k, c in SCHEDULERS.items() if timing in getattr(c, "timings", ("ssync",))]


@scheduler("fsync")
class Fsync:
    summary = "every robot at every instant (fully synchronous)"
    options: tuple[str, ...] = ()
    deterministic = True

    @classmethod
    def create(cls, n: int, rng, **options):
        return cls(n)

    def __init__(self, n: int):
        self.n = n
        self.bound = 1
        self.period = 1

    def activate(self, t: int) -> frozenset[int]:
        return frozenset(self.active(t).tolist())

    def active(self, t: int) -> np.ndarray:
        """The active robots at instant t, as a sorted index array."""
        return self._idx

    @property
    def _idx(self):
        if not hasattr(self, "_all_idx"):
            self._all_idx = np.arange(self.n)
        return self._all_idx

    def describe(self) -> dict:
        return {"scheduler": self.name, "fairness_bound": self.bound}


@scheduler("round-robin")
class RoundRobin(Fsync):
    summary = "one robot per instant, in index order (centralized)"

    def __init__(self, n: int):
        super().__init__(n)
        self.bound = n
        self.period = n

    def active(self, t: int) -> np.ndarray:
        return np.array([t % self.n])


@scheduler("random")
class RandomFair:
    """Each robot active with probability ``p``, independently.

    An empty draw is replaced by one robot chosen uniformly. Fairness is enforced:
    a robot inactive for ``bound - 1`` instants in a row is activated at the next.
    The default bound is the smallest ``k`` with ``(1-p)^(k-1) <= 1e-6``, so the
    enforcement almost never changes a draw.
    """

    summary = "each robot independently with probability p, never empty, fair within a bound"
    options = ("p", "fairness_bound")
    examples = {"p": (0.5, 0.2, 1.0), "fairness_bound": (None, 3)}
    deterministic = False
    any_fair = True  # it stands for any fair SSYNC scheduler (a bivalent start: bivalent, impossible)

    @classmethod
    def create(cls, n: int, rng, *, p, fairness_bound=None, **options):
        return cls(n, p, rng, fairness_bound)

    def __init__(self, n: int, p: float, rng, bound: int | None = None):
        if not (isinstance(p, (int, float)) and 0 < p <= 1):
            raise GatherlabError(f"--p must be in (0, 1], got {p!r}")
        self.n, self.p, self.rng = n, float(p), rng
        if bound is None:
            k = 0.0 if p == 1 else math.log(1e-6) / math.log1p(-p)
            if not k <= 1e18:  # p so small that no fair bound of the usual form fits
                raise GatherlabError(f"--p {p!r} is so small that the default fairness bound is beyond 10^18 "
                                     f"instants: give --fairness-bound")
            bound = 1 if p == 1 else 1 + math.ceil(k)
        if int(bound) < 1:
            raise GatherlabError(f"--fairness-bound must be >= 1, got {bound!r}")
        self.bound = int(bound)
        self.period = None
        self._idle = np.zeros(n, dtype=np.int64)

    def activate(self, t: int) -> frozenset[int]:
        return frozenset(self.active(t).tolist())

    def active(self, t: int) -> np.ndarray:
        mask = (self.rng.random(self.n) < self.p) | (self._idle >= self.bound - 1)
        if not mask.any():
            mask[int(self.rng.integers(self.n))] = True
        self._idle += 1
        self._idle[mask] = 0
        return mask.nonzero()[0]

    def describe(self) -> dict:
        return {"scheduler": self.name, "p": self.p, "fairness_bound": self.bound}


class RandomFairMany:
    """The random scheduler of L independent runs at once, for the batched engine:
    run i activates exactly the robots :class:`RandomFair` would on its own
    generator, here lane i of a :class:`~gatherlab._random.Lanes` (the same
    generators, stepped as arrays). An empty draw takes one robot with that
    lane's ``integers(n)``, as :class:`RandomFair` does."""

    def __init__(self, n: int, p: float, lanes, bound: int | None = None):
        one = RandomFair(n, p, None, bound)  # the checks and the default bound
        self.n, self.p, self.bound, self.lanes = n, one.p, one.bound, lanes
        self.idle = np.zeros((len(lanes.hi), n), dtype=np.int64)

    def active(self, t: int, lanes: np.ndarray) -> np.ndarray:
        """The active robots at instant t of the runs ``lanes``, as a mask
        (len(lanes), n). Every run must be asked at every instant from 0 until it ends."""
        idle = self.idle[lanes]
        mask = (self.lanes.doubles(lanes, self.n) < self.p) | (idle >= self.bound - 1)
        for j in np.flatnonzero(~mask.any(axis=1)):
            mask[j, self.lanes.integer(int(lanes[j]), self.n)] = True
        self.idle[lanes] = np.where(mask, 0, idle + 1)
        return mask


@scheduler("replay")
class Replay:
    """Activation sets read from a file, repeated from the start when exhausted.

    The file is JSON (a list of lists of robot indices, or ``{"activations":
    [...]}``) or text with one instant per line, indices separated by spaces or
    commas (``#`` starts a comment). Every robot must appear; the fairness bound
    is the longest gap in the repeated sequence. See ``docs/formats.md``.
    """

    summary = "an explicit list of activation sets (a file), repeated"
    options = ("replay",)
    examples: dict = {"replay": ("every robot", "one by one")}  # built for n by check-scheduler
    deterministic = True

    @classmethod
    def create(cls, n: int, rng, *, replay=None, **options):
        if replay is None:
            raise GatherlabError("the replay scheduler needs replay (--replay FILE)")
        if isinstance(replay, (str, Path)):
            return cls.from_file(n, replay)
        return cls(n, [frozenset(s) for s in replay], getattr(replay, "source", "<list>"))

    def __init__(self, n: int, sets: list[frozenset[int]], source: str = ""):
        self.n, self.sets, self.source = n, sets, source
        if not sets:
            raise GatherlabError(f"replay file {source} has no activation set")
        for t, s in enumerate(sets):
            if not s:
                raise GatherlabError(f"replay file {source}: activation set {t} is empty")
            bad = sorted(i for i in s if not 0 <= i < n)
            if bad:
                raise GatherlabError(
                    f"replay file {source}: activation set {t} names robot {bad[0]}, but n = {n}")
        missing = sorted(set(range(n)) - set().union(*sets))
        if missing:
            raise GatherlabError(
                f"replay file {source} is not fair: robot {missing[0]} is never activated")
        self.period = len(sets)
        self.bound = max(_longest_gap(sets, i) for i in range(n))

    @classmethod
    def from_file(cls, n: int, path) -> "Replay":
        path = Path(path)
        return cls(n, parse_activations(read_text(path, "replay file"), str(path)), str(path))

    def activate(self, t: int) -> frozenset[int]:
        return self.sets[t % self.period]

    def active(self, t: int) -> np.ndarray:
        return np.array(sorted(self.sets[t % self.period]))

    def describe(self) -> dict:
        return {"scheduler": self.name, "source": self.source, "period": self.period,
                "fairness_bound": self.bound}


def _longest_gap(sets, i: int) -> int:
    """Longest run of instants without robot i in the cyclic sequence, plus one."""
    times = [t for t, s in enumerate(sets) if i in s]
    m = len(sets)
    gaps = [(times[(j + 1) % len(times)] - times[j]) % m or m for j in range(len(times))]
    return max(gaps)


_INDEX = re.compile(r"[0-9]{1,18}")  # a robot index: digits 0-9 only


def parse_activations(text: str, source: str = "") -> list[frozenset[int]]:
    stripped = text.strip()
    if stripped.startswith(("[", "{")):
        data = load_json(stripped, f"replay file {source}")
        if isinstance(data, dict):
            extra = sorted(set(data) - {"activations"})
            if extra:
                raise GatherlabError(f'replay file {source}: only "activations" is read; the key '
                                     f'{extra[0][:40]!r} is unknown')
            data = data.get("activations")
        if not isinstance(data, list):
            raise GatherlabError(f"replay file {source}: expected a list of activation sets")
        sets = []
        for t, s in enumerate(data):
            if not isinstance(s, list) or not all(isinstance(i, int) and not isinstance(i, bool) for i in s):
                raise GatherlabError(f"replay file {source}: activation set {t} is not a list of robot indices")
            sets.append(frozenset(s))
        return sets
    sets = []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].replace(",", " ").strip()
        if not line:
            continue
        tokens = line.split()
        if not all(_INDEX.fullmatch(tok) for tok in tokens):
            raise GatherlabError(f"replay file {source}, line {lineno}: not a list of robot indices: {line[:60]!r}")
        sets.append(frozenset(int(tok) for tok in tokens))
    return sets


def make_scheduler(name: str, n: int, rng, **options):
    """The scheduler registered as ``name``, built with its options."""
    if name not in SCHEDULERS:
        raise GatherlabError(f"unknown scheduler {suggest(str(name), SCHEDULERS)}")
    if "ssync" not in SCHEDULERS[name].timings:
        raise GatherlabError(f"scheduler {name} schedules ASYNC events only: give --timing async")
    return SCHEDULERS[name].create(n, rng, **options)
