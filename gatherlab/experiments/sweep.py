"""``gatherlab sweep``: a grid of runs to a resumable Parquet dataset.

A sweep spec (TOML) names fixed values, swept ones and a number of seeds::

    seeds = 50                 # or a list of seeds: [0, 1, 7]
    partition = ["algorithm"]  # hive partitions of the dataset (optional)
    [fixed]
    algorithm = "dieudonne-petit"
    movement = "rigid"
    [grid]                     # the product of these lists
    n = [5, 7, 9]
    scheduler = ["fsync", "random"]
    [zip]                      # optional: lists of one length, varied together
    init = ["disk", "grid"]
    fairness_bound = [10, 20]

A grid value is a list or a range ``{start = 3, stop = 11, step = 2}`` (stop
included). Every key is a :class:`~gatherlab.experiments.runspec.RunSpec` field;
each point of the grid is checked as a ``RunSpec`` before anything runs. Each run
has a key, a hash of its whole spec and seed, so the same spec gives the same
keys.

The dataset (``OUT/data``, pyarrow) has one row per run: every spec field under
its ``RunSpec`` name, ``key``, the outcome and its figures, the wall and CPU
time, the gatherlab version, ``spec`` (the run's spec as JSON: ``gatherlab run
--spec`` reproduces it) and ``error`` (a run that fails is a row with its error,
never a failed sweep). Rows are written in chunks, each a Parquet file written
under a hidden name and renamed into place, so a sweep killed at any moment loses
only the runs of its unwritten chunk; the same command again skips every key on
disk. Runs go to a local process pool (``jobs``) or to a Dask cluster
(``executor="dask"``, ``address``); the rows are the same either way, wall and
CPU time aside.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import sys
import time
import tomllib
import urllib.parse
import uuid
from dataclasses import fields
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any, Callable

from ..algorithms.base import named_in_file
from ..errors import GatherlabError, suggest
from ..inputs import plain, python_numbers, read_json, read_text
from ..guard import Terminated, stop_pool, time_limits, worker_init, worker_state
from ..outputs import atomic, folder_lock, write_error, write_text
from .batch import batch_unavailable, run_many
from .run import run as run_spec
from .runspec import RunSpec, option_kinds

#: the RunSpec fields a sweep may set
FIELDS = tuple(f.name for f in fields(RunSpec) if not f.name.startswith("_"))
#: the sweep's column types, from RunSpec's annotations (a new RunSpec field is typed with no edit here)
_KINDS = option_kinds()
INTS = {name for name, kind in _KINDS.items() if kind == "int"}
FLOATS = {name for name, kind in _KINDS.items() if kind == "float"}
BOOLS = {name for name, kind in _KINDS.items() if kind == "bool"}
#: the figures of a run, beside its spec fields
METRICS = ("key", "outcome", "gathered", "instants", "epochs", "activations", "distance", "cases", "violations",
           "violated_claims", "engine", "wall_seconds", "cpu_seconds", "version", "spec", "error")
CHUNK_ROWS = 2000      # rows per file at most
CHUNK_SECONDS = 10.0   # and a file at least this often while runs come in
TASK_RUNS = 1000       # runs per task sent to a worker at most (and 8 tasks per worker at least)
MAX_RUNS = 10_000_000
INT64_MAX = 2**63 - 1  # the dataset's integer columns are int64
try:
    __version__ = version("gatherlab")
except PackageNotFoundError:  # a source tree that is not installed
    __version__ = "unknown"


def _python(value):
    """A spec from Python with numpy's numbers as Python's (tables, lists and tuples walked; a tuple as a list)."""
    if isinstance(value, dict):
        return {k: _python(v) for k, v in value.items()}
    value = python_numbers(value)
    if isinstance(value, (list, tuple)):
        return [_python(v) for v in value]
    return value


def _range(value: dict, key: str) -> list:
    unknown = set(value) - {"start", "stop", "step"}
    if unknown or "start" not in value or "stop" not in value:
        raise GatherlabError(f"grid.{key}: a range is {{start = A, stop = B, step = C}} (stop included)")
    start, stop, step = value["start"], value["stop"], value.get("step", 1)
    if not all(isinstance(v, int) and not isinstance(v, bool) for v in (start, stop, step)) or step <= 0:
        raise GatherlabError(f"grid.{key}: a range takes whole numbers and a positive step")
    if (stop - start) // step + 1 > MAX_RUNS:
        raise GatherlabError(f"grid.{key}: the range has more than {MAX_RUNS:,} values")
    return list(range(start, stop + 1, step))


def _check_key(key: str, where: str) -> None:
    if key not in FIELDS:
        raise GatherlabError(f"{where}: not a RunSpec field: {suggest(key, FIELDS)}")
    if key == "seed":
        raise GatherlabError(f"{where}: seed is given by the top-level seeds (a count or a list)")


class Sweep:
    """A parsed sweep spec: its grid points and seeds."""

    def __init__(self, spec: dict, source: str = "the sweep spec"):
        if not isinstance(spec, dict):
            raise GatherlabError(f"{source}: expected a table")
        spec = _python(spec)  # numpy's numbers and arrays as Python's, as numpy users expect
        unknown = sorted(set(spec) - {"seeds", "fixed", "grid", "zip", "partition"})
        if unknown:
            raise GatherlabError(f"{source}: unknown key {unknown[0]!r} (a sweep has seeds, fixed, grid, zip, "
                                 f"partition)")
        seeds = spec.get("seeds", 1)
        if isinstance(seeds, int) and not isinstance(seeds, bool):
            if not 1 <= seeds <= MAX_RUNS:
                raise GatherlabError(f"{source}: seeds must be from 1 to {MAX_RUNS:,}, got {seeds}")
            self.seeds = list(range(seeds))
        elif isinstance(seeds, list) and seeds and all(isinstance(s, int) and not isinstance(s, bool) and s >= 0
                                                       for s in seeds):
            if len(set(seeds)) != len(seeds):
                raise GatherlabError(f"{source}: seeds lists a seed twice")
            self.seeds = list(seeds)
        else:
            raise GatherlabError(f"{source}: seeds is a count (seeds = 50) or a list of seeds >= 0")
        if max(self.seeds) > INT64_MAX:
            raise GatherlabError(f"{source}: a seed of a sweep is at most 2^63 - 1 (the dataset's seed column is "
                                 f"a 64-bit integer), got {_shown({'seed': max(self.seeds)})}")
        self.fixed = spec.get("fixed", {})
        grid, zipped = spec.get("grid", {}), spec.get("zip", {})
        for name, table in (("fixed", self.fixed), ("grid", grid), ("zip", zipped)):
            if not isinstance(table, dict):
                raise GatherlabError(f"{source}: [{name}] must be a table of RunSpec fields")
            for key in table:
                _check_key(key, f"{source}, [{name}]")
        both = (set(self.fixed) & set(grid)) | (set(self.fixed) & set(zipped)) | (set(grid) & set(zipped))
        if both:
            raise GatherlabError(f"{source}: {sorted(both)[0]} is given twice (in two of fixed, grid, zip)")
        self.grid = {}
        for key, value in grid.items():
            values = _range(value, key) if isinstance(value, dict) else value
            if not isinstance(values, list) or not values:
                raise GatherlabError(f"{source}: grid.{key} must be a non-empty list or a range")
            self.grid[key] = values
        lengths = {len(v) if isinstance(v, list) else -1 for v in zipped.values()}
        if zipped and (len(lengths) != 1 or -1 in lengths or 0 in lengths):
            raise GatherlabError(f"{source}: [zip] holds non-empty lists of one length")
        self.zip = dict(zipped)
        self.partition = spec.get("partition", [])
        if not isinstance(self.partition, list) or not all(isinstance(p, str) for p in self.partition):
            raise GatherlabError(f"{source}: partition is a list of field names")
        swept = set(self.grid) | set(self.zip) | set(self.fixed)
        for p in self.partition:
            if p not in swept:
                raise GatherlabError(f"{source}: partition field {p!r} is not given in fixed, grid or zip")
            if p in BOOLS or p in ("config", "replay", "events", "multiplicities", "colours"):
                raise GatherlabError(f"{source}: partition by {p} is not offered (a partition field holds a "
                                     f"number or a name)")
        size = math.prod(len(v) for v in self.grid.values()) * (len(next(iter(self.zip.values()))) if self.zip
                                                                 else 1) * len(self.seeds)
        if size > MAX_RUNS:
            raise GatherlabError(f"{source}: {size:,} runs; a sweep takes at most {MAX_RUNS:,}")
        self.points = self._points()
        self.checked = [self._check(pt, source) for pt in self.points]
        seen: dict = {}
        for pt, checked in zip(self.points, self.checked):  # two points that are one run would double its rows
            key = run_key(checked, 0)
            if key in seen:
                raise GatherlabError(f"{source}: the grid points {_shown(seen[key])} and {_shown(pt)} are the same "
                                     f"run (drop one)")
            seen[key] = pt
        for p in self.partition:
            for checked in self.checked:
                if len(urllib.parse.quote(str(checked.get(p)), safe="")) > 120:
                    raise GatherlabError(f"{source}: partition field {p!r} has a value too long for a folder name")

    @classmethod
    def load(cls, path) -> "Sweep":
        path = Path(path)
        text = read_text(path, "sweep spec")  # the one reader: a regular file, within the size limit, UTF-8
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise GatherlabError(f"{path}: not TOML ({e})") from None
        except ValueError as e:  # an integer of more digits than Python converts
            raise GatherlabError(f"{path}: a number in the sweep spec is too large ({str(e)[:80]})") from None
        except RecursionError:
            raise GatherlabError(f"{path}: the sweep spec nests too deeply to read") from None
        return cls(data, str(path))

    def _points(self) -> list[dict]:
        keys = list(self.grid)
        zkeys = list(self.zip)
        zrows = list(zip(*(self.zip[k] for k in zkeys))) if zkeys else [()]
        out = []
        for combo in itertools.product(*(self.grid[k] for k in keys)):
            for zr in zrows:
                out.append({**self.fixed, **dict(zip(keys, combo)), **dict(zip(zkeys, zr))})
        return out

    @staticmethod
    def _check(point: dict, source: str) -> dict:
        """The point as a checked RunSpec's dict (its resolved fields), seed aside."""
        named_in_file(point.get("algorithm"), source)  # a plugin runs only with --trust
        try:
            checked = RunSpec(**point, seed=0).to_dict()
        except GatherlabError as e:
            raise GatherlabError(f"{source}: the run {_shown(point)} is refused: {e}") from None
        for f in sorted(INTS & set(checked)):
            v = checked[f]
            if isinstance(v, int) and not -INT64_MAX - 1 <= v <= INT64_MAX:
                raise GatherlabError(f"{source}: the run {_shown(point)} is refused: {f} is beyond the 64-bit "
                                     f"integers of the dataset's {f} column")
        return checked

    def runs(self):
        """``(key, checked spec, seed)`` for every run, in grid order, seed fastest."""
        for checked in self.checked:
            digest = spec_digest(checked)
            for seed in self.seeds:
                yield run_key(checked, seed, digest), checked, seed

    def __len__(self) -> int:
        return len(self.points) * len(self.seeds)


def _shown(point: dict) -> str:
    return ", ".join(f"{k} = {json.dumps(v, default=str)[:30]}" for k, v in point.items())[:200]


def spec_digest(checked: dict) -> str:
    """A hash of a run's whole checked spec, seed aside."""
    spec = {k: v for k, v in checked.items() if k != "seed"}
    return hashlib.sha256(json.dumps(spec, sort_keys=True, separators=(",", ":"), default=str).encode()).hexdigest()


def run_key(checked: dict, seed: int, digest: str | None = None) -> str:
    """The deterministic key of a run: a hash of its whole checked spec and its seed."""
    return hashlib.sha256(f"{digest or spec_digest(checked)}:{seed}".encode()).hexdigest()[:20]


def _column(name: str, value):
    if value is None:
        return None
    if name in INTS:
        return int(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None
    if name in FLOATS:
        return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else None
    if name in BOOLS:
        return bool(value)
    return value if isinstance(value, str) else json.dumps(value, separators=(",", ":"))


#: model fields a spec leaves out at their default (so that older specs read the same): a row names them
_ELIDED = {"timing": ("ssync", None), "async_model": ("lc-atomic", "async"), "reads": ("atomic", "async")}


def _defaults(row: dict) -> None:
    """The model fields a spec leaves out at their default, named in the row
    (a column over the ASYNC models then holds lc-atomic, not nothing)."""
    for f, (default, timing) in _ELIDED.items():
        if f in row and row[f] is None and (timing is None or row.get("timing") == timing):
            row[f] = default


def _row(key: str, checked: dict, seed: int) -> dict[str, Any]:
    row: dict[str, Any] = {f: _column(f, checked.get(f)) for f in FIELDS}
    _defaults(row)
    row.update({m: None for m in METRICS})
    row.update(key=key, seed=seed, version=__version__)
    return row


def _fill(row: dict, r) -> None:
    """A run's result into its row."""
    resolved = r.spec
    for f in FIELDS:
        if f in resolved:
            row[f] = _column(f, resolved[f])
    _defaults(row)
    row.update(outcome=str(r.outcome), gathered=bool(r.gathered), instants=int(r.instants),
               epochs=int(r.epochs), activations=int(r.activations), distance=float(r.distance),
               cases=",".join(r.cases), violations=len(r.violations),
               violated_claims=",".join(sorted({v["claim"] for v in r.violations})), engine=str(r.engine),
               spec=json.dumps(resolved, sort_keys=True))


def one_run(key: str, checked: dict, seed: int) -> dict:
    """One run (its checked spec and seed) as one row; a failure is a row with its error."""
    row = _row(key, checked, seed)
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        spec = RunSpec.from_dict({**checked, "seed": seed})
        r = run_spec(spec)
    except GatherlabError as e:
        row.update(outcome="error", error=str(e)[:500])
    except Exception as e:  # a bug, kept as a row: a sweep never dies of one run
        row.update(outcome="error", error=f"{type(e).__name__}: {e}"[:500])
    else:
        _fill(row, r)
    row["wall_seconds"] = time.perf_counter() - t0
    row["cpu_seconds"] = time.process_time() - c0
    return row


def batch_rows(runs: list) -> list[dict]:
    """Runs of one point, ``(key, checked spec, seed)`` each, on the batched
    engine (:func:`~gatherlab.experiments.batch.run_many`); each row's wall and
    CPU time is its share of the batch's. Where the point has no batched run,
    or the batch fails, every run is run alone (a failure is then its own row)."""
    checked = runs[0][1]
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        spec = RunSpec.from_dict({**checked, "seed": runs[0][2]})
        if batch_unavailable(spec) is not None or time_limits().run is not None:  # (a time limit is per run)
            return [one_run(*t) for t in runs]
        results = run_many(spec, [seed for _, _, seed in runs])
    except Exception:  # an error of one run: each run alone, each failure its own row
        return [one_run(*t) for t in runs]
    wall, cpu = (time.perf_counter() - t0) / len(runs), (time.process_time() - c0) / len(runs)
    rows = []
    for (key, _, seed), r in zip(runs, results):
        row = _row(key, checked, seed)
        _fill(row, r)
        row["wall_seconds"], row["cpu_seconds"] = wall, cpu
        rows.append(row)
    return rows


def run_task(task: list) -> list[dict]:
    """A worker's task: a list of ``(key, checked spec, seed)``; consecutive runs
    of one point go to the batched engine together."""
    rows: list[dict] = []
    for _, group in itertools.groupby(task, key=lambda t: id(t[1])):
        rows.extend(batch_rows(list(group)))
    return rows


def run_task_with(state: dict, task: list) -> list[dict]:
    """:func:`run_task` on a Dask worker, under this sweep's limits (``state``:
    :func:`~gatherlab.guard.worker_state` without the parent's pid, which is not
    the worker machine's)."""
    worker_init(state)
    return run_task(task)


def results_frame(results):
    """Run results (e.g. :func:`gatherlab.simulate_many`'s) as a pandas DataFrame
    with the sweep's Parquet columns and types, one row per run: the model's
    fields from each run's spec, its outcome and metrics (``key`` is the digest of
    its spec, as a sweep names a run; ``wall_seconds`` its own wall time)."""
    import pyarrow as pa
    rows = []
    for r in results:
        spec = dict(r.spec or {})
        seed = spec.pop("seed", r.seed)
        row = _row(run_key(spec, seed if isinstance(seed, int) else 0), spec, seed)
        _fill(row, r)
        row["wall_seconds"] = float(r.wall_seconds)
        rows.append(row)
    return pa.Table.from_pylist(rows, schema=_schema()).to_pandas()


def _schema():
    import pyarrow as pa
    cols = []
    for f in FIELDS + tuple(m for m in METRICS if m not in FIELDS):
        if f in INTS or f in ("instants", "epochs", "activations", "violations"):
            t = pa.int64()
        elif f in FLOATS or f in ("distance", "wall_seconds", "cpu_seconds"):
            t = pa.float64()
        elif f in BOOLS or f == "gathered":
            t = pa.bool_()
        else:
            t = pa.string()
        cols.append(pa.field(f, t))
    return pa.schema(cols)


class Store:
    """The dataset folder: ``OUT/data``, hive-partitioned by ``partition``."""

    def __init__(self, out, partition):
        self.root = Path(out) / "data"
        self.partition = list(partition)
        try:
            self.root.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise GatherlabError(f"--out: cannot write to folder {out}: {e.strerror or e}") from None
        self.schema = _schema()

    def keys(self) -> set:
        """The keys of every run on disk (files whose names start with "." are unfinished)."""
        import pyarrow.parquet as pq
        keys: set = set()
        for path in self.root.rglob("*.parquet"):
            if any(part.startswith(".") for part in path.relative_to(self.root).parts):
                continue
            try:
                keys.update(pq.read_table(path, columns=["key"]).column("key").to_pylist())
            except Exception as e:  # a file that is not Parquet is not ours: say so, lose nothing
                raise GatherlabError(f"{path}: not a Parquet file of this sweep ({type(e).__name__})") from None
        return keys

    def write(self, rows: list[dict]) -> None:
        """Write rows as one file per partition: a hidden name first, then renamed."""
        import pyarrow as pa
        import pyarrow.parquet as pq
        groups: dict = {}
        for row in rows:
            groups.setdefault(tuple(row.get(p) for p in self.partition), []).append(row)
        keep = [f for f in self.schema if f.name not in self.partition]
        schema = pa.schema(keep)
        for values, group in groups.items():
            folder = self.root.joinpath(*(f"{p}={urllib.parse.quote(str(v), safe='')}"
                                          for p, v in zip(self.partition, values)))
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                raise write_error(folder, "sweep's dataset folder", e) from None
            table = pa.Table.from_pylist([{f.name: r.get(f.name) for f in keep} for r in group], schema=schema)
            # a hidden name first, fsynced, then renamed: a reader never sees half a file
            try:
                with atomic(folder / f"part-{uuid.uuid4().hex}.parquet", "chunk of the sweep's rows") as tmp:
                    pq.write_table(table, tmp)
            except GatherlabError as e:
                raise GatherlabError(f"{e}; the rows written before are kept, and the same command again goes on "
                                     f"from there") from None


class Progress:
    """A live bar (tqdm) on a terminal; a line every few seconds in a log; nothing when quiet."""

    def __init__(self, total: int, done: int, quiet: bool, stream=None):
        self.stream = stream or sys.stderr
        self.total, self.done, self.failed, self.quiet = total, done, 0, quiet
        self.t0 = self.last = time.monotonic()
        self.new = 0
        self.bar = None
        if not quiet and getattr(self.stream, "isatty", lambda: False)():
            from tqdm import tqdm
            self.bar = tqdm(total=total, initial=done, unit="run", file=self.stream, dynamic_ncols=True)

    def update(self, rows: list[dict]) -> None:
        self.done += len(rows)
        self.new += len(rows)
        self.failed += sum(r["outcome"] == "error" for r in rows)
        if self.bar is not None:
            self.bar.update(len(rows))
            self.bar.set_postfix(failures=self.failed, refresh=False)
        elif not self.quiet and time.monotonic() - self.last >= 5:
            self.line()

    def line(self) -> None:
        self.last = now = time.monotonic()
        rate = self.new / max(now - self.t0, 1e-9)
        left = self.total - self.done
        eta = f"{left / rate:.0f} s" if rate > 0 else "?"
        print(f"sweep: {self.done:,} / {self.total:,} runs, {rate:,.0f} runs/s, ETA {eta}, "
              f"{self.failed} failures", file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _executor(kind: str, workers: int, address: str | None):
    """The pool runs go to (options checked by :func:`sweep`); None: in this process."""
    if kind == "process":
        if workers == 1:
            return None
        import concurrent.futures as cf
        import multiprocessing as mp
        # a fork server that has imported gatherlab once: workers start without importing it again
        ctx = mp.get_context("forkserver")
        ctx.set_forkserver_preload(["gatherlab.experiments.sweep"])
        # the workers get this process's limits, stop quietly on a signal and end when it dies
        return cf.ProcessPoolExecutor(workers, mp_context=ctx, initializer=worker_init, initargs=(worker_state(),))
    try:
        from distributed import Client
    except ImportError:
        raise GatherlabError("--executor dask needs dask.distributed (pip install 'gatherlab[cluster]')") from None
    try:
        return Client(address, timeout=10)
    except (OSError, TimeoutError) as e:
        raise GatherlabError(f"--address {address}: no Dask scheduler answers ({e})") from None


def sweep(spec: Sweep, out, *, executor: str = "process", jobs: int | None = None, address: str | None = None,
          quiet: bool = False, stream=None, on_chunk: Callable[[int], None] | None = None,
          chunk_rows: int | None = None) -> dict:
    """Run every run of ``spec`` whose key is not in ``out`` yet; a summary dict."""
    if executor not in ("process", "dask"):
        raise GatherlabError(f"--executor is process or dask, got {executor!r}")
    if executor == "dask" and not address:
        raise GatherlabError("--executor dask needs --address tcp://HOST:PORT (a Dask scheduler)")
    if executor == "process" and address is not None:
        raise GatherlabError("--address is for --executor dask")
    if jobs is not None and not 1 <= jobs <= 256:
        raise GatherlabError(f"--jobs must be from 1 to 256, got {jobs}")
    store = Store(out, spec.partition)
    with folder_lock(out, "sweep"):  # one sweep at a time fills a folder
        _remember(Path(out) / "sweep.json", spec)
        return _sweep(spec, out, store, executor, jobs, address, quiet, stream, on_chunk, chunk_rows)


def _sweep(spec, out, store, executor, jobs, address, quiet, stream, on_chunk, chunk_rows) -> dict:
    have = store.keys()
    todo = [t for t in spec.runs() if t[0] not in have]
    progress = Progress(len(spec), len(spec) - len(todo), quiet, stream)
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    workers = 1 if executor == "dask" else (jobs or cores)
    size = max(1, min(TASK_RUNS, chunk_rows or TASK_RUNS, math.ceil(len(todo) / (8 * workers)) if todo else 1))
    tasks = [todo[i:i + size] for i in range(0, len(todo), size)]
    pending: list[dict] = []
    last = time.monotonic()
    written = 0

    def take(rows):
        nonlocal last, written
        pending.extend(rows)
        progress.update(rows)
        if len(pending) >= (chunk_rows or CHUNK_ROWS) or time.monotonic() - last >= CHUNK_SECONDS:
            store.write(pending)
            written += len(pending)
            pending.clear()
            last = time.monotonic()
            if on_chunk:
                on_chunk(written)

    t0, c0 = time.monotonic(), time.process_time()
    stopped = False
    ex = _executor(executor, workers, address) if tasks else None
    try:
        try:
            if ex is None:
                for task in tasks:
                    take(run_task(task))
            elif executor == "dask":
                from distributed import as_completed
                state = {**worker_state(), "parent": None}
                futures = [ex.submit(run_task_with, state, task, pure=False) for task in tasks]
                for fut in as_completed(futures):
                    take(fut.result())
            else:
                import concurrent.futures as cf
                futures = {ex.submit(run_task, task) for task in tasks}
                for fut in cf.as_completed(futures):
                    take(fut.result())
        except (KeyboardInterrupt, GatherlabError, Terminated):
            stopped = True
            raise
        except Exception as e:  # a worker died (killed, out of memory) or the cluster went away
            raise GatherlabError(f"the sweep stopped: {type(e).__name__}: {str(e)[:200]}; the runs done are on "
                                 f"disk, and the same command again goes on from there") from None
        finally:
            if pending:  # nothing a worker returned is lost
                store.write(pending)
                written += len(pending)
                pending.clear()
    finally:
        progress.close()
        if ex is not None:
            if executor == "dask":
                ex.close()
            else:  # (interrupted, the runs in flight are given up at once: their rows were not taken)
                stop_pool(ex, stopped)
    wall = time.monotonic() - t0
    if not quiet and progress.bar is None and todo:
        progress.line()
    return {"runs": len(spec), "skipped": len(spec) - len(todo), "ran": len(todo), "failures": progress.failed,
            "wall_seconds": round(wall, 2), "runs_per_second": round(len(todo) / wall, 1) if wall > 0 else math.inf,
            "parent_cpu_seconds": round(time.process_time() - c0, 2), "out": str(Path(out) / "data")}


def _remember(path: Path, spec: Sweep) -> None:
    """``sweep.json``: every grid point ever run into this folder (a changed spec
    adds its own), the seeds and the partition of the latest. It is replaced
    atomically: a failed write keeps the old record whole."""
    points: list = []
    if path.exists():
        old = plain(read_json(path, "sweep record"))
        points = old.get("points", []) if isinstance(old, dict) and isinstance(old.get("points"), list) else []
    for p in spec.points:
        if p not in points:
            points.append(p)
    write_text(path, json.dumps({"points": points, "seeds": spec.seeds, "partition": spec.partition},
                                indent=1, default=str) + "\n", "sweep record")


def read(out):
    """The dataset of a sweep as a pandas DataFrame (its Parquet files only: other
    files in the folder, and unfinished hidden ones, are not read)."""
    import pyarrow.dataset as ds
    root = Path(out) / "data"
    if not root.is_dir():
        raise GatherlabError(f"{out}: no sweep dataset here (no data folder)")
    files = sorted(str(p) for p in root.rglob("*.parquet")
                   if not any(part.startswith(".") for part in p.relative_to(root).parts))
    try:
        return ds.dataset(files, format="parquet", partitioning="hive", partition_base_dir=str(root)) \
            .to_table().to_pandas()
    except Exception as e:  # a file that is not one of the sweep's
        raise GatherlabError(f"{out}: the dataset cannot be read ({type(e).__name__}: {str(e)[:200]})") from None
