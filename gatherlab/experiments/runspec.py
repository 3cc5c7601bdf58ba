"""``RunSpec``: one frozen, validated value for a run, and what builds the run from it.

The CLI (``gatherlab run``), :func:`gatherlab.simulate` and sweeps all build a
RunSpec; the defaults live in :data:`DEFAULTS` and nowhere else. An option that
does not apply to the model it is given with (``p`` under ``fsync``, ``sigma``
under rigid moves, ``tolerance`` in exact arithmetic, ``init`` beside a
``config`` ...) is an error naming it, never silently ignored.

``to_dict``/``from_dict`` round-trip through JSON; ``run --json`` prints the spec
it ran (its seed drawn if none was given), and ``gatherlab run --spec FILE``
re-runs it exactly.

>>> s = RunSpec(n=5, scheduler="fsync", movement="rigid", seed=1)
>>> s.value("p") is None, s.value("tolerance")
(True, 1e-09)
>>> RunSpec.from_dict(s.to_dict()) == s.resolved()
True
>>> RunSpec(n=5, scheduler="fsync", p=0.3)
Traceback (most recent call last):
...
gatherlab.errors.GatherlabError: p does not apply to the fsync scheduler (it is an option of: random)
"""
from __future__ import annotations

import dataclasses
import json
import math
from decimal import Decimal
from fractions import Fraction
from dataclasses import dataclass, field, fields
from pathlib import Path
import typing
from typing import Any

import numpy as np

from .._random import check_seed, draw_seed
from ..algorithms.base import Algorithm, capabilities, check_detection, get_algorithm, named_in_file
from ..engine.asynchrony import async_engine
from ..engine.backends import ENGINES, choose_engine
from ..errors import GatherlabError, suggest
from ..geometry.kernel import KERNELS, MAX_TOLERANCE, exact_str
from ..inputs import (PLAIN_SCALARS, check_robots, load_json, parse_number, plain, python_numbers, read_json,
                      read_text)
from ..policies.faults import FAULT_MODELS, get_fault_model
from ..policies.timing import ASYNC_MODELS, READS, Timing, split_models
from ..model.frames import FRAME_POLICIES
from ..model.visibility import check_visibility
from ..policies.movement import STOP_POLICIES, expand_sigma
from ..policies.schedulers import SCHEDULERS, Replay, parse_activations, schedulers_of
from .generators import GENERATORS

#: Every default of a run, in one place (the CLI shows these in its help).
DEFAULTS: dict[str, Any] = {
    "algorithm": "dieudonne-petit", "n": 11, "init": "disk", "scheduler": "random", "p": 0.5,
    "movement": "random", "sigma": "0.05", "frames": "random", "multiplicity": "strong",
    "arithmetic": "float", "tolerance": 1e-9, "max_bits": 4096, "max_instants": 100_000,
    "engine": "auto", "timing": "ssync", "async_model": "lc-atomic", "reads": "atomic", "fault_model": "crash",
}

#: The timing models: SSYNC (its schedulers include fsync) and ASYNC (CORDA).
TIMINGS = {"ssync": "semi-synchronous: an instant's Looks all precede its Moves (fsync is one of its schedulers)",
           "async": "asynchronous (CORDA): Look and Move are separate events; k-ASYNC with k, k-fair with k_fair"}


_FLOAT_ONLY, _EXACT_ONLY = ("tolerance",), ("max_bits",)


@dataclass(frozen=True)
class Option:
    """What the command line says of one RunSpec field: its flag, the name of
    the command's parameter, the kind of value (``"int"``, ``"float"``,
    ``"bool"`` a flag, ``"str"``, ``"path"`` a file) and its help. The help is
    written once, here; ``run``, ``decide`` and ``hunt`` build their flags from
    :func:`options`."""

    name: str
    flag: str
    param: str
    kind: str
    help: str


def _joined(table) -> str:
    return " | ".join(table)


#: the help of every RunSpec field (a function where it lists a registry, read
#: when the command line is built); the flag is --NAME unless stated
_HELP: dict[str, Any] = {
    "algorithm": lambda: f"Algorithm id, module:attr or file.py:attr (default {DEFAULTS['algorithm']}).",
    "n": lambda: f"Number of robots (default {DEFAULTS['n']} without --config).",
    "init": lambda: f"Initial configuration generator: {_joined(GENERATORS)} (default {DEFAULTS['init']}).",
    "multiplicities": "With --init clusters: group sizes, e.g. 3,2,2.",
    "config": "Start from a JSON or CSV configuration file.",
    "scheduler": lambda: f"{_joined(SCHEDULERS)} (default {DEFAULTS['scheduler']}).",
    "p": lambda: f"random scheduler: activation probability, in (0, 1] (default {DEFAULTS['p']}).",
    "fairness_bound": "random scheduler: no robot idles this many instants.",
    "replay": "replay scheduler: activation sets file (docs/formats.md).",
    "movement": lambda: f"{_joined(STOP_POLICIES)} (default {DEFAULTS['movement']}).",
    "sigma": lambda: f"Non-rigid moves: σ, one number or one per robot separated by commas (default "
                     f"{DEFAULTS['sigma']}).",
    "frames": "random (default) | fixed | chirality | global.",
    "multiplicity": "Multiplicity detection: strong (default) | weak | none.",
    "force": "Run an algorithm with less multiplicity detection than it needs.",
    "arithmetic": "exact (rationals) or float (default; explicit tolerance).",
    "tolerance": lambda: f"Float mode: relative tolerance of equality predicates (default {DEFAULTS['tolerance']}).",
    "max_bits": lambda: f"Exact mode: stop when a numerator or denominator exceeds this many bits (default "
                        f"{DEFAULTS['max_bits']}).",
    "max_instants": lambda: f"Budget of instants (of events with --timing async; default {DEFAULTS['max_instants']}).",
    "seed": "Seed of every random choice (default: drawn and reported).",
    "check_claims": "Monitor every checkable claim of the algorithm on every instant (every event in ASYNC).",
    "engine": "fast (the algorithm's vectorized path) | faithful (every robot in its own frame) | events (the event "
              "core: SSYNC instants played as events, the same execution as faithful) | auto (default).",
    "timing": "ssync (default: an instant's Looks precede its Moves; fsync is a scheduler) | async (CORDA: Look and "
              "Move are separate events; --scheduler random or round-robin).",
    "k": "--timing async, random scheduler: k-ASYNC (no robot starts more than k cycles during another's).",
    "k_fair": "--timing async, random scheduler: k-fair (between two Looks of a robot, no other looks more than k "
              "times).",
    "async_model": lambda: f"--timing async: the ASYNC model, {_joined(ASYNC_MODELS)} (default "
                           f"{DEFAULTS['async_model']}; docs/model.md).",
    "reads": lambda: f"--timing async, luminous robots: what a Look reads of a light being changed, "
                     f"{_joined(READS)} (default {DEFAULTS['reads']}), in the split models {', '.join(split_models())}.",
    "events": "--timing async --scheduler replay: the events to play, a JSON list or an ASYNC certificate "
              "(docs/formats.md).",
    "colours": "Luminous robots (viglietta-*): the initial colours, one for all, one per robot (a,b) or random "
               "(default: the algorithm's preset colour).",
    "visibility": "Limited visibility: each robot sees the robots within this distance V (a closed disk); the "
                  "visibility graph's components are reported.",
    "crash": "Crash faults: f (f robots crash at events drawn from the seed) or robot@event,... (robot 3 crashes "
             "before event 12: 3@12); crashed robots never act again and are still seen.",
    "fault_model": lambda: f"With crash: the fault model, who may crash when: {_joined(FAULT_MODELS)} (default "
                           f"{DEFAULTS['fault_model']}; docs/model.md).",
}
#: fields whose value on the command line is a file, and the parameter it is read into
_FILES = {"config": "config_file", "replay": "replay", "events": "events_file"}


def options() -> dict[str, Option]:
    """The command-line metadata of every public RunSpec field, from the field's
    annotation (:func:`option_kinds`) and the one help text above."""
    kinds = option_kinds()
    out = {}
    for name in kinds:
        text = _HELP[name]
        kind = "path" if name in _FILES else {"other": "str"}.get(kinds[name], kinds[name])
        out[name] = Option(name, "--" + name.replace("_", "-"), _FILES.get(name, name), kind,
                           text() if callable(text) else text)
    return out


def _json_numbers(v):
    """An option's value with every exact fraction as its exact text (``"1/10"``), so that a spec given
    ``sigma=Fraction(1, 10)`` is written as JSON and read back the same."""
    if type(v) in PLAIN_SCALARS:  # (the common case, first)
        return v
    if isinstance(v, Fraction):
        return exact_str(v)
    if isinstance(v, Decimal):  # (as JSON files give numbers: the exact text)
        return str(v)
    if isinstance(v, (list, tuple)):
        return [_json_numbers(x) for x in v]
    return v


@dataclass(frozen=True, eq=False)
class RunSpec:
    """One run: the algorithm, the start, the model, the budget and the seed.

    ``None`` means "the default" for the options that belong to a choice (``p``
    to the random scheduler, ``sigma`` to non-rigid movement, ``tolerance`` to
    float and ``max_bits`` to exact arithmetic, ``init``/``n`` to a generated
    start); :meth:`value` gives the effective value.
    """

    algorithm: Any = DEFAULTS["algorithm"]
    n: int | None = None
    init: str | None = None
    multiplicities: tuple[int, ...] | None = None
    config: tuple[tuple[str, str], ...] | None = None
    scheduler: str = DEFAULTS["scheduler"]
    p: float | None = None
    fairness_bound: int | None = None
    replay: tuple[tuple[int, ...], ...] | None = None
    movement: str = DEFAULTS["movement"]
    sigma: str | tuple[str, ...] | None = None
    frames: str = DEFAULTS["frames"]
    multiplicity: str = DEFAULTS["multiplicity"]
    force: bool = False
    arithmetic: str = DEFAULTS["arithmetic"]
    tolerance: float | None = None
    max_bits: int | None = None
    max_instants: int = DEFAULTS["max_instants"]
    seed: int | None = None
    check_claims: bool = False
    engine: str = DEFAULTS["engine"]
    timing: str | None = None
    k: int | None = None
    k_fair: int | None = None
    async_model: str | None = None
    reads: str | None = None
    events: tuple | None = None
    colours: Any = None
    visibility: Any = None
    crash: Any = None
    fault_model: str | None = None
    _alg: Any = field(default=None, repr=False, compare=False)
    _replay_source: str = field(default="<list>", repr=False, compare=False)
    _applicable: frozenset | None = field(default=None, repr=False, compare=False, init=False)
    #: the config's coordinates as the floats they were given as (None: not all were floats): the nearest
    #: float of each exact text, without reading the texts again
    _floats: tuple | None = field(default=None, repr=False, compare=False, init=False)

    # -- validation ---------------------------------------------------------
    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731 - frozen
        for f in fields(self):  # numpy's numbers are taken as Python's
            if not f.name.startswith("_"):
                v = getattr(self, f.name)
                # (a start's coordinates go through parse_number, which takes numpy's numbers: a config is
                # not walked twice, nor on every evolve of a large one; an array of points becomes lists)
                py = (v.tolist() if isinstance(v, np.ndarray) else v) if f.name == "config" else python_numbers(v)
                if py is not v:
                    set_(f.name, py)
        for name in ("init", "scheduler", "movement", "frames", "multiplicity", "arithmetic", "engine", "fault_model"):
            v = getattr(self, name)
            if v is not None and not isinstance(v, str):
                raise GatherlabError(f"{name} must be a name (a string), got {v!r}")
        if self._alg is not None and self._alg.name == self.algorithm:
            alg = self._alg  # evolve/resolved: the algorithm is already loaded
        else:
            alg = get_algorithm(self.algorithm)
        set_("_alg", alg)
        set_("algorithm", alg.name)  # an alias becomes its versioned id, an object its module:attr
        self._check_start(set_)
        events = self.timing == "async"  # (an unknown timing is refused below)
        self._check_choice("scheduler", SCHEDULERS, _options(SCHEDULERS, events), _belongs(SCHEDULERS, events),
                           "ASYNC scheduler" if events else "scheduler")
        self._check_choice("movement", STOP_POLICIES, _options(STOP_POLICIES), _belongs(STOP_POLICIES))
        self._check_choice("arithmetic", KERNELS, _FLOAT_ONLY + _EXACT_ONLY,
                           {"float": set(_FLOAT_ONLY), "exact": set(_EXACT_ONLY)})
        if self.frames not in FRAME_POLICIES:
            raise GatherlabError(f"unknown frame policy {suggest(str(self.frames), FRAME_POLICIES)}")
        check_detection(alg, self.multiplicity, bool(self.force))
        if self.p is not None and not (_is_number(self.p) and 0 < self.p <= 1):
            raise GatherlabError(f"p must be in (0, 1], got {self.p!r}")
        _whole("fairness_bound", self.fairness_bound, 1)
        _whole("max_bits", self.max_bits, 1)
        _whole("max_instants", self.max_instants, 0)
        if self.tolerance is not None and not (_is_number(self.tolerance) and math.isfinite(self.tolerance)
                                               and 0 <= self.tolerance <= MAX_TOLERANCE):
            raise GatherlabError(f"tolerance must be a number from 0 to {MAX_TOLERANCE:g} (a relative tolerance), "
                                 f"got {self.tolerance!r}")
        if self.seed is not None:
            set_("seed", check_seed(self.seed))
        if self.replay is not None:
            if isinstance(self.replay, (str, Path)):
                set_("_replay_source", str(self.replay))
            set_("replay", _activation_sets(self.replay))
            # every set non-empty, every index < n, every robot somewhere
            Replay(self.robots, [frozenset(s) for s in self.replay], self._replay_source)
        elif self.scheduler == "replay" and self.events is None and self.timing != "async":
            raise GatherlabError("the replay scheduler needs replay (--replay FILE)")
        if self.events is not None:
            events, initial, lights, seen, stated = _events(self.events, self.robots)
            for name, v in ((k, v) for k, v in stated.items() if k != "algorithm"):  # its ASYNC model is the run's
                if (self.async_model if name == "async_model" else self.reads) not in (None, v) or (
                        v != DEFAULTS[name] and getattr(self, name) is None):
                    raise GatherlabError(f"the events file is a certificate of {name.replace('_', ' ')} {v}: give "
                                         f"--{name.replace('_', '-')} {v}")
            if seen is not None and (self.visibility is None or check_visibility(self.visibility) != seen):
                raise GatherlabError(f"the events file is a certificate of limited visibility V = {seen}: give "
                                     f"--visibility {seen}")
            if seen is None and initial is not None and self.visibility is not None:
                raise GatherlabError("the events file is a certificate in which robots see everything: drop "
                                     "--visibility")
            if initial is not None and (self.config is None or not _same_points(self.config, initial)):
                raise GatherlabError("the events file is a certificate of another start: give its initial "
                                     "positions with --config (or give a plain list of events)")
            if lights is not None and not capabilities(alg).luminous:
                raise GatherlabError(f"the events file is a certificate of luminous robots ({stated.get('algorithm')}"
                                     f", its lights starting {','.join(map(str, lights))[:60]}): give the algorithm "
                                     f"it was made with (--algorithm)")
            if lights is not None:  # a certificate's lights are its start too
                if self.colours is None:
                    set_("colours", tuple(lights))
                elif _colour_list(self.colours, self.robots) != list(lights):
                    raise GatherlabError(f"the events file is a certificate whose lights start as "
                                         f"{','.join(map(str, lights))[:60]}; colours say otherwise")
            set_("events", events)
        if self.sigma is not None:
            set_("sigma", _sigma(self.sigma, self.robots))
        for flag in ("force", "check_claims"):
            if not isinstance(getattr(self, flag), bool):
                raise GatherlabError(f"{flag} is true or false, got {getattr(self, flag)!r}")
        if self.engine not in ENGINES:
            raise GatherlabError(f"unknown engine {suggest(str(self.engine), ENGINES)}")
        self._check_timing()
        self._check_colours(set_, alg)
        if capabilities(alg).needs_visibility and self.visibility is None:
            raise GatherlabError(f"{alg.name} is an algorithm of limited visibility: give visibility V (--visibility)")
        if capabilities(alg).float_only and self.arithmetic == "exact":
            raise GatherlabError(f"{alg.name} computes square roots: it runs in float arithmetic, not exact")
        if self.fault_model is not None and self.crash is None:
            raise GatherlabError("fault_model applies to crash faults: give crash (--crash)")
        if self.crash is not None:
            set_("crash", get_fault_model(self.value("fault_model")).parse(self.crash, self.robots))
            if self.engine == "fast":
                raise GatherlabError("engine fast does not apply to crash faults (they run on the faithful event "
                                     "engine)")
        if self.visibility is not None:
            set_("visibility", exact_str(check_visibility(self.visibility, self.arithmetic == "exact")))
            if self.engine == "fast":
                raise GatherlabError("engine fast does not apply to limited visibility (it runs on the faithful "
                                     "event engine)")
        if capabilities(alg).luminous:
            if self.engine == "fast":
                raise GatherlabError("engine fast does not apply to luminous robots (their lights run on the "
                                     "faithful event engine)")
        elif self.value("timing") == "ssync" and self.visibility is None:
            choose_engine(self.engine, alg, self.multiplicity, needs_steps=self.check_claims)
        else:
            async_engine(self.engine, alg, self.arithmetic == "exact", self.multiplicity,
                         limited=self.visibility is not None)
        # validated: which options belong to this model is fixed from here on (the same
        # for every spec of this model: computed once per model, not per run)
        key = (self.config is None, self.init, self.timing, self.scheduler, self.movement, self.arithmetic,
               capabilities(alg).luminous, self.crash is not None, len(SCHEDULERS), id(SCHEDULERS[self.scheduler]), len(STOP_POLICIES),
               id(STOP_POLICIES[self.movement]))
        known = _APPLICABLE.get(key)
        if known is None:
            known = _APPLICABLE[key] = frozenset(f.name for f in fields(self) if self._applies(f.name))
        set_("_applicable", known)

    def _check_timing(self) -> None:
        timing = self.value("timing")
        if timing not in TIMINGS:
            raise GatherlabError(f"unknown timing {suggest(str(timing), TIMINGS)}")
        if timing == "ssync":
            for name in ("k", "k_fair", "events", "async_model", "reads"):
                if getattr(self, name) is not None:
                    raise GatherlabError(f"{name} does not apply to timing ssync (it is an option of: async)")
            if "ssync" not in SCHEDULERS[self.scheduler].timings:
                raise GatherlabError(f"scheduler {self.scheduler} schedules ASYNC events only: give timing async")
            return
        if self.replay is not None:
            raise GatherlabError("replay (activation sets) is SSYNC's; timing async replays events (--events)")
        if self.scheduler == "replay":
            if self.events is None:
                raise GatherlabError("the ASYNC replay scheduler needs events (--events FILE)")
        _whole("k", self.k, 1)
        _whole("k_fair", self.k_fair, 1)
        for name in ("async_model", "reads"):
            if getattr(self, name) is not None and not isinstance(getattr(self, name), str):
                raise GatherlabError(f"{name} must be a name (a string), got {getattr(self, name)!r}")
        Timing(self.value("async_model"), self.value("reads"))  # checks both
        if self.value("reads") != "atomic" and not capabilities(self._alg).luminous:
            raise GatherlabError(f"reads {self.reads} are of lights, and {self._alg.name} has none")
        cls = SCHEDULERS[self.scheduler]
        if "async" not in cls.timings:
            raise GatherlabError(f"timing async takes the scheduler {' or '.join(schedulers_of('async'))}, "
                                 f"got {self.scheduler!r} (it schedules SSYNC instants)")
        check = getattr(cls, "check_events", None)  # its options for this n, before anything runs
        if check is not None:
            check(self.robots, **{o: getattr(self, o) for o in cls.event_options})
        if self.p is not None:
            raise GatherlabError("p does not apply to timing async (every event is one robot's)")


    def _check_colours(self, set_, alg) -> None:
        """Lights: the initial colours of luminous robots — one name for every
        robot, one per robot, or "random" (drawn from the run's seed); by default
        the algorithm's preset colour."""
        palette = capabilities(alg).palette
        if palette is None:
            if self.colours is not None:
                raise GatherlabError(f"colours apply to algorithms of luminous robots (with lights), not to "
                                     f"{alg.name}")
            return
        c = self.colours
        if c is None and capabilities(alg).initial is None:
            raise GatherlabError(f"{alg.name} declares no initial colour (initial): give the colours (one for "
                                 f"every robot, one per robot, or random)")
        if c is None or c == "random":
            return
        if isinstance(c, str):
            c = tuple(c.replace(" ", "").split(","))
            if not all(c):
                raise GatherlabError(f"colours: an empty colour in {self.colours[:60]!r}")
            c = c * self.robots if len(c) == 1 else c
        if not isinstance(c, (list, tuple)) or len(c) != self.robots or not all(isinstance(x, str) for x in c):
            raise GatherlabError(f"colours must be one colour, one per robot ({self.robots}) or random, got "
                                 f"{str(self.colours)[:60]}")
        bad = [x for x in c if x not in palette]
        if bad:
            raise GatherlabError(f"unknown colour {bad[0][:30]!r} for {alg.name} (its colours: {', '.join(palette)})")
        set_("colours", tuple(c))

    def _check_start(self, set_) -> None:
        if self.config is not None:
            for name in ("init", "multiplicities"):
                if getattr(self, name) is not None:
                    raise GatherlabError(f"{name} does not apply with a config: give one start")
            if isinstance(self.config, (str, bytes, dict)) or not hasattr(self.config, "__iter__"):
                raise GatherlabError(f"config must be a list of (x, y) points, got {type(self.config).__name__}")
            config, floats = _configuration(self.config)
            check_robots(len(config), "the config has n")
            if self.n is not None and self.n != len(config):
                raise GatherlabError(f"the config holds {len(config)} robots, but n = {self.n}")
            set_("config", config)
            set_("_floats", floats)
            return
        _whole("n", self.n, 1)
        check_robots(self.value("n"))
        init = self.value("init")
        if init not in GENERATORS:
            raise GatherlabError(f"unknown initial configuration {suggest(str(init), GENERATORS)}")
        if self.multiplicities is not None:
            if init != "clusters":
                raise GatherlabError("multiplicities does not apply to init " + repr(init)
                                     + " (it is an option of: clusters)")
            m = self.multiplicities
            if not isinstance(m, (list, tuple)) or not m or not all(
                    isinstance(k, int) and not isinstance(k, bool) and k >= 1 for k in m):
                raise GatherlabError(f"multiplicities must be a list of whole numbers >= 1, got {m!r}")
            if sum(m) != self.value("n"):
                raise GatherlabError(f"multiplicities add up to {sum(m)}, but n = {self.value('n')}")
            set_("multiplicities", tuple(m))

    def _check_choice(self, name: str, table, options, belongs: dict, what: str | None = None) -> None:
        choice = getattr(self, name)
        if choice not in table:
            raise GatherlabError(f"unknown {name} {suggest(str(choice), table)}")
        for opt in options:
            if getattr(self, opt) is not None and opt not in belongs.get(choice, ()):
                owners = [k for k, v in belongs.items() if opt in v]
                raise GatherlabError(f"{opt} does not apply to the {choice} {what or name} "
                                     f"(it is an option of: {', '.join(owners)})")

    # -- reading --------------------------------------------------------------
    @property
    def robots(self) -> int:
        """The number of robots."""
        return len(self.config) if self.config is not None else int(self.value("n"))

    @property
    def algorithm_object(self) -> Algorithm:
        return self._alg

    def applies(self, name: str) -> bool:
        """Whether the option ``name`` belongs to this spec's model."""
        known = self.__dict__.get("_applicable")
        if known is not None:
            return name in known
        return self._applies(name)

    def _applies(self, name: str) -> bool:
        if name in ("n", "init"):
            return self.config is None
        if name == "multiplicities":
            return self.config is None and self.value("init") == "clusters"
        if name == "p" and self.value("timing") == "async":
            return False  # every ASYNC event is one robot's
        if name in _options(SCHEDULERS):
            cls = SCHEDULERS[self.scheduler]
            return name in (cls.event_options if self.value("timing") == "async" else cls.options)
        if name in _options(STOP_POLICIES):
            return name in getattr(STOP_POLICIES[self.movement], "options", ())
        if name in ("k", "k_fair", "async_model", "reads"):
            return self.value("timing") == "async"
        if name == "events":
            return self.value("timing") == "async" and self.scheduler == "replay"
        if name == "fault_model":
            return self.crash is not None
        if name == "colours":
            return capabilities(self._alg).luminous
        if name in _FLOAT_ONLY:
            return self.arithmetic == "float"
        if name in _EXACT_ONLY:
            return self.arithmetic == "exact"
        return True

    def value(self, name: str):
        """The effective value of an option: given, else its default where it
        applies, else None."""
        v = getattr(self, name)
        if v is not None or not self.applies(name):
            return v
        return DEFAULTS.get(name)

    def resolved(self) -> "RunSpec":
        """The same spec with a seed (drawn if none was given)."""
        return self if self.seed is not None else self.evolve(seed=draw_seed())

    def evolve(self, **changes) -> "RunSpec":
        """A changed copy, validated again (``attrs.evolve``)."""
        new = dataclasses.replace(self, **changes)
        if new.config == self.config and new._floats is None:  # (the same start: its floats as given)
            object.__setattr__(new, "_floats", self._floats)
        return new

    def __eq__(self, other) -> bool:
        """Two specs are equal when they run the same (defaults made explicit)."""
        return isinstance(other, RunSpec) and self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(json.dumps(self.to_dict(), sort_keys=True))

    # -- JSON -------------------------------------------------------------------
    def to_dict(self) -> dict:
        """Every option that applies, with its effective value (JSON-ready)."""
        out: dict[str, Any] = {}
        for f in fields(self):
            if f.name.startswith("_") or not self.applies(f.name):
                continue
            v = self.value(f.name)
            if v is None and f.name in ("multiplicities", "config", "replay", "fairness_bound", "seed", "k",
                                         "k_fair", "events", "colours",
                                         "visibility", "crash"):
                continue
            if f.name == "timing" and v == "ssync" or f.name in ("async_model", "reads", "fault_model") and \
                    v == DEFAULTS[f.name]:
                continue  # the default model: specs written before read the same
            if f.name == "config":  # (pairs of exact texts already: JSON as they are)
                out[f.name] = [list(x) for x in v]
                continue
            if isinstance(v, tuple):
                v = [list(x) if isinstance(x, tuple) else x for x in v]
            out[f.name] = _json_numbers(v)
        return out

    @classmethod
    def from_dict(cls, d: dict, source: str = "the spec") -> "RunSpec":
        if not isinstance(d, dict):
            raise GatherlabError(f"{source}: a run spec is a JSON object of options")
        names = [f.name for f in fields(cls) if not f.name.startswith("_")]
        for k in d:
            if k not in names:
                raise GatherlabError(f"{source}: unknown option {suggest(str(k), names)}")
        kw = dict(d)
        for k in ("config", "replay", "multiplicities", "events", "colours", "crash"):
            if isinstance(kw.get(k), list):
                kw[k] = tuple(tuple(x) if isinstance(x, list) else x for x in kw[k])
        if isinstance(kw.get("sigma"), list):
            kw["sigma"] = tuple(kw["sigma"])
        try:
            return cls(**kw)
        except TypeError as e:
            raise GatherlabError(f"{source}: {e}") from None

    @classmethod
    def load(cls, path) -> "RunSpec":
        """A spec from a JSON file: the spec itself, or a ``run --json`` output
        (its ``spec`` field)."""
        path = Path(path)
        # decimals are read exactly (as in configuration files): a JSON 0.1 in
        # config or sigma is 1/10; p and tolerance are floats
        data = read_json(path, "spec file")
        if isinstance(data, dict) and isinstance(data.get("spec"), dict) and "outcome" in data:
            data = data["spec"]
        if isinstance(data, dict):
            named_in_file(data.get("algorithm"), f"the spec file {path}")  # a plugin runs only with --trust
            data = {k: (float(v) if k in ("p", "tolerance") and isinstance(v, Decimal) else v)
                    for k, v in data.items()}
        return cls.from_dict(plain(data, str), str(path))  # other decimals: exact numbers


_OPTIONS: dict = {}
_APPLICABLE: dict = {}  # the model's key (see __post_init__) -> the fields that apply to it


def _options(table: dict, events: bool | None = None) -> tuple[str, ...]:
    """Every RunSpec field that some policy of ``table`` reads (a scheduler: in
    SSYNC, ``events`` False; in ASYNC, True; None: either), cached until a policy
    is registered. The ASYNC fields leave out p and replay, which timing async
    refuses in words of its own."""
    key = (id(table), len(table), events)
    got = _OPTIONS.get(key)
    if got is None:
        got = _OPTIONS[key] = tuple(sorted(
            {o for c in table.values() for o in _read(c, events)} - ({"p", "replay"} if events else set())))
    return got


def _read(cls, events: bool | None) -> tuple[str, ...]:
    ssync, asynchronous = getattr(cls, "options", ()), getattr(cls, "event_options", ())
    return ssync if events is False else asynchronous if events else (*ssync, *asynchronous)


def _belongs(table: dict, events: bool | None = None) -> dict:
    """The options each policy reads (a scheduler: as :func:`_options`)."""
    return {k: set(_read(c, events)) for k, c in table.items()}


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _whole(name: str, v, low: int) -> None:
    if v is not None and (not isinstance(v, int) or isinstance(v, bool) or v < low):
        raise GatherlabError(f"{name} must be a whole number >= {low}, got {v!r}")


def _float_text(v: float) -> str:
    """A finite float's exact text, as :func:`parse_number` then :func:`exact_str` give it."""
    num, den = v.as_integer_ratio()
    return str(num) if den == 1 else f"{num}/{den}"


def _exact_text(v, i: int) -> str:
    """A coordinate of robot ``i`` as the exact text of its value (:func:`parse_number`, then :func:`exact_str`)."""
    if isinstance(v, float) and math.isfinite(v):  # the common case (numpy's too)
        return _float_text(v)
    return exact_str(parse_number(v, where=f"robot {i}"))


def _configuration(points) -> tuple[tuple[tuple[str, str], ...], tuple | None]:
    """(each robot's coordinates as exact texts, the same as floats when every one was a finite float, else None)."""
    out = []
    floats: list | None = []
    finite = math.isfinite
    for i, p in enumerate(points):
        try:
            x, y = p
        except (TypeError, ValueError):
            raise GatherlabError(f"robot {i} must be a pair (x, y), got {p!r}") from None
        if isinstance(x, float) and isinstance(y, float) and finite(x) and finite(y):  # (the common case, inline)
            out.append((_float_text(x), _float_text(y)))
            if floats is not None:
                floats.append((float(x) + 0.0, float(y) + 0.0))  # (-0.0 is 0, as its text "0" reads)
            continue
        out.append((_exact_text(x, i), _exact_text(y, i)))
        floats = None
    if not out:
        raise GatherlabError("the configuration has no robot")
    return tuple(out), None if floats is None else tuple(floats)


def _activation_sets(replay) -> tuple[tuple[int, ...], ...]:
    if isinstance(replay, str) and ("\n" in replay or len(replay) > 4096):
        raise GatherlabError("replay must be a file name or a list of activation sets, got a text of "
                             f"{len(replay.splitlines())} lines: {replay[:30]!r}")
    if isinstance(replay, (str, Path)):
        path = Path(replay)
        text = read_text(path, "replay file")
        return tuple(tuple(sorted(s)) for s in parse_activations(text, str(path)))
    if not isinstance(replay, (list, tuple)) or not all(
            isinstance(s, (list, tuple, set, frozenset))
            and all(isinstance(i, int) and not isinstance(i, bool) for i in s) for s in replay):
        raise GatherlabError("replay must be a file name or a list of activation sets (lists of robot indices)")
    return tuple(tuple(sorted(set(s))) for s in replay)



def option_kinds() -> dict[str, str]:
    """Each public RunSpec field's scalar kind, read from its annotation (the one
    source of option metadata): "int", "float", "bool", "str" or "other" (lists,
    numbers as strings, free values). The sweep types its columns from it."""
    out = {}
    for name, hint in typing.get_type_hints(RunSpec).items():
        if name.startswith("_"):
            continue
        args = set(typing.get_args(hint)) - {type(None)} or {hint}
        out[name] = next((k.__name__ for k in (bool, int, float, str) if args == {k}), "other")
    return out


def _events(events, n: int) -> tuple:
    """ASYNC events for the replay scheduler: a file (a JSON list of events, or an
    object with an "events" list, such as an ASYNC certificate) or a list; each
    event ``{"look": r}`` or ``["look", r]``, ``{"move": r, "to": λ, "end": b}`` or
    ``["move", r, λ, b]``; returned as ``("look", r)`` and ``("move", r, "λ", b)``.
    A Look's frame, if the file gives one, is not read: frames come from the
    frame policy."""
    source, initial, lights, seen, stated = "events", None, None, None, {}
    if isinstance(events, (str, Path)):
        source = f"events file {events}"
        data = load_json(read_text(Path(events), "events file"), source)
        if isinstance(data, dict):
            initial, lights = data.get("initial"), data.get("colours")
            model = data.get("model")
            if isinstance(model, dict) and "visibility" in model:
                seen = parse_number(model["visibility"], where=f"{source}: model.visibility")
            if isinstance(model, dict):
                stated = {k: str(model.get(k, DEFAULTS[k]))[:40] for k in ("async_model", "reads")}
            stated["algorithm"] = str(data.get("algorithm"))[:80]
            if lights is not None and (not isinstance(lights, list) or not all(isinstance(c, str) for c in lights)):
                raise GatherlabError(f"{source}: colours must be a list of colour names")
            data = data.get("events")
        events = data
    if not isinstance(events, (list, tuple)) or not events:
        raise GatherlabError(f"{source}: expected a non-empty list of events")
    out: list[tuple] = []
    for i, ev in enumerate(events):
        if isinstance(ev, dict) and "crash" in ev:
            raise GatherlabError(f"{source}: event {i} is a crash, which the replay scheduler does not play: give "
                                 f"crashes with --crash ROBOT@EVENT (a crash is not an event of the run)")
        if isinstance(ev, dict) and "looks" in ev:
            raise GatherlabError(f"{source}: event {i} is an SSYNC instant's group Look (\"looks\"), which the "
                                 f"replay scheduler does not play (it plays single Looks); check the file with "
                                 f"gatherlab certify")
        if isinstance(ev, dict):
            ev = (("look", ev["look"]) if "look" in ev and len(set(ev) - {"look", "frame"}) == 0 else
                  ("look", ev["look"], ev["reads"]) if "look" in ev and "reads" in ev and len(
                      set(ev) - {"look", "frame", "reads"}) == 0 else
                  ("compute", ev["compute"]) if "compute" in ev and set(ev) == {"compute"} else
                  ("move", ev["move"], ev.get("to"), ev.get("end")) if "move" in ev and set(ev) <= {"move", "to", "end"}
                  else None)
        ok = isinstance(ev, (list, tuple)) and len(ev) >= 2 and isinstance(ev[1], int) \
            and not isinstance(ev[1], bool) and 0 <= ev[1] < n
        if ok and ev[0] in ("look", "compute") and len(ev) == 2:
            out.append((ev[0], ev[1]))
            continue
        if ok and ev[0] == "look" and len(ev) == 3:  # a Look that reads a light being changed
            reads = ev[2]
            if isinstance(reads, (list, tuple)) and all(isinstance(x, (list, tuple)) and len(x) == 2 for x in reads):
                reads = dict(reads)  # the form this function returns, and a run's played events
            if isinstance(reads, dict):
                reads = {str(k) if isinstance(k, int) and not isinstance(k, bool) else k: c for k, c in reads.items()}
            if not isinstance(reads, dict) or not reads or not all(
                    isinstance(k, str) and k.isascii() and k.isdigit() and len(k) <= 6 and int(k) < n
                    and isinstance(c, str) and len(c) <= 40 for k, c in reads.items()):
                raise GatherlabError(f"{source}: event {i}'s reads must be an object {{robot: colour}} with robots "
                                     f"from 0 to {n - 1}, got {str(reads)[:60]}")
            out.append(("look", ev[1], tuple(sorted((int(k), c) for k, c in reads.items()))))
            continue
        if ok and ev[0] == "move" and len(ev) == 4 and isinstance(ev[3], bool) and not isinstance(ev[2], bool):
            shown = str(ev[2])[:40]
            try:
                lam = parse_number(ev[2], where=f"{source}, event {i}'s fraction")
            except GatherlabError:
                raise GatherlabError(f"{source}: event {i}'s fraction must be a number, got {shown}") from None
            if not 0 <= lam <= 1:
                raise GatherlabError(f"{source}: event {i}'s fraction must be from 0 to 1, got {shown}")
            out.append(("move", ev[1], exact_str(lam), ev[3]))
            continue
        raise GatherlabError(f"{source}: event {i} must be {{\"look\": robot}}, {{\"compute\": robot}} or "
                             f"{{\"move\": robot, \"to\": fraction, \"end\": true|false}} with a robot from 0 to "
                             f"{n - 1}, got {str(ev)[:60]}")
    return tuple(out), initial, lights, seen, stated


def _colour_list(c, n: int):
    """colours as given (a name, names separated by commas, or a list), as a list."""
    if isinstance(c, str):
        parts = c.replace(" ", "").split(",")
        return parts * n if len(parts) == 1 else parts
    return list(c)


def _same_points(config, initial) -> bool:
    """Whether a run's start and a certificate's ``initial`` are the same points."""
    try:
        theirs = [(parse_number(p[0]), parse_number(p[1])) for p in initial]
        ours = [(parse_number(p[0]), parse_number(p[1])) for p in config]
    except (GatherlabError, TypeError, IndexError, KeyError):
        return False
    return theirs == ours


def _sigma(sigma, n: int):
    """σ as given (one number, or one per robot), checked against n robots."""
    if isinstance(sigma, str):
        parts = sigma.replace(" ", "").split(",")
        if len(parts) > 1 and not all(parts):
            raise GatherlabError(f"--sigma {sigma[:40]!r} has an empty value between commas (one number, or one "
                                 f"per robot separated by commas)")
        sigma = parts[0] if len(parts) == 1 else tuple(parts)
    if isinstance(sigma, list):
        sigma = tuple(sigma)
    if isinstance(sigma, tuple):
        sigma = tuple(t if isinstance(t, str) else exact_str(parse_number(t, where="sigma")) for t in sigma)
    expand_sigma(list(sigma) if isinstance(sigma, tuple) else sigma, n)  # raises on a bad value
    return sigma
