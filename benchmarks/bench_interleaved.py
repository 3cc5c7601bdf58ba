"""Small runs per CPU second, the current tree against an earlier revision,
interleaved finely: for a machine whose speed drifts from second to second.

    .venv/bin/python benchmarks/bench_interleaved.py [--base 5c39616] [--rounds 40] [--slice 0.25]

``bench_compare.py`` runs each measurement in a fresh process, a few seconds
each; on a shared machine whose speed changes by ±30 % within a minute, its
repeats disagree more than the revisions do. Here one worker process per
revision stays up (warmed up first), and the driver asks them in turn, A B B A
A B ..., for ``--rounds`` slices of ``--slice`` CPU seconds each of the same
work: ``gatherlab.simulate(n=11, scheduler="random", p=0.5, movement=M)`` with
consecutive seeds (the seeds continue from slice to slice, so both revisions
run the same executions). Each slice's rate is runs per CPU second; the
report gives both revisions' medians, the median of the ratios of neighbouring
slices (current ÷ base) and its spread, and the load average. Writes
``benchmarks/interleaved.json``.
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

WORKER = r'''
import json, sys, time, warnings
warnings.simplefilter("ignore")
import gatherlab
movement = sys.argv[1]
seed = 0
for _ in range(50):  # warm up: imports, caches
    gatherlab.simulate(n=11, seed=seed, scheduler="random", p=0.5, movement=movement)
    seed += 1
print("ready", flush=True)
for line in sys.stdin:
    budget = float(line)
    count, c0 = 0, time.process_time()
    while time.process_time() - c0 < budget:
        gatherlab.simulate(n=11, seed=seed, scheduler="random", p=0.5, movement=movement)
        seed += 1
        count += 1
    print(json.dumps({"runs": count, "cpu": time.process_time() - c0}), flush=True)
'''


def worker(src: Path, movement: str) -> subprocess.Popen:
    p = subprocess.Popen([sys.executable, "-c", WORKER, movement], cwd=src, text=True, stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, env={**os.environ, "PYTHONPATH": str(src)})
    assert p.stdout is not None and p.stdout.readline().strip() == "ready"
    return p


def ask(p: subprocess.Popen, seconds: float) -> float:
    assert p.stdin is not None and p.stdout is not None
    p.stdin.write(f"{seconds}\n")
    p.stdin.flush()
    d = json.loads(p.stdout.readline())
    return d["runs"] / d["cpu"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", default="5c39616")
    ap.add_argument("--rounds", type=int, default=40)
    ap.add_argument("--slice", type=float, default=0.25, help="CPU seconds of each slice")
    ap.add_argument("--movement", action="append", default=None, help="rigid, random (repeatable)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "interleaved.json"))
    args = ap.parse_args()
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    report = {"base": args.base, "current": head, "date": time.strftime("%Y-%m-%d %H:%M"), "rounds": args.rounds,
              "slice": args.slice, "load_before": os.getloadavg(), "rows": {}}
    with worktree(args.base) as base:
        assert base is not None
        for movement in args.movement or ["rigid", "random"]:
            a, b = worker(base, movement), worker(ROOT, movement)
            rates: dict[str, list] = {"base": [], "current": []}
            for i in range(args.rounds):  # A B B A ...: neither always goes first
                order = [("base", a), ("current", b)] if i % 2 == 0 else [("current", b), ("base", a)]
                for name, p in order:
                    rates[name].append(ask(p, args.slice))
            for p in (a, b):
                assert p.stdin is not None
                p.stdin.close()
                p.wait()
            ratios = [c / x for x, c in zip(rates["base"], rates["current"])]
            q = statistics.quantiles(ratios, n=4)
            report["rows"][movement] = {"base": rates["base"], "current": rates["current"],
                                        "median_base": statistics.median(rates["base"]),
                                        "median_current": statistics.median(rates["current"]),
                                        "median_ratio": statistics.median(ratios), "ratio_quartiles": [q[0], q[2]]}
    report["load_after"] = os.getloadavg()
    Path(args.out).write_text(json.dumps(report, indent=1) + "\n")
    print(f"Base {args.base} against {head}, {report['date']}; {args.rounds} interleaved slices of {args.slice} CPU s "
          f"per revision; load average {tuple(round(x, 2) for x in report['load_before'])} before, "
          f"{tuple(round(x, 2) for x in report['load_after'])} after.\n")
    print("| runs of simulate(n=11, scheduler=\"random\", p=0.5, movement=M) | base: runs / CPU s | current: runs / CPU s "
          "| current ÷ base (median of neighbouring slices) | quartiles of the ratio |")
    print("| --- | ---: | ---: | ---: | --- |")
    for movement, r in report["rows"].items():
        print(f"| movement={movement} | {r['median_base']:.0f} | {r['median_current']:.0f} | {r['median_ratio']:.2f} "
              f"| {r['ratio_quartiles'][0]:.2f}–{r['ratio_quartiles'][1]:.2f} |")


if __name__ == "__main__":
    main()
