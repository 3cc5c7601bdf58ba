"""Runs per second of n = 11 on one core, for every algorithm with a batched path:
the batched engine (``gatherlab.simulate_many``) beside single runs
(``gatherlab.simulate`` in a loop) on the algorithm's vectorized path (the fast
engine) and on its per-robot rules (the faithful engine), side by side in one run.

    .venv/bin/python benchmarks/bench_batched.py [--repeats 3] [--runs 20000] [--single 2000] [--faithful 300]
                                                 [--base REV]

``--base REV`` measures the batched engine of an earlier revision too (checked
out into a temporary git worktree), in the same repeats, alternating.

The work: n = 11, a uniform start in the unit disk (for ``gather-line``, robots on
a line: ``init="collinear"``), the random SSYNC scheduler
(p = 1/2), rigid moves, float arithmetic, at most 2,000 instants, seeds 0, 1, ...
Each measurement runs in a fresh process, after its imports; the contenders
alternate within each repeat; medians of the repeats, wall time and the
process's CPU time. The count of runs the batched engine handed back to the
single engine is reported beside (they are in the time). Writes
``benchmarks/batched.json`` and prints the table recorded in
``benchmarks/RESULTS.md``.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

from _worktree import worktree  # (benchmarks/, the script's own folder)

ROOT = Path(__file__).resolve().parents[1]
ALGORITHMS = ("dieudonne-petit", "dieudonne-petit-repaired", "gather-r2", "gather-line", "centre-of-gravity",
              "weighted-centre-of-gravity", "centroid", "sec-centre", "weber")

#: the batched engine; single runs on the vectorized path; single runs on the per-robot rules
KINDS = ("batched", "single", "faithful")

PROBE = r'''
import json, os, sys, time, warnings
warnings.simplefilter("ignore")
kind, alg, runs = json.loads(sys.argv[1])
opts = dict(algorithm=alg, n=11, scheduler="random", p=0.5, movement="rigid",
            init="collinear" if alg == "gather-line" else "disk")
import gatherlab
from gatherlab.algorithms.base import get_algorithm
assert os.path.dirname(os.path.dirname(os.path.abspath(gatherlab.__file__))) == os.getcwd(), gatherlab.__file__
if kind == "batched" and getattr(get_algorithm(alg), "batched", None) is None:
    print(json.dumps(None))  # (an earlier revision without this algorithm's batched path)
    sys.exit()
t = os.times()
t0, c0 = time.perf_counter(), t.user + t.system
if kind in ("single", "faithful"):
    engine = "fast" if kind == "single" else "faithful"
    for seed in range(runs):
        gatherlab.simulate(seed=seed, engine=engine, **opts)
    back = None
else:
    back = sum(r.engine != "batched" for r in gatherlab.simulate_many(range(runs), **opts))
wall = time.perf_counter() - t0
t = os.times()
print(json.dumps({"wall": wall, "cpu": t.user + t.system - c0, "handed_back": back}))
'''


def measure(kind: str, alg: str, runs: int, tree: Path = ROOT) -> dict:
    """One measurement in a fresh process, importing gatherlab from ``tree``."""
    out = subprocess.run([sys.executable, "-c", PROBE, json.dumps([kind, alg, runs])], cwd=tree,
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--runs", type=int, default=20000, help="batched runs per measurement")
    ap.add_argument("--single", type=int, default=2000, help="single runs per measurement (the fast engine)")
    ap.add_argument("--faithful", type=int, default=300, help="single runs per measurement (the faithful engine)")
    ap.add_argument("--base", help="an earlier revision whose batched engine is measured beside")
    args = ap.parse_args()
    count = {"batched": args.runs, "single": args.single, "faithful": args.faithful, "base": args.runs}
    kinds = (("base",) if args.base else ()) + KINDS
    got: dict = {(a, k): [] for a in ALGORITHMS for k in kinds}
    with worktree(args.base) as base:
        for _ in range(args.repeats):
            for alg in ALGORITHMS:
                for kind in kinds:
                    got[(alg, kind)].append(measure("batched" if kind == "base" else kind, alg, count[kind],
                                                    base if kind == "base" and base is not None else ROOT))
    label = {"base": f"batched at {args.base}", "batched": "batched", "single": "single, vectorized path",
             "faithful": "single, per-robot rules"}
    rows = []
    print("| algorithm | engine | runs | wall s (median) | CPU s (median) | runs/s (wall) | runs per CPU s "
          "| handed back |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for alg in ALGORITHMS:
        for kind in kinds:
            ms = got[(alg, kind)]
            runs = count[kind]
            if None in ms:
                print(f"| `{alg}` | {label[kind]} | — | — | — | — | — | no batched path |")
                continue
            wall, cpu = statistics.median(m["wall"] for m in ms), statistics.median(m["cpu"] for m in ms)
            back = ms[0]["handed_back"]
            rows.append({"algorithm": alg, "engine": label[kind], "runs": runs, "wall": wall, "cpu": cpu,
                         "handed_back": back, "repeats": ms})
            print(f"| `{alg}` | {label[kind]} | {runs:,} | {wall:.2f} | {cpu:.2f} | {runs / wall:,.0f} | {runs / cpu:,.0f} "
                  f"| {'—' if back is None else back} |", flush=True)
    (ROOT / "benchmarks" / "batched.json").write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
