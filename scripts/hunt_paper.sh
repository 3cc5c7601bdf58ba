#!/usr/bin/env bash
# The searches behind docs/findings.md. Results are recorded there; the systematic
# searches are exhaustive within the volume each states (no seed, no time budget:
# the same figures on any machine); the random searches are reproducible by seed
# and episode count.
set -euo pipefail
cd "$(dirname "$0")/.."
G=${GATHERLAB:-.venv/bin/gatherlab}
OUT=${OUT:-hunt-results}
JOBS=${JOBS:-$(nproc)}
EPISODES=${EPISODES:-4000}
HALF_EPISODES=${HALF_EPISODES:-2000}
VARIANT_EPISODES=${VARIANT_EPISODES:-1500}
# e.g. "--max-states 50" for a quick run: every systematic answer then says how far it got
SYSTEMATIC_OPTIONS=${SYSTEMATIC_OPTIONS:-}
mkdir -p "$OUT"
sys() {  # name, then hunt options: a systematic search with no time limit
  local name=$1; shift
  # shellcheck disable=SC2086
  $G hunt --algorithm "${ALGORITHM:-dieudonne-petit}" --systematic --budget 86400 --jobs "$JOBS" --out "$OUT/$name" --json "$@" \
    $SYSTEMATIC_OPTIONS > "$OUT/$name.json"
  echo "$name done" >&2
}
# The paper's algorithm, odd n = 3 to 11: every start of a box up to similarity,
# every fair activation set and tie outcome, whole moves, then every stop kind.
sys systematic-n3 --n 3 --box 2 --depth 10 --stops all --partial-depth 2
sys systematic-n5 --n 5 --box 1 --depth 4 --stops all --partial-depth 1
sys systematic-n5-circle --n 5 --starts circle --depth 2
sys systematic-n7 --n 7 --box 1 --depth 2
sys systematic-n9 --n 9 --box 1 --depth 1
sys systematic-n11 --n 11 --box 1 --depth 1 --max-states 100000  # depth 1 is millions of states
# The weakest model that breaks it.
# shellcheck disable=SC2086
$G hunt --algorithm dieudonne-petit --n 3 --lattice --budget 86400 --jobs "$JOBS" --out "$OUT/lattice" --json \
  $SYSTEMATIC_OPTIONS > "$OUT/lattice.json"
# Random episodes, n = 3 to 11 (odd and even), non-rigid moves, every frame (mirrors too).
$G hunt --algorithm dieudonne-petit --n 3-11 --search random --seed 2026 --episodes "$EPISODES" --budget 86400 \
  --jobs "$JOBS" --out "$OUT/dieudonne-petit" --json > "$OUT/dieudonne-petit.json"
# The same search in other models: rigid moves, sigma = 1/2, common chirality (n = 3 to 9).
$G hunt --algorithm dieudonne-petit --n 3-9 --search random --movement rigid --seed 2027 --episodes "$EPISODES" \
  --budget 86400 --jobs "$JOBS" --out "$OUT/dieudonne-petit-rigid" --json > "$OUT/dieudonne-petit-rigid.json"
$G hunt --algorithm dieudonne-petit --n 3-9 --search random --sigma 1/2 --seed 2028 --episodes "$HALF_EPISODES" \
  --budget 86400 --jobs "$JOBS" --out "$OUT/dieudonne-petit-sigma-half" --json > "$OUT/dieudonne-petit-sigma-half.json"
$G hunt --algorithm dieudonne-petit --n 3-9 --search random --frames chirality --seed 2029 \
  --episodes "$HALF_EPISODES" --budget 86400 --jobs "$JOBS" --out "$OUT/dieudonne-petit-chirality" --json \
  > "$OUT/dieudonne-petit-chirality.json"
# Every broken variant, to show what the same random search finds when a rule is changed.
for a in dp-careless-maxp1 dp-careless-maxp2 dp-ignore-closest dp-restless dp-all-boundary dp-halfway; do
  $G hunt --algorithm "$a" --n 3-9 --search random --seed 7 --episodes "$VARIANT_EPISODES" --budget 86400 \
    --jobs "$JOBS" --out "$OUT/$a" --json > "$OUT/$a.json"
done
# The repaired algorithm (docs/findings.md, "A repaired Algorithm 1"): the same searches.
R=dieudonne-petit-repaired
# shellcheck disable=SC2086
$G hunt --algorithm $R --n 3 --lattice --search systematic --budget 86400 --jobs "$JOBS" --out "$OUT/$R-lattice" \
  --json $SYSTEMATIC_OPTIONS > "$OUT/$R-lattice.json"
ALGORITHM=$R sys $R-n3-deep --n 3 --depth 16 --max-states 400000
ALGORITHM=$R sys $R-n5-7 --n 5,7
ALGORITHM=$R sys $R-circle --n 3,5 --starts circle
$G hunt --algorithm $R --n 3-11 --search random --seed 7 --episodes "$VARIANT_EPISODES" --budget 86400 \
  --jobs "$JOBS" --out "$OUT/$R" --json > "$OUT/$R.json"
echo "results in $OUT/ (scripts/make_finding_certificates.py --from $OUT copies the certificates to docs/)"
