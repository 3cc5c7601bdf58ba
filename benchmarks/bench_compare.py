"""Is the speed unchanged? The current tree against an earlier revision, side by side.

    .venv/bin/python benchmarks/bench_compare.py [--base REV] [--repeats 3] [--quick]

The earlier revision is checked out into a temporary git worktree. Each
measurement runs in a fresh process, alternating base and current (base,
current, base, current, ...), so both see the same load; the report gives the
median of the repeats, wall time and CPU time, and the load average before and
after. Only the public API that both revisions share is used
(``gatherlab.simulate`` and ``gatherlab run``). Writes
``benchmarks/compare.json`` and prints the markdown table recorded in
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

# Each probe prints one JSON object: {"wall": s, "cpu": s, ...}. It runs in a fresh
# interpreter whose gatherlab is the revision under test.
PROBES = {
    "first instant, n = 10⁴ (fsync, rigid)": ("instant", 10_000),
    "first instant, n = 10⁵": ("instant", 100_000),
    "first instant, n = 10⁶": ("instant", 1_000_000),
    "runs / s, n = 11, rigid, fast": ("runs", "fast", "rigid"),
    "runs / s, n = 11, random stops, fast": ("runs", "fast", "random"),
    "runs / s, n = 11, rigid, faithful": ("runs", "faithful", "rigid"),
    "exact instants / s, n = 11, fast": ("exact", "fast"),
    "exact instants / s, n = 11, faithful": ("exact", "faithful"),
    "ASYNC runs / s, n = 11, float, fast events": ("async", "fast", "float"),
    "ASYNC runs / s, n = 11, float, faithful events": ("async", "faithful", "float"),
    "ASYNC runs / s, n = 5, exact, faithful events": ("async", "faithful", "exact"),
    "luminous ASYNC runs / s, n = 2, exact (viglietta-3)": ("lights",),
    # the same runs per unit of work: Looks (activations) per second, whatever a run's length
    "ASYNC Looks / s, n = 11, float, fast events": ("async", "fast", "float", "looks"),
    "ASYNC Looks / s, n = 11, float, faithful events": ("async", "faithful", "float", "looks"),
    "ASYNC Looks / s, n = 5, exact, faithful events": ("async", "faithful", "exact", "looks"),
    "luminous ASYNC Looks / s, n = 2, exact (viglietta-3)": ("lights", "looks"),
}

PROBE_CODE = r'''
import json, sys, time, warnings
warnings.simplefilter("ignore")
import gatherlab
kind, *args = json.loads(sys.argv[1])
seconds = float(sys.argv[2])
def clock():
    return time.perf_counter(), time.process_time()
if kind == "instant":
    n = args[0]
    gatherlab.simulate(n=11, seed=0, scheduler="fsync", movement="rigid", max_instants=1)  # warm up
    w, c = clock()
    gatherlab.simulate(n=n, seed=1, scheduler="fsync", movement="rigid", max_instants=1)
    w1, c1 = clock()
    print(json.dumps({"wall": w1 - w, "cpu": c1 - c, "value": w1 - w}))
elif kind == "runs":
    engine, movement = args
    extra = {"sigma": "0.05"} if movement != "rigid" else {}
    count, seed = 0, 0
    w, c = clock()
    while time.perf_counter() - w < seconds:
        gatherlab.simulate(n=11, seed=seed, scheduler="random", p=0.5, movement=movement, engine=engine, **extra)
        count += 1
        seed += 1
    w1, c1 = clock()
    print(json.dumps({"wall": w1 - w, "cpu": c1 - c, "value": count / (w1 - w), "cpu_value": count / (c1 - c)}))
elif kind == "exact":
    engine, = args
    w, c = clock()
    r = gatherlab.simulate(n=11, seed=1, arithmetic="exact", scheduler="random", movement="sigma", sigma="1/20",
                           engine=engine, max_instants=60, max_bits=100_000)
    w1, c1 = clock()
    print(json.dumps({"wall": w1 - w, "cpu": c1 - c, "value": r.instants / (w1 - w),
                      "cpu_value": r.instants / (c1 - c)}))
elif kind in ("async", "lights"):
    looks = args[-1:] == ["looks"]
    args = args[:-1] if looks else args
    engine, arithmetic = args if kind == "async" else ("faithful", "exact")
    opts = (dict(n=11 if arithmetic == "float" else 5, engine=engine, arithmetic=arithmetic, max_instants=5000)
            if kind == "async" else dict(n=2, algorithm="viglietta-3", colours="random", arithmetic="exact"))
    count, seed = 0, 0
    w, c = clock()
    while time.perf_counter() - w < seconds:
        r = gatherlab.simulate(seed=seed, timing="async", **opts)
        count += r.activations if looks else 1
        seed += 1
    w1, c1 = clock()
    print(json.dumps({"wall": w1 - w, "cpu": c1 - c, "value": count / (w1 - w), "cpu_value": count / (c1 - c)}))
'''

MILLION = ["run", "--n", "1000000", "--scheduler", "fsync", "--movement", "rigid", "--seed", "1", "--json"]


def probe(src: Path, spec, seconds: float) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = subprocess.run([sys.executable, "-c", PROBE_CODE, json.dumps(spec), str(seconds)], env=env,
                         capture_output=True, text=True, check=True, cwd=src)
    return json.loads(out.stdout)


def million(src: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src)}
    t, r0 = time.perf_counter(), os.times()
    out = subprocess.run([sys.executable, "-m", "gatherlab", *MILLION], env=env, capture_output=True, text=True,
                         check=True, cwd=src)
    r1 = os.times()
    d = json.loads(out.stdout)
    return {"wall": time.perf_counter() - t, "cpu": (r1.children_user - r0.children_user)
            + (r1.children_system - r0.children_system), "outcome": d["outcome"], "instants": d["instants"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", default="5c39616", help="the earlier revision (default: before the engine refactor)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=3.0, help="length of each runs-per-second window")
    ap.add_argument("--quick", action="store_true", help="one repeat, short windows, no million-robot run")
    ap.add_argument("--no-million", action="store_true", help="leave out the million-robot run (minutes)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "compare.json"))
    ap.add_argument("--only", default=None, help="only the measurements whose name contains this text")
    args = ap.parse_args()
    repeats, seconds = (1, 0.5) if args.quick else (args.repeats, args.seconds)
    with worktree(args.base) as base:
        assert base is not None
        trees = {"base": base, "current": ROOT}
        load = {"before": os.getloadavg()}
        rows = {}
        for name, spec in PROBES.items():
            if args.only and args.only not in name:
                continue
            got: dict = {"base": [], "current": []}
            for _ in range(repeats):
                for which in ("base", "current"):
                    got[which].append(probe(trees[which], spec, seconds))
            rows[name] = got
            print(name, {k: statistics.median(x["value"] for x in v) for k, v in got.items()}, file=sys.stderr)
        if not (args.quick or args.no_million):
            rows["gatherlab run --n 1000000 --scheduler fsync --movement rigid --seed 1"] = {
                which: [million(trees[which])] for which in ("base", "current")}
        load["after"] = os.getloadavg()
        res = {"base": args.base, "current": subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                                                            capture_output=True, text=True).stdout.strip(),
               "date": time.strftime("%Y-%m-%d %H:%M"), "repeats": repeats, "load": load, "rows": rows}
        Path(args.out).write_text(json.dumps(res, indent=1) + "\n")
        print(report(res))


def report(res) -> str:
    med = lambda xs, k: statistics.median(x[k] for x in xs)  # noqa: E731
    lines = [f"Base {res['base']} against the working tree at {res['current']}, {res['date']}; medians of "
             f"{res['repeats']} alternating runs each, every measurement in a fresh process; load average "
             f"(1, 5, 15 min) {tuple(round(x, 2) for x in res['load']['before'])} before, "
             f"{tuple(round(x, 2) for x in res['load']['after'])} after.", "",
             "| measurement | base: value | current: value | current ÷ base | base: wall / CPU s | "
             "current: wall / CPU s |", "| --- | --- | --- | --- | --- | --- |"]
    for name, got in res["rows"].items():
        b, c = got["base"], got["current"]
        if "value" in b[0]:
            bv, cv = med(b, "value"), med(c, "value")
            unit = " s" if name.startswith("first instant") else ""
            val = (f"{bv:.4g}{unit}", f"{cv:.4g}{unit}", f"{cv / bv:.2f}")
        else:
            bv, cv = med(b, "wall"), med(c, "wall")
            val = (f"{b[0]['outcome']}, {b[0]['instants']} instants, {bv:.1f} s",
                   f"{c[0]['outcome']}, {c[0]['instants']} instants, {cv:.1f} s", f"{cv / bv:.2f}")
        lines.append(f"| {name} | {val[0]} | {val[1]} | {val[2]} | {med(b, 'wall'):.3g} / {med(b, 'cpu'):.3g} | "
                     f"{med(c, 'wall'):.3g} / {med(c, 'cpu'):.3g} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
