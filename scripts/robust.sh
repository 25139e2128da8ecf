#!/usr/bin/env bash
# Robustness of the deployed plans on the built-in courses and the test courses of
# scripts/courses/: sweeps over the global domain (grid spacing 5 cm, ẏ0 = 0.5 m/s)
# without noise, with wind, sensor noise, ground noise (seeds 1..8) and SLIP (alone,
# and with ground noise over seeds 1..4), one Markdown table row per experiment.
# Usage: scripts/robust.sh [extra sweep flags...]   (needs python3 for the JSON)
#   SLIP=0          skip the SLIP rows (each SLIP sweep takes ~20-50 s)
#   STRIDE_BIN=F    use the binary F as it is instead of `cargo build --release`
#   COURSES=…       `all` (default), `builtin` (rough-10m, well-14m), or course names
# A multi-seed row runs one sweep per `--seed S`; its reached column is the mean of
# the seeds' success rates (with their min and max), mean strides the mean of the
# seeds' means, failures the totals over all its sweeps, time the sum.
set -euo pipefail
if [ -n "${STRIDE_BIN:-}" ] && [[ "$STRIDE_BIN" == */* ]]; then
  STRIDE_BIN="$(cd "$(dirname "$STRIDE_BIN")" && pwd)/$(basename "$STRIDE_BIN")"
fi
cd "$(dirname "$0")/.."
if [ -n "${STRIDE_BIN:-}" ]; then
  S="$STRIDE_BIN"
else
  cargo build --release -q
  S=target/release/stride
fi
SLIP="${SLIP:-1}"
EXTRA=("$@")
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

# row COURSE LABEL "SEEDS" FLAGS...: one sweep per seed in SEEDS ("" is one sweep
# at the default seed), then one table row over all of them.
row() {
  local course="$1" label="$2" seeds="$3"; shift 3
  local files=() i=0 seed
  for seed in ${seeds:-default}; do
    local seedflag=()
    [ "$seed" = default ] || seedflag=(--seed "$seed")
    "$S" --json sweep --ydot0 0.5 "$@" ${seedflag[@]+"${seedflag[@]}"} ${EXTRA[@]+"${EXTRA[@]}"} > "$TMP/$i.json"
    files+=("$TMP/$i.json")
    i=$((i + 1))
  done
  python3 -c '
import json, sys
course, label, files = sys.argv[1], sys.argv[2], sys.argv[3:]
ds = [json.load(open(f)) for f in files]
runs = sorted({d["runs"] for d in ds})
starts = "%d" % runs[0] if len(runs) == 1 else "%d–%d" % (runs[0], runs[-1])
rates = [100 * d["success_rate"] for d in ds]
if len(ds) == 1:
    reached = "%.1f %%" % rates[0]
else:
    reached = "mean %.1f %% (min %.1f, max %.1f)" % (sum(rates) / len(rates), min(rates), max(rates))
steps = sum(d["mean_steps"] for d in ds) / len(ds)
fails = {}
for d in ds:
    for k, v in d["failures"].items():
        fails[k] = fails.get(k, 0) + v
f = ", ".join("%s %d" % kv for kv in fails.items()) or "none"
secs = sum(d["seconds"] for d in ds)
print("| %s | %s | %s | %s | %.1f | %s | %.1f s |" % (course, label, starts, reached, steps, f, secs))
' "$course" "$label" "${files[@]}"
  rm -f "${files[@]}"
}

commit="$(git rev-parse --short HEAD)"
git diff --quiet HEAD 2>/dev/null || commit="$commit (with uncommitted changes)"
echo "## Robustness sweeps"
echo
echo "commit $commit, $(date '+%Y-%m-%d %H:%M %Z'), binary \`$S\`${STRIDE_BIN:+ (STRIDE_BIN, not rebuilt)}"
echo
echo "Every row: \`stride sweep --terrain T --goal G --ydot0 0.5\` over the global domain (5 cm grid)${EXTRA[*]:+, extra flags \`${EXTRA[*]}\`}."
echo "Multi-seed rows: one sweep per seed; mean strides is the mean over seeds, failures and time are totals."
echo
echo "| course | experiment | starts | reached | mean strides | failures | time |"
echo "|---|---|---|---|---|---|---|"
ALL=("rough-10m 9.5,1.3,0" "well-14m 13,1.3,0"
  "scripts/courses/islands-12m.json 10.4,1.3,0"
  "scripts/courses/steps-12m.json 10.4,1.3,0"
  "scripts/courses/risers-narrow-12m.json 10.4,1.3,0"
  "scripts/courses/mixed-14m.json 12.8,1.3,0")
COURSES="${COURSES:-all}"
for course in "${ALL[@]}"; do
  case "$COURSES" in
    all) ;;
    builtin) [[ "$course" == scripts/* ]] && continue ;;
    *) [[ " $COURSES " == *" $(basename "${course%% *}" .json) "* ]] || continue ;;
  esac
  set -- $course
  name="$(basename "$1" .json)"
  T=(--terrain "$1" --goal "$2")
  row "$name" "BHop, no noise" "" "${T[@]}"
  row "$name" "BHop, wind −0.2 m/s²" "" "${T[@]}" --wind -0.2
  row "$name" "BHop, sensor noise ±5 cm, ±5 cm/s" "" "${T[@]}" --sensor-noise 0.05,0.05
  row "$name" "BHop, ground noise ±0.15 m, seeds 1–8" "$(seq 1 8)" "${T[@]}" --ground-noise 0.15
  if [ "$SLIP" != 0 ]; then
    row "$name" "SLIP on BHop plans, no noise" "" "${T[@]}" --model slip
    row "$name" "SLIP, ground noise ±0.15 m, seeds 1–4" "$(seq 1 4)" "${T[@]}" --model slip --ground-noise 0.15
  fi
done
