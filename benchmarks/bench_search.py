"""Exact-kernel and hunt throughput: this tree against an earlier revision, side by side.

    .venv/bin/python benchmarks/bench_search.py [--base REV] [--repeats 3] [--only TEXT]

Measured, each in a fresh process, alternating base and current so that both
see the same load (medians of the repeats, wall and CPU time):

* exact instants per second at n = 51 and n = 101 (the faithful engine, random
  scheduler, σ stops), whose smallest-enclosing-circle and hull predicates the
  float filters of the exact kernel decide;
* the random hunt's episodes and instants per second (n = 3-9, 120 episodes,
  the base revision's only search and this one's ``search="random"``), on one
  process and, for this tree, with ``jobs=2``;
* the systematic search of n = 3 (its default box and depth): states per second
  on one process and with ``jobs=2``, both revisions;
* this tree's exhaustive search of the event model (``--timing async --search
  exhaustive``): states per second of ASYNC lc-atomic (n = 3, the starts of
  [-1, 1]², rigid moves) and of the split model (viglietta-2, n = 2, non-rigid
  moves cut at {σ, 1/2, whole}), 3,000 states each, on one process, with
  ``jobs=2`` and on a local Dask cluster of 2 workers (its workers' CPU is not
  in the CPU column), with the store's counted bytes per state and the
  process's measured peak-memory growth per state.

Writes ``benchmarks/search.json`` and prints the markdown table recorded in
``benchmarks/RESULTS.md``.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PROBE_CODE = r'''
import json, sys, time, warnings, inspect
warnings.simplefilter("ignore")
import gatherlab
from gatherlab.search import Hunt
kind, *args = json.loads(sys.argv[1])
def clock():
    return time.perf_counter(), time.process_time()
def children():
    t = __import__("os").times()
    return t.children_user + t.children_system
if kind == "exact":
    n, instants = args
    gatherlab.simulate(n=5, seed=0, arithmetic="exact", max_instants=2)  # warm up
    w, c = clock()
    r = gatherlab.simulate(n=n, seed=1, arithmetic="exact", scheduler="random", movement="sigma", sigma="1/20",
                           engine="faithful", max_instants=instants, max_bits=100_000)
    w1, c1 = clock()
    print(json.dumps({"wall": w1 - w, "cpu": c1 - c, "value": r.instants / (w1 - w), "count": r.instants}))
elif kind == "hunt":
    jobs, episodes = args
    kw = {}
    params = inspect.signature(Hunt).parameters
    if "search" in params:
        kw = {"search": "random", "jobs": jobs}
    w, c, ch = *clock(), children()
    h = Hunt("dieudonne-petit", "3-9", seed=5, episodes=episodes, budget=3600, **kw)
    rep = h.run()
    w1, c1, ch1 = *clock(), children()
    eps = sum(s["episodes"] for s in rep["by_n"].values())
    inst = sum(s["instants"] for s in rep["by_n"].values())
    print(json.dumps({"wall": w1 - w, "cpu": c1 - c + ch1 - ch, "value": eps / (w1 - w),
                      "instants_per_s": inst / (w1 - w), "count": eps}))
elif kind == "systematic":
    jobs, = args
    w, c, ch = *clock(), children()
    h = Hunt("dieudonne-petit", "3", seed=5, episodes=1, budget=3600, search="systematic", jobs=jobs)
    rep = h.run()
    w1, c1, ch1 = *clock(), children()
    states = sum(v["states"] for v in rep["systematic"])
    print(json.dumps({"wall": w1 - w, "cpu": c1 - c + ch1 - ch, "value": states / (w1 - w), "count": states}))
elif kind == "exhaustive":
    import resource
    from gatherlab.search.exhaustive import Exhaustive, run_exhaustive
    how, alg, n, model, movement, states = args
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    cluster, kw = None, {"jobs": how if isinstance(how, int) else 1}
    if how == "dask":
        import distributed
        cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                           dashboard_address=None)
        kw = {"executor": "dask", "address": cluster.scheduler_address}
    w, c, ch = *clock(), children()
    rep = run_exhaustive([Exhaustive(alg, n, async_model=model, movement=movement, box=1, max_states=states)], **kw)
    w1, c1, ch1 = *clock(), children()
    if cluster is not None:
        cluster.close()
    v = rep["volume"][0]
    rss = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0) * 1024
    print(json.dumps({"wall": w1 - w, "cpu": c1 - c + ch1 - ch, "value": v["states"] / (w1 - w),
                      "count": v["states"], "bytes_per_state": v["memory_bytes"] / v["states"],
                      "rss_per_state": rss / v["states"]}))
'''

PROBES = [  # (label, spec, both revisions?)
    ("exact instants / s, n = 51 (faithful)", ("exact", 51, 20), True),
    ("exact instants / s, n = 101 (faithful)", ("exact", 101, 8), True),
    ("hunt episodes / s, n = 3-9, 1 process", ("hunt", 1, 120), True),
    ("hunt episodes / s, n = 3-9, jobs = 2", ("hunt", 2, 120), False),
    ("systematic states / s, n = 3, 1 process", ("systematic", 1), True),
    ("systematic states / s, n = 3, jobs = 2", ("systematic", 2), True),
] + [(f"exhaustive ASYNC {what} states / s, n = {n} {movement}, {where}",
       ("exhaustive", how, alg, n, model, movement, 3000), False)
      for what, alg, n, model, movement in (("lc-atomic", "dieudonne-petit", 3, "lc-atomic", "rigid"),
                                            ("split", "viglietta-2", 2, "full", "non-rigid"))
      for how, where in ((1, "1 process"), (2, "jobs = 2"), ("dask", "Dask 2 workers"))]


def probe(src: Path, spec) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = subprocess.run([sys.executable, "-c", PROBE_CODE, json.dumps(spec)], env=env, capture_output=True,
                         text=True, check=True, cwd=src)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", default="31d42bd", help="the earlier revision (default: before issue 9's search)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "search.json"))
    ap.add_argument("--only", default="", help="measure only the probes whose label contains this text")
    a = ap.parse_args()
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base), a.base], check=True,
                       capture_output=True)
        try:
            res = {}
            for label, spec, both in PROBES:
                if a.only not in label:
                    continue
                runs: dict = {"base": [], "current": []}
                for _ in range(a.repeats):
                    if both:
                        runs["base"].append(probe(base, spec))
                    runs["current"].append(probe(ROOT, spec))
                res[label] = {k: v for k, v in runs.items() if v}
                print(label, {k: round(statistics.median(r["value"] for r in v), 1) for k, v in res[label].items()},
                      file=sys.stderr, flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)], check=True)
    out = {"base": a.base, "repeats": a.repeats, "load_before": load0, "load_after": os.getloadavg(),
           "date": time.strftime("%Y-%m-%d %H:%M"), "results": res}
    Path(a.out).write_text(json.dumps(out, indent=1) + "\n")
    print(report(out))


def _med(runs, key):
    return statistics.median(r[key] for r in runs)


def report(out) -> str:
    lines = [f"base {out['base']}, {out['repeats']} repeats (medians), load average "
             f"{out['load_before'][0]:.2f} before, {out['load_after'][0]:.2f} after", "",
             "| measure | base | current | current / base | wall s (base, current) | CPU s (base, current) "
             "| bytes / state (counted, measured) |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for label, runs in out["results"].items():
        cur = runs["current"]
        b = runs.get("base")
        bv = f"{_med(b, 'value'):.1f}" if b else "—"
        ratio = f"{_med(cur, 'value') / _med(b, 'value'):.2f}" if b else "—"
        walls = (f"{_med(b, 'wall'):.2f}, " if b else "—, ") + f"{_med(cur, 'wall'):.2f}"
        cpus = (f"{_med(b, 'cpu'):.2f}, " if b else "—, ") + f"{_med(cur, 'cpu'):.2f}"
        mem = (f"{_med(cur, 'bytes_per_state'):.0f}, {_med(cur, 'rss_per_state'):.0f}"
               if "bytes_per_state" in cur[0] else "—")
        lines.append(f"| {label} | {bv} | {_med(cur, 'value'):.1f} | {ratio} | {walls} | {cpus} | {mem} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
