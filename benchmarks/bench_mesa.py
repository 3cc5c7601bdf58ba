"""Centre of gravity: gatherlab against Mesa, side by side in one run.

    .venv/bin/python benchmarks/bench_mesa.py [--repeats 3] [--instants 50] [--base REV]

The work: n robots uniform in [0, 100]²; at every instant every robot looks at
the same snapshot, moves towards the centre of gravity of all robots (each
counted) and stops after σ = 0.5 (or reaches it when nearer: FSYNC, non-rigid
moves stopped at the σ floor), for a fixed number of instants (the robots are
still far apart at its end). Counted in robot activations per second (n per
instant), wall and CPU time, medians of the repeats, each measurement in a fresh
process, alternating the contenders.

* **Mesa** (installed by this script into ``benchmarks/.venv-mesa``, a
  benchmark-only dependency, never one of gatherlab's): a ``mesa.Model`` of
  ``mesa.Agent`` s in a ``ContinuousSpace``, stepped as Mesa's simultaneous
  activation is written in Mesa 3 (``agents.do("step")`` computes every target on
  the same positions, then ``agents.do("advance")`` moves). Two versions of the
  agent's step: *idiomatic*, each agent computing the centre of gravity of
  ``model.agents`` (what a Mesa user writes), and *cached*, the model computing
  it once per instant for all agents (the fastest Mesa code for this work). The
  idiomatic step is quadratic in n: at n = 10,000 it is measured on one instant,
  once. A third, *array*, lies between: the model gathers the positions into one
  numpy array once per instant and each agent computes the centre of gravity of
  that array itself (each robot still computes its own target, as in the rule,
  without a Python loop over the agents).
* **gatherlab**: ``gatherlab.simulate(algorithm="weighted-centre-of-gravity",
  scheduler="fsync", movement="random", engine="fast")`` (the vectorized path),
  and at n = 100 the faithful engine too (every robot in its own frame);
  ``--base REV``: the fast engine of an earlier revision too (a temporary git
  worktree), in the same alternation.

Writes ``benchmarks/mesa.json`` and prints the markdown table recorded in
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
import venv
from pathlib import Path

from _worktree import worktree  # (benchmarks/, the script's own folder)

ROOT = Path(__file__).resolve().parents[1]
MESA_VENV = ROOT / "benchmarks" / ".venv-mesa"
MESA_VERSION = "3.3.1"

MESA_CODE = r'''
import json, sys, time
import numpy as np
import mesa
from mesa.space import ContinuousSpace
n, instants, variant, seed = json.loads(sys.argv[1])
SIGMA = 0.5

class Robot(mesa.Agent):
    def step(self):
        if variant == "idiomatic":
            pts = np.array([a.pos for a in self.model.agents])
            c = pts.mean(axis=0)
        elif variant == "array":
            c = self.model.positions.mean(axis=0)
        else:
            c = self.model.centre
        q = np.asarray(self.pos)
        d = c - q
        dist = float(np.hypot(d[0], d[1]))
        lam = 1.0 if dist <= SIGMA else SIGMA / dist
        self.next_pos = tuple(q + lam * d)

    def advance(self):
        self.model.space.move_agent(self, self.next_pos)

class Swarm(mesa.Model):
    def __init__(self, n, seed):
        super().__init__(seed=seed)
        self.space = ContinuousSpace(100.0, 100.0, torus=False)
        rng = np.random.default_rng(seed)
        for p in rng.uniform(0, 100, size=(n, 2)):
            a = Robot(self)
            self.space.place_agent(a, tuple(p))

    def step(self):
        if variant == "cached":
            self.centre = np.array([a.pos for a in self.agents]).mean(axis=0)
        elif variant == "array":
            self.positions = np.array([a.pos for a in self.agents])
        self.agents.do("step")
        self.agents.do("advance")

m = Swarm(n, seed)
w, c = time.perf_counter(), time.process_time()
for _ in range(instants):
    m.step()
w1, c1 = time.perf_counter(), time.process_time()
print(json.dumps({"wall": w1 - w, "cpu": c1 - c, "value": n * instants / (w1 - w), "version": mesa.__version__}))
'''

GATHERLAB_CODE = r'''
import json, sys, time, warnings
warnings.simplefilter("ignore")
import numpy as np
import gatherlab
n, instants, engine, seed = json.loads(sys.argv[1])
rng = np.random.default_rng(seed)
start = [tuple(p) for p in rng.uniform(0, 100, size=(n, 2))]
gatherlab.simulate(start[:5], algorithm="weighted-centre-of-gravity", scheduler="fsync", max_instants=2)
w, c = time.perf_counter(), time.process_time()
r = gatherlab.simulate(start, algorithm="weighted-centre-of-gravity", scheduler="fsync", movement="sigma",
                       sigma=0.5, engine=engine, max_instants=instants, seed=seed)
w1, c1 = time.perf_counter(), time.process_time()
print(json.dumps({"wall": w1 - w, "cpu": c1 - c, "value": r.activations / (w1 - w), "instants": r.instants,
                  "activations": r.activations}))
'''


def ensure_mesa() -> Path:
    py = MESA_VENV / "bin" / "python"
    if not py.exists():
        venv.create(MESA_VENV, with_pip=True)
    ok = subprocess.run([str(py), "-c", f"import mesa; assert mesa.__version__ == {MESA_VERSION!r}"],
                        capture_output=True)
    if ok.returncode != 0:
        subprocess.run([str(py), "-m", "pip", "install", "--quiet", f"mesa=={MESA_VERSION}", "numpy"], check=True)
    return py


def probe(python, code, args, env=None) -> dict:
    # (run from the tree it imports: with -c, the working directory comes first on the path)
    cwd = (env or {}).get("PYTHONPATH", ROOT)
    out = subprocess.run([str(python), "-c", code, json.dumps(args)], capture_output=True, text=True, check=True,
                         env=env, cwd=cwd)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--instants", type=int, default=50)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "mesa.json"))
    ap.add_argument("--base", help="an earlier revision whose fast engine is measured beside (a temporary worktree)")
    a = ap.parse_args()
    mesa_py = ensure_mesa()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    with worktree(a.base) as base:
        out = measure(a, mesa_py, env, base)
    Path(a.out).write_text(json.dumps(out, indent=1) + "\n")
    print(report(out))


def measure(a, mesa_py, env, base) -> dict:
    """Every contender's runs, alternating, at n = 100 and 10,000."""
    load0 = os.getloadavg()
    rows = []
    for n, instants in ((100, a.instants), (10_000, max(2, a.instants // 2))):
        # (label, python, code, args, env, repeats); Mesa's idiomatic step is quadratic in n:
        # at n = 10,000 one instant (10,000 activations, about a minute) measured once
        slow = n >= 10_000
        contenders = [("Mesa, idiomatic", mesa_py, MESA_CODE, [n, 1 if slow else instants, "idiomatic", 1], None,
                       1 if slow else a.repeats),
                      ("Mesa, positions array", mesa_py, MESA_CODE, [n, 1 if slow else instants, "array", 1], None,
                       1 if slow else a.repeats),
                      ("Mesa, centre cached", mesa_py, MESA_CODE, [n, instants, "cached", 1], None, a.repeats),
                      ("gatherlab, fast engine", sys.executable, GATHERLAB_CODE, [n, instants, "fast", 1], env,
                       a.repeats)]
        if base is not None:
            contenders.append((f"gatherlab at {a.base}, fast engine", sys.executable, GATHERLAB_CODE,
                               [n, instants, "fast", 1], {**os.environ, "PYTHONPATH": str(base)}, a.repeats))
        if n == 100:
            contenders.append(("gatherlab, faithful engine", sys.executable, GATHERLAB_CODE,
                               [n, instants, "faithful", 1], env, a.repeats))
        runs: dict = {c[0]: [] for c in contenders}
        for k in range(a.repeats):
            for label, py, code, args, e, reps in contenders:
                if k < reps:
                    runs[label].append(probe(py, code, args, e))
        for label, *_, args, _e, _reps in contenders:
            rows.append({"n": n, "contender": label, "instants": args[1], "runs": runs[label]})
            print(n, label, round(statistics.median(r["value"] for r in runs[label])), file=sys.stderr, flush=True)
    return {"repeats": a.repeats, "load_before": load0, "load_after": os.getloadavg(),
            "date": time.strftime("%Y-%m-%d %H:%M"), "mesa": MESA_VERSION, "base": a.base, "rows": rows}


def cpu_rate(row) -> float:
    """Activations per CPU second, the median over the repeats (n times the instants, over the CPU time)."""
    n, instants = row["n"], row["instants"]
    return statistics.median(n * instants / max(r["cpu"], 1e-9) for r in row["runs"])


def report(out) -> str:
    med = lambda rs, k: statistics.median(r[k] for r in rs)  # noqa: E731
    lines = [f"Mesa {out['mesa']}, {out['repeats']} repeats (medians), load average "
             f"{out['load_before'][0]:.2f} before, {out['load_after'][0]:.2f} after", "",
             "| n | contender | instants | activations / CPU s | wall s | CPU s | × Mesa idiomatic | × Mesa array "
             "| × Mesa cached |",
             "| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for n in sorted({r["n"] for r in out["rows"]}):
        rows = [r for r in out["rows"] if r["n"] == n]
        ref = {r["contender"]: cpu_rate(r) for r in rows}
        for r in rows:
            v = cpu_rate(r)
            lines.append(f"| {n:,} | {r['contender']} | {r['instants']} | {v:,.0f} | {med(r['runs'], 'wall'):.3f} | "
                         f"{med(r['runs'], 'cpu'):.3f} | {v / ref['Mesa, idiomatic']:.1f} | "
                         f"{v / ref['Mesa, positions array']:.1f} | {v / ref['Mesa, centre cached']:.1f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
