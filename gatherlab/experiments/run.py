"""From a :class:`~gatherlab.experiments.runspec.RunSpec` to a running :class:`~gatherlab.engine.Simulation`."""
from __future__ import annotations

import contextlib
import re
import warnings
from fractions import Fraction
from typing import Any, Sequence

from .. import guard
from .._random import streams
from ..claims.monitors import ClaimMonitor
from ..engine.asynchrony import AsyncSimulation, InstantEvents, async_engine
from ..engine.backends import choose_engine
from ..engine.loop import Observer, Simulation, check_record
from ..engine.outcome import RunResult
from ..errors import GatherlabError, ModelWarning
from ..geometry.hull import on_one_line
from ..geometry.kernel import make_kernel
from ..model.configuration import Configuration
from ..model.frames import FrameSource
from ..policies.faults import Crashes, get_fault_model
from ..policies.movement import expand_sigma, make_stop_policy
from ..policies.schedulers import SCHEDULERS, make_scheduler
from ..policies.timing import Timing
from .generators import generate, generate_array
from .loops import watch
from .runspec import RunSpec
from ..algorithms.base import capabilities

#: Beyond this many robots the per-robot lists are left out of the results.
LIST_LIMIT = 100_000


class _Sets(tuple):
    """Activation sets that remember the file they were read from."""

    def __new__(cls, sets, source: str):
        self = super().__new__(cls, sets)
        self.source = source
        return self


#: the exact text of an integer or a fraction of integers, as a spec writes coordinates
_RATIONAL_TEXT = re.compile(r"-?[0-9]+(?:/[0-9]*[1-9][0-9]*)?")


def _float_of(v) -> float:
    """``float(Fraction(v))``: the nearest float of an exact coordinate (Python's
    division of integers rounds correctly, as ``Fraction.__float__`` does)."""
    if type(v) is str and _RATIONAL_TEXT.fullmatch(v):
        num, _, den = v.partition("/")
        return int(num) / int(den) if den else float(int(num))
    return float(Fraction(v))


def to_configuration(points, kernel) -> Configuration:
    """Exact coordinates (strings or numbers) as a configuration of the kernel's numbers."""
    out = []
    num = _float_of if not kernel.exact else lambda v: kernel.num(Fraction(v))
    for i, (x, y) in enumerate(points):
        try:
            out.append((num(x), num(y)))
        except OverflowError:
            raise GatherlabError(f"coordinate of robot {i} is too large for float arithmetic") from None
    return Configuration(tuple(out))


def uses_events(spec: RunSpec) -> bool:
    """Whether ``spec`` runs on the event engine: ASYNC timing, lights, limited
    visibility or crash faults (SSYNC then as its instants)."""
    return (spec.value("timing") == "async" or capabilities(spec.algorithm_object).luminous
            or spec.visibility is not None or spec.crash is not None or spec.engine == "events")


def build(spec: RunSpec, *, record: bool = False,
          observers: Sequence[Observer] = ()) -> Simulation | AsyncSimulation:
    """The simulation of ``spec`` (its seed drawn if it has none)."""
    spec = spec.resolved()
    st = streams(spec.seed)
    alg = spec.algorithm_object
    kernel = make_kernel(spec.arithmetic, tolerance=spec.value("tolerance") if not spec.arithmetic == "exact"
                         else 0.0)
    observers = list(observers)
    n = spec.robots
    if record:
        check_record(n)  # before the start is generated
    events = uses_events(spec)
    crashes = bool(spec.crash)  # (--crash 0, or no robot@event: no crash faults)
    limited = spec.visibility is not None or crashes
    if spec.check_claims:
        # SSYNC as instants (engine events, luminous robots) without faults: the SSYNC claims, on each
        # instant's Step; any other event run: the claims of events
        instant_claims = events and spec.value("timing") == "ssync" and not limited
        observers.append(ClaimMonitor(kernel, spec.multiplicity, n, capabilities(alg).claims,
                                      events=events and not instant_claims,
                                      faults=limited, invariants=capabilities(alg).invariants,
                                      crashes=crashes and spec.value("fault_model") not in
                                      capabilities(alg).tolerates))
    engine = async_engine(spec.engine, alg, kernel.exact, spec.multiplicity, limited=limited,
                          timing=Timing(spec.value("async_model") or "lc-atomic", spec.value("reads") or "atomic"),
                          needs_steps=any(o.needs_steps for o in observers)) \
        if events else choose_engine(spec.engine, alg, spec.multiplicity,
                                     needs_steps=any(o.needs_steps for o in observers))
    start = None
    if spec.config is not None:
        if spec._floats is not None and not kernel.exact:  # (a start given as floats: the floats themselves)
            start = Configuration(spec._floats)
        else:
            start = to_configuration(spec.config, kernel)
    else:
        init = spec.value("init")
        if engine == "fast" and not kernel.exact and spec.multiplicities is None and not record and not events:
            start = generate_array(init, n, st.init)  # large float runs: straight to an array
        if start is None:
            start = to_configuration(generate(init, n, st.init, multiplicities=spec.multiplicities), kernel)
    if capabilities(alg).on_a_line:
        positions = start.positions if isinstance(start, Configuration) else [tuple(p) for p in start.tolist()]
        if not on_one_line(set(positions), kernel.scaled(positions)):
            raise GatherlabError(f"{alg.name} is an algorithm of robots on a line: the start is not on one line "
                                 f"(give --init collinear, or a configuration on one line)")
    if n % 2 == 0 and capabilities(alg).odd_n_only:
        warnings.warn(f"n = {n} is even: the theorem gives no guarantee of gathering", ModelWarning, stacklevel=3)
    if events:  # ASYNC, lights, limited visibility: the event engine (SSYNC as its instants)
        return _build_async(spec, st, alg, kernel, start, observers, record, engine)
    options = {o: spec.value(o) for o in getattr(SCHEDULERS[spec.scheduler], "options", ())}
    if spec.replay is not None:
        options["replay"] = _Sets(spec.replay, spec._replay_source)
    sched = make_scheduler(spec.scheduler, n, st.scheduler, **options)
    move = make_stop_policy(spec.movement, spec.value("sigma"), n, kernel, st.stops_key)
    frames = FrameSource(spec.frames, kernel, st.frames_key)
    positions = start.positions if isinstance(start, Configuration) else start
    parameters = {
        "algorithm": alg.name, "n": n, "init": spec.value("init") if spec.config is None else "file",
        **({"multiplicities": list(spec.multiplicities)} if spec.multiplicities else {}),
        **sched.describe(), **move.describe(), "arithmetic": kernel.name,
        **({"tolerance": spec.value("tolerance")} if not kernel.exact else {}),
        "frames": spec.frames, "multiplicity": spec.multiplicity, "max_instants": spec.max_instants,
        "check_claims": spec.check_claims, **({"max_bits": spec.value("max_bits")} if kernel.exact else {}),
        "seed": spec.seed,
        # the seed and the generator replay a large start; listing it would swamp the output
        "initial": kernel.to_outputs(positions) if n <= LIST_LIMIT else None,
        "engine": engine,
    }
    spec_dict = spec.to_dict() if n <= LIST_LIMIT or spec.config is None else None
    loops = watch(spec, alg, n, kernel, sched, move, frames, start) if isinstance(start, Configuration) else None
    parameters["loops"] = None if loops is None else "certified" if kernel.exact else "suspected"
    return Simulation(start, algorithm=alg, scheduler=sched, movement=move, frames=frames, kernel=kernel,
                      detection=spec.multiplicity, max_instants=spec.value("max_instants"),
                      max_bits=spec.value("max_bits") or 0, record=record, parameters=parameters,
                      spec=spec_dict, seed=spec.seed, observers=observers, engine=engine, loops=loops)


def _crashes(spec: RunSpec, n: int, rng) -> Crashes:
    """The run's crash faults, as its fault model plans them (none without crash)."""
    if spec.crash is None:
        return Crashes()
    model = get_fault_model(spec.value("fault_model"))
    return Crashes(model, model.plan(spec.crash, n, rng))


def initial_colours(alg: Any, given, n: int, rng) -> list | None:
    """Luminous robots: the lights at the start — given, drawn ("random", from
    ``rng``) or the algorithm's preset colour; None for robots without lights."""
    if not capabilities(alg).luminous:
        return None
    palette = alg.colours
    if given == "random":
        return [palette[int(i)] for i in rng.integers(len(palette), size=n)]
    return list(given) if given is not None else [alg.initial] * n


def _build_async(spec: RunSpec, st, alg, kernel, start, observers, record, engine: str) -> AsyncSimulation:
    """An ASYNC run (``timing="async"``): the random, round-robin or replay event scheduler, on
    the faithful events or (``engine`` fast) the algorithm's vectorized path."""
    n = spec.robots
    rigid = spec.movement == "rigid"
    k, k_fair = spec.value("k"), spec.value("k_fair")
    timing = Timing(spec.value("async_model") or "lc-atomic", spec.value("reads") or "atomic")
    if spec.value("timing") == "ssync":  # luminous robots in SSYNC: its instants, played as events
        options = {o: spec.value(o) for o in getattr(SCHEDULERS[spec.scheduler], "options", ())}
        if spec.replay is not None:
            options["replay"] = _Sets(spec.replay, spec._replay_source)
        sched = InstantEvents(make_scheduler(spec.scheduler, n, st.scheduler, **options),
                              make_stop_policy(spec.movement, spec.value("sigma"), n, kernel, st.stops_key), n,
                              # engine events: the SSYNC engine's budget, in instants
                              max_instants=spec.value("max_instants") if spec.engine == "events" else None)
    else:  # the registered scheduler's ASYNC side, with the RunSpec fields it reads
        cls = SCHEDULERS[spec.scheduler]
        sched = cls.create_events(n, st.scheduler, timing=timing, palette=capabilities(alg).palette, rigid=rigid,
                                  kernel=kernel, **{o: spec.value(o) for o in cls.event_options})
    # engine events: InstantEvents keeps the budget of instants (an instant is at most 1 + n events)
    max_events = spec.value("max_instants") * (n + 1 if spec.engine == "events" else 1) + (spec.engine == "events")
    sigma = [kernel.num(1)] * n if rigid else [kernel.num(s) for s in expand_sigma(spec.value("sigma"), n)]
    colours = initial_colours(alg, spec.value("colours"), n, st.init)
    crashes = _crashes(spec, n, st.init)
    frames = FrameSource(spec.frames, kernel, st.frames_key)
    out = kernel.to_output
    parameters = {
        "algorithm": alg.name, "n": n, "init": spec.value("init") if spec.config is None else "file",
        "timing": spec.value("timing"), **timing.to_dict(), "scheduler": sched.name,
        **({"colours": colours} if colours is not None else {}),
        **({"visibility": spec.visibility} if spec.visibility is not None else {}),
        **({"crash": crashes.pairs()} if crashes else {}),
        **({"fault_model": spec.fault_model} if crashes and spec.value("fault_model") != "crash" else {}),
        **({"k": k} if k is not None else {}),
        **({"k_fair": k_fair} if k_fair is not None else {}),
        "fairness_bound": sched.bound, "movement": "rigid" if rigid else "non-rigid",
        **({} if rigid else {"sigma": [out(s) for s in sigma]}), "arithmetic": kernel.name,
        "frames": spec.frames, "multiplicity": spec.multiplicity, "max_instants": spec.max_instants,
        "max_bits": spec.value("max_bits"), "seed": spec.seed,
        # the claims checked after every event (those of the event loop: closure, cas1, sechull)
        **({"check_claims": True, "claims_watched": [*next(o.watched for o in observers if isinstance(o, ClaimMonitor)),
                                                     *(["connectivity"] if spec.visibility is not None and
                                                       capabilities(alg).keeps_connectivity else [])]}
           if spec.check_claims else {}),
        "initial": kernel.to_outputs(start.positions),
        "engine": "async-fast" if engine == "fast" else "events" if spec.engine == "events" else "async",
    }
    return AsyncSimulation(start, algorithm=alg, scheduler=sched, frames=frames, kernel=kernel,
                           detection=spec.multiplicity, sigma=sigma, max_events=max_events,
                           max_bits=spec.value("max_bits") or 0, parameters=parameters, spec=spec.to_dict(),
                           seed=spec.seed, engine=engine, colours=colours,
                           visibility=None if spec.visibility is None else kernel.num(Fraction(spec.visibility)),
                           crashes=crashes, timing=timing, observers=observers, record=record)


def run(spec: RunSpec, *, record: bool = False, observers: Sequence[Observer] = ()) -> RunResult:
    """Run ``spec`` and return its result (within ``--time-limit``, if one is set:
    past it, a ``timeout:`` error)."""
    with time_limited(spec):
        return build(spec, record=record, observers=observers).run()


@contextlib.contextmanager
def time_limited(spec: RunSpec):
    """A run within the run time limit of :mod:`gatherlab.guard`; past it, a one-line ``timeout:`` error."""
    try:
        with guard.run_limit():
            yield
    except guard.OutOfTime as e:
        seed = f", seed {spec.seed}" if spec.seed is not None else ""
        raise guard.timeout_error(e, f"the run of n = {spec.robots} robots{seed}") from None
