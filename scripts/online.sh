#!/usr/bin/env bash
# Reproduces the README's online-planner figures: the update benchmark, the 100 m
# and 1 km rolling-horizon runs (peak live policies and memory), and the quality
# sweeps (online with --range 3 against the static planner, same grids).
# Usage: scripts/online.sh   (needs python3 for the JSON; about 5 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
S=target/release/stride
T=$(mktemp -d)
echo "## stride bench online"
"$S" bench online
echo
echo "## rolling horizon, generated courses (seed 7, difficulty 0.5), --range 3"
echo "| course | reached | strides | updates | update p50 / p99 / max (ms) | per sensed metre p50 (ms) | peak live policies | peak RSS (MB) |"
echo "|---|---|---|---|---|---|---|---|"
for L in 100 1000; do
  "$S" course --length $L --seed 7 --out "$T/course-$L.json" > /dev/null
  "$S" --json run --planner online --range 3 --terrain "$T/course-$L.json" --max-steps 20000 | python3 -c '
import json, sys
d = json.load(sys.stdin); m = d["update_ms"]
print("| %s m | %s | %d | %d | %.1f / %.1f / %.1f | %.1f | %d | %.1f |" % (sys.argv[1], d["reached_goal"], d["steps"], d["planner_updates"], m["p50"], m["p99"], m["max"], d["update_ms_per_metre_p50"], d["peak_policies"], d["peak_rss_mb"]))
' $L
done
echo
echo "## quality: online --range 3 against static, same start grids (ẏ0 = 0.5)"
echo "| course, grid | static reached | online reached |"
echo "|---|---|---|"
q() {
  local label="$1"; shift
  local a b
  a=$("$S" --json sweep "$@" | python3 -c 'import json,sys; d=json.load(sys.stdin); print("%d / %d (%.1f %%)" % (d["reached"], d["runs"], 100*d["success_rate"]))')
  b=$("$S" --json sweep "$@" --planner online --range 3 | python3 -c 'import json,sys; d=json.load(sys.stdin); print("%d / %d (%.1f %%)" % (d["reached"], d["runs"], 100*d["success_rate"]))')
  echo "| $label | $a | $b |"
}
q "rough-10m, y ∈ [0, 1], z ∈ [1.1, 1.9], 41 × 33" --terrain rough-10m --y 0,1 --z 1.1,1.9 --n 41,33 --ydot0 0.5
q "well-14m, y ∈ [1, 2.2], z ∈ [0.6, 1.4], 41 × 33" --terrain well-14m --goal 13,1.3,0 --y 1,2.2 --z 0.6,1.4 --n 41,33 --ydot0 0.5
rm -rf "$T"
