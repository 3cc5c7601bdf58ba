"""gatherlab engine benchmarks, measured side by side in one process.

    .venv/bin/python benchmarks/bench_engine.py [--quick] [--out benchmarks/results.json]

Prints a markdown report (the one recorded in benchmarks/RESULTS.md) and writes
the raw figures as JSON. Times are medians of repeated runs; every comparison in
one table is measured in the same run.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np

import gatherlab
from gatherlab.algorithms import get_algorithm
from gatherlab.engine import Simulation
from gatherlab.experiments.generators import disk_grid
from gatherlab.model.frames import FrameSource
from gatherlab.geometry.kernel import FloatKernel
from gatherlab.model.configuration import Configuration
from gatherlab.policies.movement import make_stop_policy as Movement
from gatherlab.policies.schedulers import Fsync

warnings.simplefilter("ignore")


CPU: dict = {}  # CPU seconds of the last median_time, by label


def median_time(f, repeats, label=None):
    """Median wall time of ``repeats`` calls; the median CPU time is kept in CPU[label]."""
    times, cpu = [], []
    for _ in range(repeats):
        t, c = time.perf_counter(), time.process_time()
        f()
        times.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    if label:
        CPU[label] = statistics.median(cpu)
    return statistics.median(times)


def one_instant(n, engine, repeats, seed=0):
    """Median time of one instant with every robot active, uniform disk start,
    and numpy's distinct-rows time on the same array."""
    rng = np.random.default_rng(seed)
    P = disk_grid(rng, n) / 1024
    k = FloatKernel(1e-9)
    start = P if engine == "fast" else Configuration(tuple(map(tuple, P.tolist())))
    sim = Simulation(start, algorithm=get_algorithm("dieudonne-petit"), scheduler=Fsync(n),
                     movement=Movement("rigid", None, n, k, 0), frames=FrameSource("random", k, 12345),
                     kernel=k, engine=engine)
    state = sim.backend.start(start)
    active = np.arange(n)
    step = median_time(lambda: sim.backend.step(state, 0, active), repeats, label=(n, engine))
    uniq = median_time(lambda: np.unique(P, axis=0), repeats)
    return step, uniq


def runs_per_second(engine, movement, seconds):
    count, t0, c0, seed = 0, time.perf_counter(), time.process_time(), 0
    extra = {"sigma": "0.05"} if movement != "rigid" else {}
    while time.perf_counter() - t0 < seconds:
        gatherlab.simulate(n=11, seed=seed, scheduler="random", p=0.5, movement=movement, engine=engine, **extra)
        count += 1
        seed += 1
    CPU[("runs", engine, movement)] = count / (time.process_time() - c0)
    return count / (time.perf_counter() - t0)


def exact_rate(n, engine, instants):
    t = time.perf_counter()
    r = gatherlab.simulate(n=n, seed=1, arithmetic="exact", scheduler="random", movement="sigma", sigma="1/20",
                           engine=engine, max_instants=instants, max_bits=100_000)
    dt = time.perf_counter() - t
    return {"n": n, "engine": engine, "instants": r.instants, "seconds": round(dt, 3),
            "instants_per_second": round(r.instants / dt, 1), "max_bits": r.max_bits, "outcome": r.outcome}


def million_run():
    cmd = [sys.executable, "-m", "gatherlab", "run", "--n", "1000000", "--scheduler", "fsync", "--movement",
           "rigid", "--seed", "1", "--json"]
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t
    peak_kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    d = json.loads(p.stdout)
    return {"command": " ".join(["gatherlab"] + cmd[3:]), "wall_seconds": round(wall, 2),
            "peak_memory_mib": round(peak_kib / 1024, 1), "outcome": d["outcome"], "instants": d["instants"],
            "activations": d["activations"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller sizes and fewer repeats (a smoke run)")
    ap.add_argument("--out", default="benchmarks/results.json")
    args = ap.parse_args()
    quick = args.quick
    res = {"machine": {"python": platform.python_version(), "numpy": np.__version__,
                       "processor": platform.processor() or platform.machine(), "cores": os.cpu_count()},
           "date": time.strftime("%Y-%m-%d"), "quick": quick}
    # the small runs first: after the million-robot arrays the allocator's state
    # slows a process's later small runs by 10-20 % (seen in every version)
    secs = 1.0 if quick else 4.0
    res["executions_n11"] = {f"{e}-{m}": runs_per_second(e, m, secs)
                             for e in ("fast", "faithful") for m in ("rigid", "random")}
    res["executions_n11_per_cpu_second"] = {f"{e}-{m}": CPU[("runs", e, m)]
                                            for e in ("fast", "faithful") for m in ("rigid", "random")}
    print(res["executions_n11"], file=sys.stderr)
    sizes = [100, 1000, 10_000] if quick else [100, 1000, 10_000, 100_000, 1_000_000]
    inst = []
    for n in sizes:
        reps = 5 if n <= 10_000 else 3
        fast, uniq = one_instant(n, "fast", reps)
        row = {"n": n, "fast_s": fast, "fast_cpu_s": CPU[(n, "fast")], "unique_rows_s": uniq,
               "fast_over_unique": fast / uniq, "activations_per_s": n / fast}
        if n <= 1000:
            row["faithful_s"], _ = one_instant(n, "faithful", 3 if n <= 100 else 1)
            row["speedup"] = row["faithful_s"] / fast
        inst.append(row)
        print(f"instant n={n}: {row}", file=sys.stderr)
    res["instant"] = inst
    res["exact"] = [exact_rate(11, "fast", 60), exact_rate(11, "faithful", 60),
                    exact_rate(101, "fast", 30), exact_rate(101, "faithful", 10)]
    if not quick:
        res["exact"].append(exact_rate(1001, "fast", 5))
        res["million"] = million_run()
    Path(args.out).write_text(json.dumps(res, indent=1) + "\n")
    print(report(res))


def report(res) -> str:
    m = res["machine"]
    lines = [f"Machine: {m['processor']}, {m['cores']} cores, Python {m['python']}, numpy {m['numpy']}; "
             f"date {res['date']}.", "",
             "| n | fast instant (s) | fast instant, CPU (s) | faithful instant (s) | fast / faithful | "
             "numpy distinct rows (s) | fast ÷ distinct rows | activations / s (fast) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in res["instant"]:
        fa = f"{r['faithful_s']:.4g}" if "faithful_s" in r else "–"
        sp = f"{r['speedup']:.0f}×" if "speedup" in r else "–"
        lines.append(f"| {r['n']:,} | {r['fast_s']:.4g} | {r.get('fast_cpu_s', float('nan')):.4g} | {fa} | {sp} | "
                     f"{r['unique_rows_s']:.4g} | "
                     f"{r['fast_over_unique']:.2f} | {r['activations_per_s']:,.0f} |")
    inst = {r["n"]: r for r in res["instant"]}
    if 10_000 in inst and 1_000_000 in inst:
        lines.append(f"\nGrowth from n = 10⁴ to 10⁶: time ratio "
                     f"{inst[1_000_000]['fast_s'] / inst[10_000]['fast_s']:.0f} (n log n would give 150).")
    e = res["executions_n11"]
    lines += ["", "Complete executions per second, n = 11, random scheduler p = 1/2, random starts:", "",
              "| engine | rigid | non-rigid (random stops, σ = 0.05) | rigid, per CPU second | non-rigid, per CPU second |",
              "| --- | --- | --- | --- | --- |"]
    c = res.get("executions_n11_per_cpu_second", {})
    for eng in ("fast", "faithful"):
        lines.append(f"| {eng} | {e[eng + '-rigid']:.0f} | {e[eng + '-random']:.0f} | "
                     f"{c.get(eng + '-rigid', float('nan')):.0f} | {c.get(eng + '-random', float('nan')):.0f} |")
    lines += ["", "Exact arithmetic (random scheduler, σ = 1/20):", "",
              "| n | engine | instants | instants / s | largest number (bits) | outcome |", "| --- | --- | --- | --- | --- | --- |"]
    for r in res["exact"]:
        lines.append(f"| {r['n']} | {r['engine']} | {r['instants']} | {r['instants_per_second']} | {r['max_bits']} | {r['outcome']} |")
    if "million" in res:
        mm = res["million"]
        lines += ["", f"`{mm['command']}`: {mm['outcome']} after {mm['instants']} instants "
                  f"({mm['activations']:,} activations), {mm['wall_seconds']} s wall, peak memory "
                  f"{mm['peak_memory_mib']} MiB."]
    return "\n".join(lines)


if __name__ == "__main__":
    main()
