"""The Algorithm protocol, the registry of versioned ids, and plugins.

An algorithm is a pure function of a :class:`~gatherlab.model.View` (and the
kernel that computes on it). It returns a :class:`Decision`: a destination, either
the index of one of the view's points (so the engine maps it back to that very
occupied point) or a point in the robot's own frame, and the case of its rules
that it took.

Ids are versioned as Gymnasium versions its environments: ``dieudonne-petit-v1``
is the id, ``dieudonne-petit`` an alias of its latest version. A certificate
names the id it was made with, and a changed rule is a new version, never an
edit of an old one.

Anything a user names as an algorithm goes through :func:`get_algorithm`:

* a registered id or alias (``dieudonne-petit``, ``dieudonne-petit-v1``);
* ``module:attr`` (a module importable from the current folder or installed);
* ``path/to/file.py:attr``;
* a name in the entry-point group ``gatherlab.algorithms`` (installed packages);
* an object with ``compute(view, kernel)``, or a plain function
  ``f(view, kernel) -> point`` (a point in the robot's own frame).

Plugins are wrapped in :class:`Plugin`, which turns an exception, a malformed
result or a non-finite point into a :class:`~gatherlab.errors.GatherlabError`
naming the plugin and the view.

>>> get_algorithm("dieudonne-petit").name
'dieudonne-petit-v1'
"""
from __future__ import annotations

import contextlib
import contextvars
import importlib
import importlib.metadata
import importlib.util
import inspect
import math
import os
import re
import sys
import threading
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any, Callable, Protocol, cast, runtime_checkable

import numpy as np

from .. import guard
from ..errors import GatherlabError, suggest
from ..model.view import DETECTION, LIGHTS, View, detection_at_least

Point = tuple

ENTRY_POINT_GROUP = "gatherlab.algorithms"
_VERSIONED = re.compile(r"^(?P<base>[a-z0-9][a-z0-9-]*?)-v(?P<version>[0-9]+)$")


@dataclass(frozen=True)
class Decision:
    """What one robot computed.

    target:  an ``int`` (index into ``view.points``) or a local point.
    case:    the configuration-level case, the same for every robot of a
             configuration (e.g. ``"maxp1"``).
    action:  what this robot's rule said (e.g. ``"move-carefully"``, ``"blocked"``).
    tie:     True when a frame-dependent tie was broken (the only place where
             two robots at one point may decide differently).
    colour:  luminous robots: the light's new colour, shown from the end of
             Compute (None: unchanged).
    """

    target: int | Point
    case: str
    action: str
    tie: bool = False
    colour: str | None = None  # luminous robots: the new colour (None: keep it)


#: The claims an algorithm can be held to (their statements are in
#: :mod:`gatherlab.claims.monitors` and :mod:`gatherlab.claims.certify_async`):
#: safety claims checked on every transition, and progress claims refuted only by
#: a certified execution that never gathers.
SAFETY_CLAIMS = ("closure", "connectivity", "cas1", "cas2", "tam", "truc", "triv", "sechull")
PROGRESS_CLAIMS = ("cas1-convergence", "cas2-convergence", "tyty", "der", "theorem", "gathering")
KNOWN_CLAIMS = SAFETY_CLAIMS + PROGRESS_CLAIMS
#: Algorithm 1's lemmas: the claims Dieudonné and Petit's algorithm, its
#: variants and its repair are held to (its theorem is its gathering claim)
DIEUDONNE_PETIT_CLAIMS = ("closure", "cas1", "cas2", "tam", "truc", "triv", "sechull", "cas1-convergence",
                          "cas2-convergence", "tyty", "der", "theorem")


#: The name of an invariant a plugin declares: its claim is ``invariant-NAME``.
INVARIANT_NAME = re.compile(r"[a-z][a-z0-9-]{0,39}")


@dataclass(frozen=True)
class Invariant:
    """A safety property an algorithm declares of its own executions, watched by
    ``run --check-claims``, the hunts and the certifiers as the paper's lemmas
    are. ``check`` is ``f(after)`` (a property of every configuration, the start
    included) or ``f(before, after)`` (of every transition: an SSYNC instant, an
    ASYNC event); either is handed
    :class:`~gatherlab.model.configuration.Configuration` values in global
    coordinates and returns whether the property holds."""

    name: str
    label: str
    check: Callable
    arity: int

    @property
    def claim(self) -> str:
        """Its claim id in violations and certificates."""
        return f"invariant-{self.name}"

    def holds(self, before, after) -> bool:
        """Whether it holds from ``before`` (None: the start) to ``after``; a
        transition property holds on the start. The user's code raising, or
        returning something else than True or False, is a one-line error."""
        if self.arity == 2 and before is None:
            return True
        try:
            out = self.check(after) if self.arity == 1 else self.check(before, after)
        except (Exception, SystemExit) as e:  # noqa: BLE001 - the user's code; report, never a traceback
            raise GatherlabError(f"invariant {self.name} raised {type(e).__name__}: {_one_line(e)}") from None
        if not isinstance(out, (bool, np.bool_)):
            raise GatherlabError(f"invariant {self.name} returned {_short(out)}: it must return True or False")
        return bool(out)

    @classmethod
    def declared(cls, raw, what: str) -> tuple["Invariant", ...]:
        """The invariants of a declaration ``invariants = {name: function}``."""
        if raw is None:
            return ()
        if not isinstance(raw, dict):
            raise GatherlabError(f"algorithm {what} declares invariants={_short(raw)}: a dict of name -> function")
        out = []
        for name, fn in raw.items():
            if not isinstance(name, str) or not INVARIANT_NAME.fullmatch(name):
                raise GatherlabError(f"algorithm {what} declares the invariant {_short(name)}: a name of lower-case "
                                     f"letters, digits and hyphens, at most 40, starting with a letter")
            if not callable(fn):
                raise GatherlabError(f"algorithm {what}: invariant {name} is {_short(fn)}, not a function")
            try:
                sig = list(inspect.signature(fn).parameters.values())
            except (TypeError, ValueError):
                sig = []
            arity = sum(1 for q in sig if q.kind in (q.POSITIONAL_ONLY, q.POSITIONAL_OR_KEYWORD)
                        and q.default is q.empty)
            if any(q.kind == q.VAR_POSITIONAL for q in sig) and arity <= 2:
                arity = 2  # f(*args): handed (before, after)
            if arity not in (1, 2):
                raise GatherlabError(f"algorithm {what}: invariant {name} takes {arity} argument(s): it is "
                                     f"f(configuration) or f(before, after)")
            doc = (getattr(fn, "__doc__", None) or "").strip().splitlines()
            out.append(cls(name, doc[0][:200] if doc else name, fn, arity))
        return tuple(out)


@dataclass(frozen=True)
class Capabilities:
    """What an algorithm needs of its model and what it is held to, declared once.

    Every part of gatherlab reads an algorithm's needs from here (never by
    guessing at attributes): the engines, the hunt, the certifiers, the sweep and
    the CLI. A registered algorithm declares them as class attributes, read once
    by :func:`register`; a plugin as attributes of its object, read once by
    :class:`Plugin` (with safe defaults for what it does not declare).

    requires:           the multiplicity detection it needs (strong, weak, none)
    frame_invariant:    its decisions commute with similarities (ties excepted)
    luminous:           robots carry lights; ``colours`` are the light's colours,
                        ``initial`` the colour of a preset start (None: any)
    lights:             which lights a luminous robot sees (:data:`LIGHTS`):
                        ``full`` its own and the others', ``external`` only the
                        others' (Flocchini et al.'s external lights), ``internal``
                        only its own
    needs_visibility:   an algorithm of limited visibility (a radius V is needed)
    keeps_connectivity: it claims to keep a connected visibility graph connected
    float_only:         it computes square roots: float arithmetic only
    odd_n_only:         its gathering theorem is claimed for odd n
    on_a_line:          its rules are for robots on one line: a start must be
                        on one line (moves and frames keep it there)
    tolerates:          the fault models (``--fault-model``) under which its
                        claims still hold (Stand-Up's ``one-location``): there a
                        loop of a run with crashes refutes its gathering claim;
                        under any other, crashes are beyond its claims
    claims:             the claims it is held to (:data:`KNOWN_CLAIMS`): closure
                        for every algorithm; by default also ``gathering``
                        (every fair execution of the model searched gathers),
                        which an algorithm of convergence declares away
                        (``claims = ("closure",)``); Algorithm 1's lemmas and
                        theorem for Dieudonné–Petit and the algorithms on its
                        rules; connectivity where ``keeps_connectivity``
    invariants:         its own safety properties (:class:`Invariant`), each
                        the claim ``invariant-NAME``; a plugin declares them as
                        ``invariants = {name: function}``
    """

    requires: str = "strong"
    frame_invariant: bool = False
    luminous: bool = False
    colours: tuple[str, ...] = ()
    initial: str | None = None
    lights: str = "full"
    needs_visibility: bool = False
    keeps_connectivity: bool = False
    float_only: bool = False
    odd_n_only: bool = False
    on_a_line: bool = False
    tolerates: tuple[str, ...] = ()
    claims: tuple[str, ...] = ("closure", "gathering")
    invariants: tuple[Invariant, ...] = ()

    @property
    def palette(self) -> tuple[str, ...] | None:
        """The light's colours of a luminous algorithm; None without lights."""
        return self.colours if self.luminous else None

    def holds(self, claim: str) -> bool:
        """Whether the algorithm is held to ``claim``."""
        return claim in self.claims

    @classmethod
    def declared(cls, obj, what: str, *, requires: str = "strong") -> "Capabilities":
        """The capabilities ``obj`` (a class or an object) declares as attributes,
        checked; ``what`` names it in errors."""

        def flag(name: str) -> bool:
            v = getattr(obj, name, False)
            if not isinstance(v, bool):
                raise GatherlabError(f"algorithm {what} declares {name}={_short(v)}: it must be True or False")
            return v

        req = getattr(obj, "requires", requires)
        if req not in DETECTION:
            raise GatherlabError(f"algorithm {what} declares requires={_short(req)} (valid: {', '.join(DETECTION)})")
        luminous = flag("luminous")
        colours: tuple = ()
        initial = None
        lights = "full"
        if not luminous and getattr(obj, "lights", None) is not None:
            raise GatherlabError(f"algorithm {what} declares lights but not luminous = True (an algorithm of "
                                 f"luminous robots declares both)")
        if not luminous and getattr(obj, "colours", None) is not None:
            raise GatherlabError(f"algorithm {what} declares colours but not luminous = True (an algorithm of "
                                 f"luminous robots declares both)")
        if luminous:
            raw = getattr(obj, "colours", None)
            if isinstance(raw, str) or not isinstance(raw, (tuple, list)) or len(raw) < 1 or not all(
                    isinstance(c, str) and c and c.isprintable() and len(c) <= 40 for c in raw) or \
                    len(set(raw)) != len(raw):
                raise GatherlabError(f"algorithm {what} is luminous: it must declare colours, a tuple of distinct "
                                     f"colour names (got {_short(raw)})")
            colours = tuple(raw)
            lights = getattr(obj, "lights", "full")
            if not isinstance(lights, str) or lights not in LIGHTS:
                raise GatherlabError(f"algorithm {what} declares lights={_short(lights)} (valid: "
                                     f"{', '.join(LIGHTS)})")
            initial = getattr(obj, "initial", None)
            if initial is not None and initial not in colours:
                raise GatherlabError(f"algorithm {what} declares initial={_short(initial)}, not one of its colours "
                                     f"{', '.join(colours)}")
        keeps = flag("keeps_connectivity")
        tolerates = getattr(obj, "tolerates", ())
        if isinstance(tolerates, str) or not isinstance(tolerates, (tuple, list)) or not all(
                isinstance(t, str) for t in tolerates):
            raise GatherlabError(f"algorithm {what} declares tolerates={_short(tolerates)}: a tuple of fault "
                                 f"model names")
        raw_claims = getattr(obj, "claims", None)
        if raw_claims is None:
            claims = ("closure", "gathering") + (("connectivity",) if keeps else ())
        else:
            if isinstance(raw_claims, str) or not isinstance(raw_claims, (tuple, list)) or not all(
                    isinstance(c, str) for c in raw_claims):
                raise GatherlabError(f"algorithm {what} declares claims={_short(raw_claims)}: a tuple of claim "
                                     f"names")
            unknown = [c for c in raw_claims if c not in KNOWN_CLAIMS]
            if unknown:
                raise GatherlabError(f"algorithm {what} declares the claim {suggest(unknown[0], KNOWN_CLAIMS)}")
            claims = tuple(dict.fromkeys(["closure", *raw_claims, *(["connectivity"] if keeps else [])]))
        return cls(requires=req, frame_invariant=flag("frame_invariant"), luminous=luminous, colours=colours,
                   initial=initial, lights=lights, needs_visibility=flag("needs_visibility"), keeps_connectivity=keeps,
                   float_only=flag("float_only"), odd_n_only=flag("odd_n_only"), on_a_line=flag("on_a_line"),
                   tolerates=tuple(tolerates), claims=claims,
                   invariants=Invariant.declared(getattr(obj, "invariants", None), what))


def capabilities(alg) -> Capabilities:
    """The declared :class:`Capabilities` of an algorithm (registered or plugin)."""
    caps = getattr(alg, "capabilities", None)
    if isinstance(caps, Capabilities):
        return caps
    return Capabilities.declared(alg, getattr(alg, "name", repr(alg)))


@runtime_checkable
class Algorithm(Protocol):
    """What the engine needs of an algorithm.

    ``vectorized`` (optional, default None) is a second implementation that
    decides for all active robots at once (see :class:`VectorizedPath`); the
    engine takes it because the algorithm provides it, never because of a name,
    and a subclass never inherits it (:func:`register` clears it). ``batched``
    (optional, default None) is a third, for the batched engine: B runs at once
    (see :class:`BatchedPath`); it is never inherited either.
    """

    name: str
    requires: str  # minimal multiplicity detection: "strong", "weak" or "none"
    summary: str
    cases: tuple[str, ...]
    frame_invariant: bool  # decisions commute with similarities (ties excepted)
    capabilities: Capabilities  # everything it needs and is held to (see Capabilities)

    def compute(self, view: View, kernel: Any) -> Decision: ...


class BatchedPath(Protocol):
    """An algorithm's optional many-runs-at-once implementation (float arrays).

    ``decide(P, rel_tol)`` on the positions (B, n, 2) of B runs, none gathered,
    returns ``(destinations (B, n, 2), case codes (B,), unsure (B,), eps (B,))``:
    every robot's destination (one snapshot per instant), the case of each run as
    an index into ``CASES``, whether the instant is one where it cannot be sure
    to decide as the single-run engine would (the run is then handed back), and
    the instant's tolerance. See :mod:`gatherlab.algorithms.dieudonne_petit_batch`.
    It may say how many runs of n robots a batch holds (``runs_per_batch(n)``;
    else the engine's default, from the size of its arrays).
    """

    CASES: tuple[str, ...]

    def decide(self, P: Any, rel_tol: float) -> Any: ...


class VectorizedPath(Protocol):
    """An algorithm's optional all-robots-at-once implementation.

    ``unsupported(detection)`` says why it cannot run (None: it can);
    ``float_decide`` decides on a float array of positions, ``exact_decide`` on
    an exact :class:`~gatherlab.model.Configuration` (reading it once per instant);
    both decide the frame-dependent ties in each robot's own frame from the
    :class:`~gatherlab.model.FrameSource`. ``float_decide`` returns
    ``(destinations or None, case, tie, eps)``: None when no active robot moves.
    """

    def unsupported(self, detection: str) -> str | None: ...

    def float_decide(self, P: Any, t: int, active: Any, frames: Any, rel_tol: float) -> Any: ...

    def float_case(self, P: Any, rel_tol: float) -> str: ...

    def exact_decide(self, config: Any, t: int, active: Any, frames: Any, kernel: Any) -> list: ...


_REGISTRY: dict[str, type] = {}   # versioned id -> class
_ALIASES: dict[str, str] = {}     # unversioned name -> id of its latest version


def register(name: str, version: int = 1) -> Callable[[type], type]:
    """Class decorator: make an algorithm available as ``name-v<version>`` (and
    ``name``, an alias of its latest version)."""

    def deco(cls):
        ident = f"{name}-v{version}"
        if ident in _REGISTRY:
            raise ValueError(f"algorithm {ident!r} registered twice")
        cls.name = ident
        for path in ("vectorized", "batched"):
            if path not in cls.__dict__:
                setattr(cls, path, None)  # a second implementation is never inherited
        cls.capabilities = Capabilities.declared(cls, ident)
        _REGISTRY[ident] = cls
        latest = _ALIASES.get(name)
        if latest is None or _version(latest) < version:
            _ALIASES[name] = ident
        return cls

    return deco


def _version(ident: str) -> int:
    m = _VERSIONED.match(ident)
    return int(m.group("version")) if m else 0


def algorithm_names(*, aliases: bool = False) -> list[str]:
    """The registered ids (and, with ``aliases``, their unversioned names)."""
    return sorted(_REGISTRY) + (sorted(_ALIASES) if aliases else [])


def is_alias(name: str) -> bool:
    """``name`` is the unversioned name of a registered algorithm."""
    return name in _ALIASES


def registered_algorithms() -> list[tuple[str, type, str | None]]:
    """(id, class, its alias or None) of every registered algorithm, by id."""
    alias_of = {v: k for k, v in _ALIASES.items()}
    return [(i, _REGISTRY[i], alias_of.get(i)) for i in sorted(_REGISTRY)]


def plugin_entry_points() -> list[tuple[str, str]]:
    """(name, module:attr) of the installed entry points of ``gatherlab.algorithms``."""
    return sorted((name, ep.value) for name, ep in _entry_points().items())


def resolve_id(name: str) -> str:
    """The versioned id of a registered id or alias.

    >>> resolve_id("dieudonne-petit")
    'dieudonne-petit-v1'
    """
    if name in _REGISTRY:
        return name
    if name in _ALIASES:
        return _ALIASES[name]
    m = _VERSIONED.match(name)
    if m and m.group("base") in _ALIASES:
        have = sorted((i for i in _REGISTRY if i.startswith(m.group("base") + "-v")), key=_version)
        raise GatherlabError(f"{m.group('base')} has no version v{m.group('version')} in this gatherlab "
                             f"(it has {', '.join(have)})")
    raise GatherlabError(f"unknown algorithm {suggest(name, [*_REGISTRY, *_ALIASES, *_entry_points()])}")


#: Whether code named inside a file (a spec, a sweep, a trace, a certificate) may
#: run: in Python, yes (the caller chose to load the file); the CLI runs each
#: command with False unless it is given --trust.
_TRUST: contextvars.ContextVar[bool] = contextvars.ContextVar("gatherlab_trust", default=True)
TRUST_FLAG = "--trust"


@contextlib.contextmanager
def trusting(trust: bool):
    """Within the block, code named inside a file runs only if ``trust``."""
    token = _TRUST.set(bool(trust))
    try:
        yield
    finally:
        _TRUST.reset(token)


def trusted() -> bool:
    """Whether code named inside a file may run here (``--trust`` given, or Python)."""
    return _TRUST.get()


def trust_files() -> None:
    """``--trust``: code named inside the files of this command may run."""
    _TRUST.set(True)


def is_registered(name) -> bool:
    """A built-in algorithm's id or alias (a versioned id of a known algorithm
    included, which :func:`resolve_id` then checks): no code of the user's."""
    if not isinstance(name, str):
        return False
    return name in _REGISTRY or name in _ALIASES


def named_in_file(name, where: str):
    """An algorithm named inside a file: a registered one is returned as it is;
    a plugin (``module:attr``, ``file.py:attr``, an entry point: code) only where
    files are trusted (:func:`trusting`), else a one-line refusal naming the flag.
    The one trust rule of every command that reads a file."""
    if _TRUST.get() or is_registered(name) or not isinstance(name, str):
        return name
    m = _VERSIONED.match(name)
    if m and m.group("base") in _ALIASES:
        resolve_id(name)  # a version the built-in algorithm does not have: that error, never an entry point
    raise GatherlabError(f"{where} names the algorithm {str(name)[:80]!r}, a plugin: code named inside a file "
                         f"runs only with {TRUST_FLAG}")


def get_algorithm(ref: str | Any) -> Algorithm:
    """The algorithm ``ref`` names (see the module docstring), ready to run."""
    if isinstance(ref, str):
        if ref in _REGISTRY or ref in _ALIASES:
            return _REGISTRY[resolve_id(ref)]()
        if ":" in ref:
            return Plugin(_load_reference(ref), ref)
        m = _VERSIONED.match(ref)
        if m and m.group("base") in _ALIASES:  # a version of a built-in algorithm: never an entry point's name
            return _REGISTRY[resolve_id(ref)]()
        eps = _entry_points()
        if ref in eps:
            # named by the entry point's own reference (module:attr), which
            # certificates and specs can load again
            value = eps[ref].value.replace(" ", "")
            return Plugin(_load_reference(value, f"{ref!r} (entry point {value})"), value)
        return _REGISTRY[resolve_id(ref)]()  # resolve_id raises the right message
    if isinstance(ref, Plugin) or type(ref) in _REGISTRY.values():
        return cast(Algorithm, ref)  # a registered algorithm (or an already wrapped one)
    if isinstance(ref, type) or hasattr(ref, "compute") or callable(ref):
        # a user's object: wrapped, so that its results are checked and it never
        # inherits a registered algorithm's vectorized path
        obj = _instantiate(ref, repr(ref)) if isinstance(ref, type) else ref
        return Plugin(obj, _reference_of(ref))
    raise GatherlabError(f"an algorithm is a name, module:attr, file.py:attr or an object with compute(); "
                         f"got {ref!r}")


def _entry_points() -> dict:
    try:
        return {ep.name: ep for ep in importlib.metadata.entry_points(group=ENTRY_POINT_GROUP)}
    except Exception:  # noqa: BLE001 - broken metadata of another package
        return {}


def _reference_of(obj) -> str:
    """``module:qualname`` of a function or class (of an instance: of its class)."""
    target = obj if isinstance(obj, type) or callable(obj) and not hasattr(obj, "compute") else type(obj)
    module = getattr(target, "__module__", None) or "__main__"
    return f"{module}:{getattr(target, '__qualname__', type(target).__name__)}"


def _instantiate(cls, ref: str):
    try:
        return cls()
    except Exception as e:  # noqa: BLE001
        raise GatherlabError(f"algorithm plugin {ref}: {cls.__name__}() failed: {type(e).__name__}: {e}") from None


_FILE_MODULES: dict[Path, Any] = {}  # a plugin file is executed once per process


def _load_reference(ref: str, what: str | None = None):
    """The object named by ``module:attr`` or ``path/to/file.py:attr``."""
    what = what or repr(ref)
    where, _, attr = ref.rpartition(":")
    if not where or not attr:
        raise GatherlabError(f"algorithm reference {what}: expected module:attr or path/to/file.py:attr")
    if where.endswith(".py") or os.sep in where or "/" in where:
        path = Path(where)
        if not path.is_file():
            raise GatherlabError(f"algorithm plugin {what}: file not found: {where}")
        key = path.resolve()
        module = _FILE_MODULES.get(key)
        if module is None:
            module = _exec_file(path, key, what)
            _FILE_MODULES[key] = module
    else:
        try:
            module = _import(where)
        except ImportError as e:
            raise GatherlabError(f"algorithm plugin {what}: cannot import {where}: {_one_line(e)}") from None
        except Exception as e:  # noqa: BLE001
            raise GatherlabError(f"algorithm plugin {what}: importing {where} failed: "
                                 f"{type(e).__name__}: {_one_line(e)}") from None
    obj: Any = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise GatherlabError(f"algorithm plugin {what}: {where} has no attribute {attr!r}")
        obj = getattr(obj, part)
    if isinstance(obj, type):
        obj = _instantiate(obj, what)
    return obj


def _exec_file(path: Path, key: Path, what: str):
    """Load a plugin file as a module (registered in sys.modules, its folder on
    sys.path while it runs, so dataclasses and sibling imports work)."""
    mod_name = "gatherlab_plugin_" + re.sub(r"\W", "_", str(key))
    spec = importlib.util.spec_from_file_location(mod_name, path)
    if spec is None or spec.loader is None:
        raise GatherlabError(f"algorithm plugin {what}: cannot load {path} as Python")
    module = importlib.util.module_from_spec(spec)
    sys.modules[mod_name] = module
    folder = str(key.parent)
    added = folder not in sys.path
    if added:
        sys.path.insert(0, folder)
    try:
        with guard.decision(f"algorithm plugin {what} to load"), contextlib.redirect_stdout(sys.stderr):
            spec.loader.exec_module(module)
    except BaseException as e:  # noqa: BLE001 - the user's code: any exception is its error
        del sys.modules[mod_name]
        if guard.signalled() and (isinstance(e, KeyboardInterrupt) or getattr(e, "from_signal", False)):
            raise
        if isinstance(e, guard.OutOfTime):
            raise guard.timeout_error(e, f"algorithm plugin {what} (loading {path})", "decision") from None
        raise GatherlabError(f"algorithm plugin {what}: {path} failed to load: "
                             f"{type(e).__name__}: {_one_line(e)}") from None
    finally:
        if added:
            sys.path.remove(folder)
    return module


def _one_line(e: BaseException) -> str:
    return " / ".join(line.strip() for line in str(e).splitlines() if line.strip())


def _import(name: str):
    """Import ``name``; a module in the current folder is found as ``python -m`` would."""
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError:
        cwd = os.getcwd()
        if cwd in sys.path or "" in sys.path:
            raise
        sys.path.insert(0, cwd)
        try:
            return importlib.import_module(name)
        finally:
            sys.path.remove(cwd)


def describe_view(view: View, limit: int = 12) -> str:
    """A view on one line, for error messages."""
    pts = ", ".join(f"({_short(p[0])}, {_short(p[1])})" for p in view.points[:limit])
    more = f", ... {len(view.points) - limit} more" if len(view.points) > limit else ""
    counts = ", ".join(str(c) for c in view.counts[:limit]) + (", ..." if len(view.counts) > limit else "")
    return f"points=({pts}{more}), counts=({counts}), me={view.me}"


def _short(x) -> str:
    s = str(x) if isinstance(x, Fraction) else f"{x:.6g}" if isinstance(x, float) else repr(x)
    return s if len(s) <= 24 else s[:21] + "..."


_MAIN = threading.main_thread()


class _Bounded:
    """A plugin's own vectorized path, every call of it bounded as ``compute`` is."""

    def __init__(self, path, plugin: "Plugin"):
        self._path, self._plugin = path, plugin

    def __getattr__(self, name):
        value = getattr(self._path, name)
        if not callable(value):
            return value

        def bounded(*args, **kwargs):
            return self._plugin._call(lambda _view, *a: value(*a, **kwargs), f"its vectorized {name}", *args)
        return bounded


class Plugin:
    """A user's algorithm: an object with ``compute`` or a function returning a point.

    Declarations are read from the object once, as :class:`Capabilities`
    (``requires``, ``frame_invariant``, ``luminous`` with ``colours``,
    ``initial`` and ``lights``, ``needs_visibility``, ``keeps_connectivity``, ``float_only``,
    ``claims``, ``invariants``), beside ``summary`` and ``cases``; what is not declared is assumed in the safe direction:
    it may read every count (``requires = "strong"``) and its decisions may
    depend on the frame (``frame_invariant = False``, so a repeated
    configuration under random frames is not taken for a cycle). Every result is
    checked: an exception, a malformed target or a non-finite point is a
    :class:`~gatherlab.errors.GatherlabError` naming the plugin and the view.
    """

    vectorized = None
    batched = None  # a plugin's batched path is not taken (the batched engine is for the built-in rules)

    def __init__(self, obj, ref: str):
        self.obj = obj
        self.name = ref
        # a vectorized path counts only where the plugin's own class defines it
        own = type(obj).__dict__.get("vectorized") if not callable(obj) or hasattr(obj, "compute") else None
        self.vectorized = None if own is None else _Bounded(own, self)  # its calls bounded as compute's are
        self._compute: Callable = obj.compute if hasattr(obj, "compute") else obj
        self._what = f"algorithm {ref}'s decision"
        if not callable(self._compute):
            raise GatherlabError(f"algorithm plugin {ref!r} is neither a function nor an object with compute()")
        caps = self.capabilities = Capabilities.declared(obj, f"plugin {ref!r}")
        # the declarations, also as the attributes a registered algorithm has
        self.requires, self.frame_invariant, self.luminous = caps.requires, caps.frame_invariant, caps.luminous
        self.colours, self.initial, self.float_only = caps.colours, caps.initial, caps.float_only
        self.lights = caps.lights
        self.needs_visibility, self.keeps_connectivity = caps.needs_visibility, caps.keeps_connectivity
        self.odd_n_only, self.claims = caps.odd_n_only, caps.claims
        doc = (getattr(obj, "__doc__", None) or "").strip().splitlines()
        self.summary = getattr(obj, "summary", doc[0] if doc else "plugin")
        self.function = not hasattr(obj, "compute")
        self.cases = tuple(getattr(obj, "cases", ("compute",) if self.function else ()))

    def __repr__(self) -> str:
        return f"Plugin({self.name!r})"

    def compute(self, view: View, kernel) -> Decision:
        out = self._call(self._compute, view, kernel)
        if isinstance(out, Decision):
            target = out.target
        else:
            target = out
        target = self._check_target(target, view, kernel, out)
        if isinstance(out, Decision):
            colour = out.colour
            if colour is not None and (not self.luminous or colour not in self.colours):
                raise GatherlabError(f"algorithm {self.name} returned the colour {_short(colour)}, "
                                     + (f"not one of its colours {', '.join(self.colours)}" if self.luminous else
                                        "but it declares no lights (luminous = True and colours)")
                                     + f" on the view {describe_view(view)}")
            return Decision(target, str(out.case), str(out.action), bool(out.tie), colour)
        return Decision(target, self.cases[0] if self.cases else "compute", "move")

    def _call(self, fn, view, *args):
        """The user's code, bounded: within --decision-time-limit, its prints on
        stderr (never in a command's --json on stdout), and whatever it raises —
        a BaseException too, KeyboardInterrupt unless a real Ctrl-C came — as a
        one-line error naming the plugin and the view."""
        out = sys.stdout
        swap = threading.current_thread() is _MAIN  # (stdout is the process's: swapped only by its main thread)
        try:
            with guard.decision(self._what):
                if swap:
                    sys.stdout = sys.stderr
                try:
                    return fn(view, *args)
                finally:
                    if swap:
                        sys.stdout = out
        except guard.OutOfTime as e:
            raise guard.timeout_error(e, f"algorithm {self.name}") from None
        except BaseException as e:  # noqa: BLE001 - the user's code; report, never a traceback
            if guard.signalled() and (isinstance(e, KeyboardInterrupt) or getattr(e, "from_signal", False)):
                raise  # a real Ctrl-C or SIGTERM, whatever the plugin was doing
            what = describe_view(view) if isinstance(view, View) else _short(view)
            said = _one_line(e)
            raise GatherlabError(f"algorithm {self.name} raised {type(e).__name__}{': ' + said if said else ''} "
                                 f"on the view {what}") from None

    def _check_target(self, target, view, kernel, out):
        def bad(why):
            return GatherlabError(f"algorithm {self.name} returned {_short(out)} ({why}) on the view "
                                  f"{describe_view(view)}")

        if isinstance(target, bool):
            raise bad("a boolean, not a point")
        if isinstance(target, int):
            if not 0 <= target < len(view.points):
                raise bad(f"index {target} outside the view's {len(view.points)} points")
            return target
        if not isinstance(target, (tuple, list)) or len(target) != 2:
            raise bad("not a point (x, y) in the robot's frame")
        coords: list[Fraction | float] = []
        for c in target:
            if isinstance(c, bool) or not isinstance(c, (int, float, Fraction)):
                raise bad("a coordinate is not a number")
            if kernel.exact:
                if isinstance(c, float):
                    raise bad("a float coordinate in exact arithmetic; return Fractions")
                coords.append(Fraction(c))
            else:
                try:
                    f = float(c)
                except OverflowError:
                    raise bad("a coordinate is too large for float arithmetic") from None
                if not math.isfinite(f):
                    raise bad("a coordinate is not finite")
                coords.append(f)
        return (coords[0], coords[1])


def check_detection(alg: Algorithm, multiplicity: str, force: bool) -> None:
    """Refuse to run an algorithm with less multiplicity detection than it needs."""
    if multiplicity not in DETECTION:
        raise GatherlabError(f"unknown multiplicity detection {suggest(str(multiplicity), DETECTION)}")
    if not detection_at_least(multiplicity, alg.requires) and not force:
        raise GatherlabError(
            f"{alg.name} needs {alg.requires} multiplicity detection, got {multiplicity} "
            f"(--force, or force=True, runs it anyway)")
