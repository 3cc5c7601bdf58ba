"""Many runs of one spec, one per seed, on the batched engine where the spec allows it.

:func:`run_many` is what ``gatherlab.simulate_many`` and the sweep call. Each
seed's run is the run ``gatherlab run`` gives for the spec with that seed: the
same streams (the start generator's and the scheduler's generators, the stop
key, all from the seed), the same start, and the batched engine
(:mod:`gatherlab.engine.batched`) for the instants. A run the batched engine
hands back, and every run of a spec it does not cover (:func:`batch_unavailable`
says why), is run by the single-run engine.
"""
from __future__ import annotations

import contextlib
import dataclasses
import gc
import math
import time
from typing import Sequence

import numpy as np

from .._random import Lanes, check_seed
from ..engine.batched import BIVALENT, BUDGET, CYCLE, GATHERED, HANDED_BACK, PRECISION, run_batch
from ..algorithms.base import BatchedPath, capabilities
from ..engine.loop import Simulation
from ..engine.outcome import Outcome, RunResult
from ..geometry.kernel import make_kernel
from ..policies.schedulers import RandomFair, RandomFairMany
from .generators import DISK_STEP, generate, generate_array
from .run import build, run, to_configuration
from .runspec import RunSpec

#: the batched engine is for small n: the SEC looks at every triple of robots
MAX_ROBOTS = 64
#: elements of the largest per-instant array of a batch (runs × triples, or runs × pairs of robots)
BATCH_ELEMENTS = 800_000
#: runs per batch at most (larger batches spread the per-instant cost of the loop over more runs)
BATCH_CAP = 4096
#: the smallest tolerance the batched engine takes: its margins (eps/16 to
#: 16·eps) must stay far above the rounding of the coordinates
MIN_TOLERANCE = 1e-12

_OUTCOMES = {GATHERED: Outcome.GATHERED, BUDGET: Outcome.BUDGET, CYCLE: Outcome.CYCLE, BIVALENT: Outcome.BIVALENT,
             PRECISION: Outcome.PRECISION}
_FIXED_POINT = "fixed point: no robot moved in a whole epoch"


def batch_unavailable(spec: RunSpec) -> str | None:
    """Why the batched engine does not run ``spec`` (None: it does)."""
    alg = spec.algorithm_object
    path: BatchedPath | None = getattr(alg, "batched", None)
    checks = (
        (path is None, f"{alg.name} has no batched path"),
        (spec.engine != "auto", f"engine {spec.engine} was asked for"),
        (spec.arithmetic != "float", "exact arithmetic"),
        (spec.arithmetic == "float" and (spec.value("tolerance") or 0) < MIN_TOLERANCE,
         f"a tolerance below {MIN_TOLERANCE:g}"),
        (spec.multiplicity != "strong", f"{spec.multiplicity} multiplicity detection"),
        (spec.scheduler != "random", f"the {spec.scheduler} scheduler (the batched engine draws the random one)"),
        (spec.value("timing") != "ssync", "ASYNC timing"),
        (spec.visibility is not None or spec.crash is not None or capabilities(alg).luminous,
         "limited visibility, crash faults or lights"),
        (spec.check_claims, "check_claims (the monitors read the per-robot steps)"),
        (not spec.robots <= MAX_ROBOTS, f"more than {MAX_ROBOTS} robots"),
    )
    for bad, why in checks:
        if bad:
            return why
    return None


def _batch_size(spec: RunSpec) -> int:
    """Runs per batch: the algorithm's batched path's ``runs_per_batch(n)``, else as
    many as keep its largest arrays (runs × triples, or runs × pairs) within
    :data:`BATCH_ELEMENTS`, at most :data:`BATCH_CAP`."""
    n, path = spec.robots, getattr(spec.algorithm_object, "batched")  # noqa: B009 - not in the Algorithm protocol
    if hasattr(path, "runs_per_batch"):
        return int(path.runs_per_batch(n))
    return max(16, min(BATCH_CAP, BATCH_ELEMENTS // max(math.comb(n, 3), n * n)))


def run_many(spec: RunSpec, seeds: Sequence[int], *, batch: bool = True) -> list[RunResult]:
    """The run of ``spec`` for every seed, in seed order (``spec``'s own seed is
    ignored). ``batch=False``: every run on the single-run engine."""
    seeds = [check_seed(s) for s in seeds]
    if not seeds:
        return []
    if not batch or batch_unavailable(spec) is not None:
        return [run(dataclasses.replace(spec, seed=s)) for s in seeds]
    size = _batch_size(spec)
    small = [s for s in seeds if s < Lanes.MAX_SEED]
    done: dict[int, RunResult] = {}
    for i in range(0, len(small), size):
        chunk = small[i:i + size]
        done.update(zip(chunk, _run_batch(spec, chunk)))
    return [done[s] if s in done else run(dataclasses.replace(spec, seed=s)) for s in seeds]


def _starts(spec: RunSpec, n: int, kernel, seeds: list[int]) -> np.ndarray:
    """The start of every seed's run (B, n, 2), as :func:`~gatherlab.experiments.run.build`
    makes it from the seed's first stream."""
    B = len(seeds)
    if spec.config is not None:
        return np.broadcast_to(np.array(to_configuration(spec.config, kernel).positions), (B, n, 2)).copy()
    init = spec.value("init")
    if init == "disk" and spec.multiplicities is None:
        # disk_grid's first draw of every run at once; a run whose draw is short of
        # n points in the disk (or that Lemire's method redraws) draws with numpy
        k = int(n * 1.3) + 16
        values, exact = Lanes(seeds, 0).bounded(np.arange(B), 2 * k, -DISK_STEP, DISK_STEP)
        c = values.reshape(B, k, 2)
        inside = (c * c).sum(axis=2) <= DISK_STEP * DISK_STEP
        take = np.argsort(~inside, axis=1, kind="stable")[:, :n]
        P = np.take_along_axis(c, take[..., None], axis=1) / DISK_STEP
        for b in np.flatnonzero((inside.sum(axis=1) < n) | ~exact):
            P[b] = generate_array(init, n, _init_stream(seeds[b]))
        return P
    out = []
    for s in seeds:
        rng = _init_stream(s)
        start = generate_array(init, n, rng) if spec.multiplicities is None else None
        if start is None:
            start = np.array(to_configuration(generate(init, n, rng, multiplicities=spec.multiplicities),
                                              kernel).positions)
        out.append(start)
    return np.array(out, dtype=np.float64).reshape(B, n, 2)


def _init_stream(seed: int):
    """The start generator's stream of a seed (the first of :func:`gatherlab._random.streams`)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0,)))


def _run_batch(spec: RunSpec, seeds: list[int]) -> list[RunResult]:
    wall = time.perf_counter()
    template = build(dataclasses.replace(spec, seed=seeds[0]))  # the parameters and spec of every run
    assert isinstance(template, Simulation)  # SSYNC without events (batch_unavailable)
    n = spec.robots
    kernel = make_kernel("float", tolerance=spec.value("tolerance"))
    move = template.movement
    if not getattr(move, "batched", False):
        return [run(dataclasses.replace(spec, seed=s)) for s in seeds]
    keys = (Lanes(seeds, 3).raw(np.arange(len(seeds)), 1)[:, 0] >> np.uint64(1) if not move.deterministic
            else np.zeros(len(seeds), dtype=np.uint64))  # the stop key: streams()'s fourth stream
    P0 = _starts(spec, n, kernel, seeds)
    sched = template.scheduler
    assert isinstance(sched, RandomFair)
    many = RandomFairMany(n, sched.p, Lanes(seeds, 1), sched.bound)
    path: BatchedPath = getattr(spec.algorithm_object, "batched")  # noqa: B009 - not in the Algorithm protocol
    res = run_batch(P0, decide=path.decide, scheduler=many, movement=move,
                    stop_keys=keys, rel_tol=kernel.rel_tol,
                    max_instants=spec.value("max_instants"),
                    fixed_points=capabilities(spec.algorithm_object).frame_invariant)
    per_run = round((time.perf_counter() - wall) / len(seeds), 6)
    with _collector_paused():
        return _results(spec, seeds, res, P0, template, many.bound, path.CASES, per_run)


@contextlib.contextmanager
def _collector_paused():
    """Python's cyclic garbage collector off while a batch's results are built: they
    are thousands of small lists and dicts, none of them garbage, and the collector
    would otherwise walk every result built so far several times per batch."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _case_sequences(codes: np.ndarray, instants: np.ndarray, k: int) -> tuple[list[list[int]], list[list[int]]]:
    """Per run: its cases in order, each repetition once, and the instants in each
    (the run loop's ``cases`` and ``case_instants``), from the batch's case codes
    (B, T) up to the run's last instant or its first -1 (gathered)."""
    B = len(codes)
    codes = codes[:, :int(instants.max(initial=0)) + 1]
    cols = np.arange(codes.shape[1])
    valid = np.logical_and.accumulate(codes >= 0, axis=1) & (cols <= instants[:, None])
    first = np.ones((B, 1), dtype=bool)
    change = valid & np.concatenate([first, codes[:, 1:] != codes[:, :-1]], axis=1)
    rows, at = np.nonzero(change)
    starts = np.searchsorted(rows, np.arange(B + 1)).tolist()
    seq = codes[rows, at].tolist()
    counts = np.stack([(valid & (codes == c)).sum(axis=1) for c in range(k)], axis=1).tolist()
    return [seq[starts[i]:starts[i + 1]] for i in range(B)], counts


def _results(spec: RunSpec, seeds: list[int], res, P0: np.ndarray, template: Simulation, bound: int,
             names: tuple, per_run: float) -> list[RunResult]:
    """One :class:`RunResult` per seed of a batch (a run handed back is run again alone)."""
    n = spec.robots
    results = []
    params, spec_dict = template.parameters, template.spec or {}
    listed = params.get("initial") is not None
    finals, initials = res.final.tolist(), P0.tolist() if listed else None
    outcomes, instants, epochs = res.outcome.tolist(), res.instants.tolist(), res.epochs.tolist()
    distances, activations, idles = res.distance.tolist(), res.activations.tolist(), res.max_idle.tolist()
    sequences, counts = _case_sequences(res.cases, res.instants, len(names))
    for i, s in enumerate(seeds):
        code = outcomes[i]
        if code == HANDED_BACK:
            results.append(run(dataclasses.replace(spec, seed=s)))
            continue
        outcome = _OUTCOMES[code]
        gathered = outcome == Outcome.GATHERED
        cases = [names[c] for c in sequences[i]]
        case_instants = {names[c]: counts[i][c] for c in dict.fromkeys(sequences[i])}  # (in order of appearance)
        final = finals[i]
        t = instants[i]
        results.append(RunResult(
            outcome=outcome, gathered=gathered, instants=t, epochs=epochs[i],
            point=list(final[0]) if gathered else None, n=n, seed=s, cases=cases, case_instants=case_instants,
            distance=distances[i], activations=activations[i], violations=[],
            cycle={"start": t, "length": 0, "kind": _FIXED_POINT} if outcome == Outcome.CYCLE else None,
            fairness={"bound": bound, "max_idle": idles[i]}, max_bits=None,
            parameters={**params, "seed": s, "initial": initials[i] if initials else None, "engine": "batched"},
            engine="batched", wall_seconds=per_run, final=final, spec={**spec_dict, "seed": s}, rescaled=[]))
    return results
