"""Runs per second of small runs, side by side: single runs (``gatherlab.simulate``
in a loop), batched runs (``gatherlab.simulate_many``, one core), a sweep on one
worker process and on two (batched, as ``gatherlab sweep`` runs them), the same
sweeps with every run alone (``engine = "fast"``: the sweep before the batched
engine), and (``--big``) the issue's sweep of 100,000 runs, batched, on one worker
and on two.

    .venv/bin/python benchmarks/bench_sweep.py [--repeats 5] [--runs 2000] [--big]

The work: Dieudonné–Petit, n = 11, a uniform start in the unit disk, the random
SSYNC scheduler with p = 1/2, rigid moves, float arithmetic, seeds 0, 1, ...
Each measurement runs in a fresh process; the contenders alternate within each
repeat; medians of the repeats. Wall time is the sweep's own (from the first
spec check to the last file renamed); CPU time is the process's, and for a
pool the workers' CPU time in their runs besides (the rows' ``cpu_seconds``:
the workers are a fork server's, not the process's children). Writes ``benchmarks/sweep.json`` and prints the
table recorded in ``benchmarks/RESULTS.md``.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

PROBE = r'''
import json, os, sys, time, warnings
warnings.simplefilter("ignore")
kind, runs, out = json.loads(sys.argv[1])
opts = dict(algorithm="dieudonne-petit", n=11, scheduler="random", p=0.5, movement="rigid")
import gatherlab
from gatherlab.experiments.sweep import Sweep, read, sweep
t = os.times()
t0, c0 = time.perf_counter(), t.user + t.system
if kind == "single":
    for seed in range(runs):
        gatherlab.simulate(seed=seed, **opts)
elif kind == "batched":
    gatherlab.simulate_many(range(runs), **opts)
else:
    spec = Sweep({"seeds": runs, "fixed": {**opts, **({"engine": "fast"} if kind.endswith("alone") else {})}})
    sweep(spec, out, jobs=int(kind.split("-")[1]), quiet=True)
wall = time.perf_counter() - t0
t = os.times()
cpu = t.user + t.system - c0
if kind.startswith("sweep-2"):  # the workers' CPU in their runs (a fork server's, not children's)
    cpu += float(read(out).cpu_seconds.sum())
print(json.dumps({"wall": wall, "cpu": cpu}))
'''


def measure(kind: str, runs: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([sys.executable, "-c", PROBE, json.dumps([kind, runs, tmp])], cwd=ROOT,
                             capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--runs", type=int, default=2000)
    ap.add_argument("--big", action="store_true", help="also the sweep of 100,000 runs on every core, once")
    args = ap.parse_args()
    kinds = ["single", "batched", "sweep-1", "sweep-2", "sweep-1-alone", "sweep-2-alone"]
    got: dict = {k: [] for k in kinds}
    for _ in range(args.repeats):
        for k in kinds:
            got[k].append(measure(k, args.runs))
    rows = []
    for k in kinds:
        wall = statistics.median(m["wall"] for m in got[k])
        cpu = statistics.median(m["cpu"] for m in got[k])
        rows.append({"kind": k, "runs": args.runs, "wall": wall, "cpu": cpu, "runs_per_s": args.runs / wall,
                     "runs_per_cpu_s": args.runs / cpu})
    big = []
    if args.big:
        for _ in range(args.repeats):
            big.append({k: measure(k, 100_000) for k in ("sweep-1", "sweep-2")})
        big = [{"runs": 100_000, "jobs": int(k[-1]), "wall": statistics.median(m[k]["wall"] for m in big),
                "cpu": statistics.median(m[k]["cpu"] for m in big)} for k in ("sweep-1", "sweep-2")]
        for b in big:
            b["runs_per_s"] = b["runs"] / b["wall"]
    per = {r["kind"]: r["runs_per_s"] for r in rows}
    rep = {"repeats": args.repeats, "rows": rows, "big": big,
           "scaling_2_over_1": per["sweep-2"] / per["sweep-1"],
           "scaling_2_over_1_alone": per["sweep-2-alone"] / per["sweep-1-alone"],
           "scaling_2_over_1_big": big[1]["runs_per_s"] / big[0]["runs_per_s"] if big else None}
    (ROOT / "benchmarks" / "sweep.json").write_text(json.dumps(rep, indent=1) + "\n")
    names = {"single": "single runs (`simulate` in a loop)", "batched": "batched runs (`simulate_many`)",
             "sweep-1": "sweep, 1 worker (batched)", "sweep-2": "sweep, 2 workers (batched)",
             "sweep-1-alone": "sweep, 1 worker, every run alone", "sweep-2-alone": "sweep, 2 workers, every run alone"}
    print("| runs of n = 11 | runs | wall s (median) | CPU s (median) | runs/s (wall) | runs per CPU s |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for r in rows:
        print(f"| {names[r['kind']]} | {r['runs']:,} | {r['wall']:.2f} | {r['cpu']:.2f} | {r['runs_per_s']:,.0f} | "
              f"{r['runs_per_cpu_s']:,.0f} |")
    print(f"\nsweep scaling, 2 workers over 1: batched {rep['scaling_2_over_1']:.2f}×, "
          f"every run alone {rep['scaling_2_over_1_alone']:.2f}×")
    for b in big:
        print(f"\n100,000 runs (batched) on {b['jobs']} worker(s): {b['wall']:.1f} s wall, {b['cpu']:.1f} s CPU, "
              f"{b['runs_per_s']:,.0f} runs/s")
    if big:
        print(f"\nsweep scaling on 100,000 runs, 2 workers over 1: {rep['scaling_2_over_1_big']:.2f}×")


if __name__ == "__main__":
    main()
