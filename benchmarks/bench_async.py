"""ASYNC events per second, on the faithful events and on the array events (the
algorithm's vectorized path), beside SSYNC instants on the same starts; and SSYNC
re-measured side by side against the revision before ASYNC (``--base``), so that
adding ASYNC is seen to leave SSYNC's speed as it was.

    .venv/bin/python benchmarks/bench_async.py [--repeats 3] [--base REV]

Each measurement in a fresh process, alternating the contenders, medians of the
repeats, wall and CPU time. The work: Dieudonné–Petit from a uniform start in the
unit disk, float arithmetic, random frames, non-rigid moves (σ = 0.05), for a
fixed budget: ASYNC with the random event scheduler (``timing="async"``), and
SSYNC with the random scheduler on the faithful and the fast engines. The base
revision is checked out in a temporary git worktree and run with the same probe.

Writes ``benchmarks/async.json`` and prints the markdown table recorded in
``benchmarks/RESULTS.md``.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _worktree import worktree  # (benchmarks/, the script's own folder)

ROOT = Path(__file__).resolve().parents[1]
BASE = "b60687b^"  # the revision before ASYNC

PROBE = r'''
import json, sys, time, warnings
warnings.simplefilter("ignore")
import gatherlab
n, budget, kind = json.loads(sys.argv[1])
kw = dict(n=n, seed=1, algorithm="dieudonne-petit", max_instants=budget)
if kind.startswith("async"):
    kw.update(timing="async", engine=kind.split("-")[1])
else:
    kw.update(engine=kind)
gatherlab.simulate(n=5, seed=0, max_instants=2, **({"timing": "async"} if kind.startswith("async") else {}))
w, c = time.perf_counter(), time.process_time()
r = gatherlab.simulate(**kw)
w1, c1 = time.perf_counter(), time.process_time()
print(json.dumps({"wall": w1 - w, "cpu": c1 - c, "count": r.instants, "value": r.instants / (w1 - w),
                  "outcome": str(r.outcome)}))
'''

PROBES = [  # (label, n, budget, kind, on the base revision too)
    ("ASYNC events / s, n = 100, faithful", 100, 2000, "async-faithful", False),
    ("ASYNC events / s, n = 100, fast", 100, 2000, "async-fast", False),
    ("SSYNC instants / s, n = 100, faithful", 100, 200, "faithful", True),
    ("SSYNC instants / s, n = 100, fast", 100, 200, "fast", True),
    ("ASYNC events / s, n = 10,000, faithful", 10_000, 20, "async-faithful", False),
    ("ASYNC events / s, n = 10,000, fast", 10_000, 2000, "async-fast", False),
    ("SSYNC instants / s, n = 10,000, fast", 10_000, 20, "fast", True),
]


def probe(spec, tree: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run([sys.executable, "-c", PROBE, json.dumps(spec)], env=env, capture_output=True, text=True,
                         check=True, cwd=tree)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--base", default=BASE, help="the revision SSYNC is compared with (default: before ASYNC)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "async.json"))
    a = ap.parse_args()
    base_rev = subprocess.run(["git", "rev-parse", "--short", a.base], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
    load0 = os.getloadavg()
    runs: dict = {}
    with worktree(base_rev) as base:
        assert base is not None
        for _ in range(a.repeats):
            for label, n, budget, kind, on_base in PROBES:
                runs.setdefault(label, []).append(probe([n, budget, kind], ROOT))
                if on_base:
                    runs.setdefault(f"{label}, base {base_rev}", []).append(probe([n, budget, kind], base))
    out = {"repeats": a.repeats, "base": base_rev, "load_before": load0, "load_after": os.getloadavg(),
           "date": time.strftime("%Y-%m-%d %H:%M"), "runs": runs}
    Path(a.out).write_text(json.dumps(out, indent=1) + "\n")
    print(report(out))


def report(out) -> str:
    med = lambda rs, k: statistics.median(r[k] for r in rs)  # noqa: E731
    lines = [f"{out['repeats']} repeats (medians), load average {out['load_before'][0]:.2f} before, "
             f"{out['load_after'][0]:.2f} after", "",
             "| measure | per second | counted | wall s | CPU s |", "| --- | ---: | ---: | ---: | ---: |"]
    for label, rs in out["runs"].items():
        lines.append(f"| {label} | {med(rs, 'value'):,.1f} | {med(rs, 'count'):,.0f} | {med(rs, 'wall'):.3f} | "
                     f"{med(rs, 'cpu'):.3f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
