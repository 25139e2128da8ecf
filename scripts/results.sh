#!/usr/bin/env bash
# Reproduces the README's results table: domain-of-attraction sweeps over the global
# domain (grid spacing 5 cm, ẏ0 = 0.5 m/s), one row per command, as Markdown.
# Usage: scripts/results.sh [extra sweep flags...]   (needs python3 for the JSON)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
S=target/release/stride
row() {
  local label="$1"; shift
  "$S" --json sweep "$@" | python3 -c '
import json, sys
d = json.load(sys.stdin)
f = ", ".join("%s %d" % kv for kv in d["failures"].items()) or "none"
label, cmd = sys.argv[1], sys.argv[2]
print("| %s | `stride sweep %s` | %d | %.1f %% | %.1f | %s | %.1f s |" % (label, cmd, d["runs"], 100 * d["success_rate"], d["mean_steps"], f, d["seconds"]))
' "$label" "$*"
}
echo "| experiment | command | starts | reached | mean strides | failures | time |"
echo "|---|---|---|---|---|---|---|"
B="--pick-best blend --depth-weight 0.005"
for course in "rough-10m 9.5,1.3,0" "well-14m 13,1.3,0"; do
  set -- $course
  T="--terrain $1 --goal $2"
  row "$1 BHop, no noise" $T
  row "$1 BHop, wind −0.2 m/s²" $T --wind -0.2
  row "$1 BHop, wind, blend + compensation" $T --wind -0.2 $B --compensation 0.6
  row "$1 BHop, sensor noise ±5 cm, ±5 cm/s" $T --sensor-noise 0.05,0.05
  row "$1 BHop, sensor noise, paper's controller (no recovery)" $T --sensor-noise 0.05,0.05 --recovery 0
  row "$1 BHop, sensor noise, blend" $T --sensor-noise 0.05,0.05 $B
  row "$1 BHop, ground noise ±0.15 m" $T --ground-noise 0.15
  row "$1 BHop, ground noise, blend" $T --ground-noise 0.15 $B
  row "$1 SLIP on BHop plans, no noise" $T --model slip
  row "$1 SLIP, no noise, paper's controller (no recovery)" $T --model slip --recovery 0
  row "$1 SLIP on BHop plans, ground noise ±0.15 m" $T --model slip --ground-noise 0.15
  row "$1 SLIP, ground noise, blend" $T --model slip --ground-noise 0.15 $B
done
