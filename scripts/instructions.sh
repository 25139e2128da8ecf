#!/usr/bin/env bash
# Instruction counts (callgrind) for the speed figures that drift with the
# machine's load: they stay put where wall time does not, so two builds can be
# compared on a busy machine.
#
# * per online update: `update_profile KNOWN N` less `update_profile KNOWN 0`
#   (the same course, the same first KNOWN metres revealed), divided by N; one
#   rayon thread, so no instructions are spent waiting on a pool;
# * per static build: `Plan::build` alone (`--toggle-collect`) inside
#   `stride plan` on rough-10m, with the default (robust) order and with the
#   paper's (`--pick-best safety --goal-box 0`).
#
# Usage: scripts/instructions.sh [KNOWN_M] [N]   (defaults 30 20; about 4 min on 2 cores)
# Needs valgrind.
set -euo pipefail
cd "$(dirname "$0")/.."
KNOWN=${1:-30}
N=${2:-20}
command -v valgrind > /dev/null || { echo "valgrind is needed" >&2; exit 1; }
cargo build --release -q -p stride-online --example update_profile
cargo build --release -q -p stride-sim --bin stride
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT

# Instructions callgrind collected for the command "$@" (extra callgrind options first, up to --).
collected() {
  local opts=()
  while [ "$1" != "--" ]; do opts+=("$1"); shift; done
  shift
  valgrind --tool=callgrind --callgrind-out-file="$T/cg.out" "${opts[@]}" "$@" \
    > /dev/null 2> "$T/log"
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$T/log"
}

P=target/release/examples/update_profile
with=$(RAYON_NUM_THREADS=1 collected -- "$P" "$KNOWN" "$N")
without=$(RAYON_NUM_THREADS=1 collected -- "$P" "$KNOWN" 0)
echo "online update, $KNOWN m known, $N updates: $(( (with - without) / N )) instructions per update"

S=target/release/stride
BUILD="--toggle-collect=stride_core::plan::Plan::build*"
robust=$(collected "$BUILD" -- "$S" plan --terrain rough-10m --goal 9.5,1.3,0 --json)
paper=$(collected "$BUILD" -- "$S" plan --terrain rough-10m --goal 9.5,1.3,0 \
  --pick-best safety --goal-box 0 --json)
echo "static build, rough-10m: $robust instructions (robust order), $paper (the paper's order)"
