#!/usr/bin/env bash
# Reproduces the README's comparison with the paper (Sections VI-C, VII-C) on the
# built-in courses: every robustness sweep of scripts/robust.sh with the default
# settings (the robust order), then again with the paper's order (34), its point
# goal test and the 5 cm recovery that were our defaults before, and Fig. 8's
# choice and the map's ground as they are (no prediction, no felt ground).
# Usage: scripts/results.sh [extra sweep flags...]   (needs python3; SLIP=0 skips
# the SLIP rows, which take most of the ~10 minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
echo "### Default settings"
COURSES=builtin scripts/robust.sh "$@"
echo
echo "### The paper's order: --pick-best safety --goal-box 0 --recovery 0.05 --no-predict --no-feel-ground"
COURSES=builtin STRIDE_BIN=target/release/stride scripts/robust.sh \
  --pick-best safety --goal-box 0 --recovery 0.05 --no-predict --no-feel-ground "$@"
