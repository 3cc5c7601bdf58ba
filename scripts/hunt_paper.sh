#!/usr/bin/env bash
# The long searches behind docs/findings.md. Results are recorded there; rerun
# with the same seeds to reproduce the counts (the budget is in seconds, so the
# number of episodes depends on the machine: --episodes fixes it).
set -euo pipefail
cd "$(dirname "$0")/.."
G=${GATHERLAB:-.venv/bin/gatherlab}
OUT=${OUT:-hunt-results}
EPISODES=${EPISODES:-4000}
VARIANT_EPISODES=${VARIANT_EPISODES:-1500}
mkdir -p "$OUT"
# The paper's algorithm, odd and even n, non-rigid moves, every frame (mirrors too).
$G hunt --algorithm dieudonne-petit --n 3-9 --seed 2026 --episodes "$EPISODES" --budget 3000 \
  --out "$OUT/dieudonne-petit" --json > "$OUT/dieudonne-petit.json"
# Rigid moves, and a coarser σ (more moves forced to reach their destination).
$G hunt --algorithm dieudonne-petit --n 3-9 --seed 2027 --episodes "$EPISODES" --budget 3000 \
  --movement rigid --out "$OUT/dieudonne-petit-rigid" --json > "$OUT/dieudonne-petit-rigid.json"
# Common chirality (no mirrored frames).
$G hunt --algorithm dieudonne-petit --n 3-9 --seed 2029 --episodes "$((EPISODES / 2))" --budget 3000 \
  --frames chirality --out "$OUT/dieudonne-petit-chirality" --json > "$OUT/dieudonne-petit-chirality.json"
$G hunt --algorithm dieudonne-petit --n 3-9 --seed 2028 --episodes "$((EPISODES / 2))" --budget 3000 \
  --sigma 1/2 --out "$OUT/dieudonne-petit-sigma-half" --json > "$OUT/dieudonne-petit-sigma-half.json"
# Every broken variant, to show what the same search finds when a rule is changed.
for a in dp-careless-maxp1 dp-careless-maxp2 dp-ignore-closest dp-restless dp-all-boundary dp-halfway; do
  $G hunt --algorithm "$a" --n 3-9 --seed 7 --episodes "$VARIANT_EPISODES" --budget 3000 --out "$OUT/$a" --json > "$OUT/$a.json"
done
echo "results in $OUT/"
