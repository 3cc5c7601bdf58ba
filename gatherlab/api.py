"""``gatherlab.simulate`` and ``decide_all``: the CLI's ``run`` and ``decide`` from Python."""
from __future__ import annotations

from fractions import Fraction

import dataclasses
import inspect
import math
import os
import typing
from typing import Any, Sequence

from ._random import streams
from .engine.loop import Observer, float_verdict, range_exponent
from .engine.outcome import Outcome
from .engine.outcome import RunResult
from .engine.transition import decide
from .errors import GatherlabError, ModelWarning, suggest
from .experiments.batch import run_many
from .experiments.run import initial_colours, run, to_configuration
from .experiments.runspec import DEFAULTS, RunSpec
from .geometry.kernel import make_kernel
from .model.configuration import Configuration
from .model.frames import FrameSource
from .viz.trace import run_with_trace
from .viz.notebook import HuntResult, Results
from .search.hunt import Hunt, format_report
from .experiments.sweep import read as _read_sweep
from .algorithms.base import capabilities

__all__ = ["simulate", "simulate_many", "decide_all", "ModelWarning", "RunSpec"]


#: The options ``simulate`` takes: the public fields of RunSpec but the start
_OPTIONS = frozenset(f.name for f in dataclasses.fields(RunSpec) if not f.name.startswith("_") and f.name != "config")


def simulate(config: Sequence | None = None, *, spec: RunSpec | None = None, record: bool = False,
             observers: Sequence[Observer] = (), trace: str | os.PathLike | None = None, **options: Any) -> RunResult:
    """Run one execution and return its :class:`~gatherlab.engine.RunResult`.

    ``options`` are the fields of :class:`~gatherlab.experiments.RunSpec`
    (``n``, ``init``, ``seed``, ``scheduler``, ``p``, ``movement``, ``sigma``,
    ``arithmetic`` ...), with the same defaults and the same checks as
    ``gatherlab run``: an option that does not apply is an error naming it.
    ``config`` (a sequence of ``(x, y)``; numbers or strings such as ``"-3/4"``)
    or ``n`` with a generator ``init`` gives the start; or pass a whole ``spec``.
    ``record=True`` keeps the configurations in ``result.trajectory``: every one
    while robots × configurations stays within 20 million, past that every k-th
    (k a power of two; the start and the last always), at most 10,000 robots.
    ``trace="run.jsonl"`` writes the whole execution, instant by instant (event
    by event on the event engine), as ``gatherlab run --trace`` does
    (docs/formats.md, "Traces").

    >>> r = simulate(n=7, init="clusters", seed=3, scheduler="fsync", movement="rigid")
    >>> r.outcome, r.gathered, r.spec["algorithm"]
    ('gathered', True, 'dieudonne-petit-v1')
    >>> simulate(n=7, scheduler="fsync", p=0.5)
    Traceback (most recent call last):
    ...
    gatherlab.errors.GatherlabError: p does not apply to the fsync scheduler (it is an option of: random)
    """
    if spec is None:
        for k in options:
            if k not in _OPTIONS:
                raise GatherlabError(f"simulate() has no option {suggest(str(k), _OPTIONS)}")
        given: Any = config  # any sequence of points: RunSpec checks and converts it
        spec = RunSpec(config=given, **options)
    elif not isinstance(spec, RunSpec):
        raise GatherlabError(f"spec must be a RunSpec (RunSpec.from_dict reads a dict), got {type(spec).__name__}")
    elif config is not None or options:
        raise GatherlabError("give a spec or options, not both")
    if not isinstance(record, bool):
        raise GatherlabError(f"record must be True or False, got {record!r}")
    if trace is not None:
        if not isinstance(trace, (str, os.PathLike)) or not str(trace).endswith(".jsonl"):
            raise GatherlabError(f"trace must be the name of a .jsonl file, got {trace!r}")
        return run_with_trace(spec, trace, observers=_observers(observers), record=record)
    return run(spec, record=record, observers=_observers(observers))


def _typed_signature(fn, before: list[inspect.Parameter]) -> inspect.Signature:
    """``fn``'s signature with every RunSpec option as a keyword-only parameter,
    annotated and defaulted as RunSpec declares it (``help(gatherlab.simulate)``
    and editors list them; ``**options`` stays what is checked)."""
    hints = typing.get_type_hints(RunSpec)
    params = list(before)
    for f in dataclasses.fields(RunSpec):
        if f.name.startswith("_") or f.name == "config" or any(p.name == f.name for p in params):
            continue
        default = f.default if f.default is not dataclasses.MISSING else None
        params.append(inspect.Parameter(f.name, inspect.Parameter.KEYWORD_ONLY, default=default,
                                        annotation=hints.get(f.name, Any)))
    return inspect.Signature(params, return_annotation=inspect.signature(fn).return_annotation)


def simulate_many(seeds: Sequence[int], *, config: Sequence | None = None, batched: bool = True,
                  **options: Any) -> Results:
    """One run per seed of the same options, one :class:`~gatherlab.engine.RunResult`
    per seed, in seed order: each is the run ``simulate(config, seed=s, **options)``
    gives (``config``, as for :func:`simulate`, a start shared by every run). The
    list is a :class:`~gatherlab.viz.notebook.Results`: ``.to_pandas()`` gives the
    sweep's columns, one row per run.

    Where the options allow it (the rules of Dieudonné and Petit, float
    arithmetic, the random scheduler, strong multiplicity, at most 64 robots; see
    ``docs/sweep.md``), the runs go through the batched engine, which advances
    them together as arrays; each result says ``engine="batched"``. A run the
    batched engine is not sure to decide as the single engine would (a quantity
    within a factor 16 of the tolerance, a tie) is run alone, as are all runs of
    other options. ``batched=False`` runs every one alone.

    >>> rs = simulate_many(range(3), n=11, movement="rigid")
    >>> [r.outcome for r in rs], [r.seed for r in rs], rs[0].engine
    (['gathered', 'gathered', 'gathered'], [0, 1, 2], 'batched')
    >>> rs[1].instants == simulate(n=11, movement="rigid", seed=1).instants
    True
    """
    for k in options:
        if k not in _OPTIONS or k == "seed":
            raise GatherlabError(f"simulate_many() has no option {suggest(str(k), _OPTIONS - {'seed'})}"
                                 + (" (give the seeds as its first argument)" if k == "seed" else ""))
    if isinstance(seeds, (str, bytes, dict)) or not hasattr(seeds, "__iter__"):
        raise GatherlabError(f"seeds must be a list of whole numbers >= 0, got {type(seeds).__name__}")
    if not isinstance(batched, bool):
        raise GatherlabError(f"batched must be True or False, got {batched!r}")
    seeds = list(seeds)
    given: Any = config  # any sequence of points: RunSpec checks and converts it
    spec = RunSpec(config=given, seed=seeds[0] if seeds else 0, **options)
    return Results(run_many(spec, seeds, batch=batched))


def _observers(observers) -> list:
    if isinstance(observers, (str, bytes, dict)) or not hasattr(observers, "__iter__"):
        raise GatherlabError(f"observers must be a list of observers, got {type(observers).__name__}")
    out = list(observers)
    for i, o in enumerate(out):
        missing = [m for m in ("start", "step", "finish") if not callable(getattr(o, m, None))]
        if missing:
            raise GatherlabError(f"observers[{i}] has no {missing[0]}() method (an observer has start, step "
                                 f"and finish: see gatherlab.engine.loop.Observer)")
    return out


def decide_all(config: Sequence, *, algorithm: Any = DEFAULTS["algorithm"], arithmetic: str = DEFAULTS["arithmetic"],
               tolerance: float | None = None, seed: int | None = None, frames: str = DEFAULTS["frames"],
               multiplicity: str = DEFAULTS["multiplicity"], force: bool = False, timing: str | None = None,
               colours: Any = None, visibility: Any = None) -> dict:
    """One Compute step for every robot of ``config``, each through its own local
    frame, with the destination mapped back to the global frame.

    ``timing="async"`` reads ``config`` as an ASYNC snapshot: the positions at a
    robot's Look, robots under way seen where they are; the Compute on it is the
    same, and each robot's result is what it would move on, however long it waits.
    ``colours``: the lights of luminous robots (as for a run); each robot's new
    colour is reported. ``visibility``: limited visibility, each robot sees the
    robots within V of it.

    >>> out = decide_all([(0, 0), (0, 0), (2, 0), (2, 0), (0, 1)], arithmetic="exact", seed=0)
    >>> [(r["case"], r["action"], r["destination"]) for r in out["robots"]][4]
    ('maxp2', 'move-carefully', ['0', '0'])
    """
    if config is None:
        raise GatherlabError("config must be a list of (x, y) points, got None")
    # the checks of a run's spec, for the options that a Compute step has
    given: Any = config  # any sequence of points: RunSpec checks and converts it
    spec = RunSpec(config=given, algorithm=algorithm, arithmetic=arithmetic, tolerance=tolerance, seed=seed,
                   frames=frames, multiplicity=multiplicity, force=force, timing=timing, colours=colours,
                   visibility=visibility).resolved()
    assert spec.seed is not None  # resolved
    st = streams(spec.seed)
    kernel = make_kernel(spec.arithmetic, tolerance=spec.value("tolerance") if spec.arithmetic != "exact" else 0.0)
    alg = spec.algorithm_object
    multiplicity, frames = spec.multiplicity, spec.frames
    start = to_configuration(spec.config, kernel)
    e = 0  # float arithmetic out of range: decide on the configuration times 2**e (exact), as a run would
    if not kernel.exact and float_verdict(start.points, 0.0) == Outcome.RANGE:
        found = range_exponent(start.positions) if capabilities(alg).frame_invariant else None
        if found is None:
            raise GatherlabError("float range exceeded: the configuration's coordinates or span are beyond what "
                                 "float predicates can square (and it cannot be rescaled exactly); use exact "
                                 "arithmetic")
        e = found
        start = Configuration(tuple((math.ldexp(x, e), math.ldexp(y, e)) for x, y in start.positions))
    source = FrameSource(frames, kernel, st.frames_key)
    lights = initial_colours(alg, spec.value("colours"), start.n, st.init)
    def out(x):
        return kernel.to_output(math.ldexp(x, -e) if e else x)
    robots = []
    for i, q in enumerate(start.positions):
        vis = None if spec.visibility is None else kernel.num(Fraction(spec.visibility))
        decision, d = decide(start, i, source.frame(i, q), alg, kernel, multiplicity, lights, vis)
        robots.append({"index": i, "position": [out(q[0]), out(q[1])], "case": decision.case,
                       "action": decision.action, "tie": decision.tie,
                       "destination": [out(d[0]), out(d[1])],
                       **({"colour": lights[i], "new_colour": decision.colour or lights[i]} if lights else {})})
    return {"algorithm": alg.name, "arithmetic": kernel.name, "seed": st.seed, "frames": frames,
            "timing": spec.value("timing"), "robots": robots}


_sig = inspect.signature(simulate)
simulate.__signature__ = _typed_signature(  # type: ignore[attr-defined]
    simulate, [p for p in _sig.parameters.values() if p.kind != inspect.Parameter.VAR_KEYWORD])


def hunt(algorithm: Any = "dieudonne-petit", n: Any = "3", **options: Any) -> HuntResult:
    """The hunt of ``gatherlab hunt`` from Python: ``algorithm`` (a name, a
    ``file.py:attr`` reference or an algorithm object), ``n`` (``5``, ``"3-9"``,
    ``"3,5"``) and the hunt's options by their Python names (``episodes``,
    ``seed``, ``movement``, ``frames``, ``multiplicity``, ``search``, ``box``,
    ``depth``, ``max_states``, ``scheduler``, ``lattice``, ``out``, ``jobs``, ...;
    docs/search.md). Returns a :class:`~gatherlab.viz.notebook.HuntResult`: the
    report, its volume, the claims and every certificate found (a function of the
    options and the seed, as the command's).

    >>> h = hunt("dieudonne-petit", 3, movement="rigid", search="systematic", seed=0)
    >>> h.complete, sorted(h.certificates)[0].startswith("non-gathering-n3")
    (True, True)
    """
    names = set(inspect.signature(Hunt.__init__).parameters) - {"self", "algorithm", "ns", "progress"}
    for k in options:
        if k not in names:
            raise GatherlabError(f"hunt() has no option {suggest(str(k), names)}")
    h = Hunt(algorithm, str(n), **options)
    rep = h.run()
    certificates = {f"{claim}-n{k}": cert for (claim, k), cert in sorted(h.found.items())}
    certificates.update({f"bivalent-n{k}": cert for k, cert in sorted(h.impossibility.items())})
    return HuntResult(rep, certificates, format_report(rep))


def read_sweep(folder) -> Any:
    """A sweep's dataset (``gatherlab sweep ... --out FOLDER``) as a pandas DataFrame: one row per run, the
    columns of docs/sweep.md."""
    return _read_sweep(folder)
