"""The HTML player at 10,000 robots: how long a frame takes to draw in headless
Chromium, beside the same for 3 robots, and what `animate` costs.

    .venv/bin/python benchmarks/bench_player.py [--repeats 5]

The run: Dieudonné–Petit, n = 10,000 robots uniform in the unit disk, random
scheduler p = 1/2, rigid moves, seed 2 (its trace written by `simulate(trace=)`).
For each page, every frame is drawn `repeats` times (`window.player.show(i)`,
timed with `performance.now()` in the page, the canvas flushed with a pixel read);
the figures are the median and the worst over frames of the per-frame medians.
`animate` is timed as a command (wall and CPU of the process). Writes
`benchmarks/player.json` and prints the table recorded in `benchmarks/RESULTS.md`.
"""
from __future__ import annotations

import argparse
import json
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
LOOP = ROOT / "docs" / "certificates" / "dieudonne-petit-right-isosceles-n3.json"

DRAW = """
const reps = arguments[0], out = [];
const ctx = document.querySelector('canvas.view').getContext('2d');
for (let i = 0; i < window.player.count; i++) {
  const ts = [];
  for (let k = 0; k < reps; k++) {
    const t0 = performance.now(); window.player.show(i); ctx.getImageData(0, 0, 1, 1); ts.push(performance.now() - t0);
  }
  ts.sort((a, b) => a - b); out.push(ts[Math.floor(ts.length / 2)]);
}
return out;
"""


def timed(cmd) -> dict:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run([str(c) for c in cmd], check=True, capture_output=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return {"wall": wall, "cpu": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    import gatherlab
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = gatherlab.simulate(n=10_000, seed=2, movement="rigid", trace=tmp / "big.jsonl")
        big, small = tmp / "big.html", tmp / "loop.html"
        anim = [timed([BIN / "gatherlab", "animate", tmp / "big.jsonl", "--out", big]) for _ in range(args.repeats)]
        subprocess.run([str(BIN / "gatherlab"), "animate", str(LOOP), "--out", str(small), "--passes", "20"], check=True,
                       capture_output=True)
        options = webdriver.ChromeOptions()
        for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1300,900"):
            options.add_argument(a)
        d = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)
        try:
            rows = []
            for name, page, n in (("10,000 robots", big, 10_000), ("3 robots (the loop)", small, 3)):
                d.get(page.as_uri())
                per = d.execute_script(DRAW, args.repeats)
                rows.append({"page": name, "n": n, "frames": len(per), "median_ms": statistics.median(per),
                             "worst_ms": max(per), "bytes": page.stat().st_size})
        finally:
            d.quit()
    rep = {"repeats": args.repeats, "instants": r.instants, "rows": rows,
           "animate_html_10000": {"wall": statistics.median(a["wall"] for a in anim),
                                  "cpu": statistics.median(a["cpu"] for a in anim)}}
    (ROOT / "benchmarks" / "player.json").write_text(json.dumps(rep, indent=1) + "\n")
    print("| page | frames | file size | draw a frame, median ms | worst frame, ms |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for row in rows:
        print(f"| {row['page']} | {row['frames']} | {row['bytes'] / 1e6:.2f} MB | {row['median_ms']:.1f} | "
              f"{row['worst_ms']:.1f} |")
    a = rep["animate_html_10000"]
    print(f"\nanimate of the 10,000-robot trace to HTML: {a['wall']:.2f} s wall, {a['cpu']:.2f} s CPU (median)")


if __name__ == "__main__":
    main()
