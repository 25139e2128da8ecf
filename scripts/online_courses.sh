#!/usr/bin/env bash
# Compares the online planner with the static planner over many generated
# courses: for each seed, a `rough` course (difficulty 0, 0.33, 0.67, 1 by
# seed % 4) and a `hazards` course, 20, 30, 40, 50 or 60 m long by seed % 5.
# Each course is run with the static planner and with the online planner at
# ranges 2, 3, 5 and 10 m. Prints, per generator and range, how many courses each
# planner reaches and the regressions (the static planner reaches the goal, the
# online one does not), then every regression with its failure.
# Usage: N=30 SEED0=200 scripts/online_courses.sh   (needs python3 for the JSON;
# STRIDE_BIN=path uses that binary instead of building; RUN_ARGS="--recovery 0.05"
# adds options to every run, static and online; seeds run 2 at a time)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -z "${STRIDE_BIN:-}" ]; then
  cargo build --release -q
fi
S=${STRIDE_BIN:-target/release/stride}
N=${N:-30}
SEED0=${SEED0:-200}
RANGES="2 3 5 10"
RUN_ARGS=${RUN_ARGS:-}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
start=$(date +%s)

# One course: generate it, run every planner on it, keep each JSON output (or
# the error) as $T/<gen>-<seed>-<planner>.json / .err.
one() {
  local gen="$1" seed="$2" len=$((20 + 10 * ($2 % 5))) course
  course="$T/$gen-$seed.json"
  local kind=(--kind "$gen")
  if [ "$gen" = rough ]; then
    local d=(0 0.33 0.67 1)
    kind+=(--difficulty "${d[$((seed % 4))]}")
  fi
  if ! "$S" course "${kind[@]}" --length "$len" --seed "$seed" --out "$course" > /dev/null 2> "$course.err"; then
    return 0
  fi
  local run=("$S" --json run --terrain "$course" --max-steps 3000)
  # shellcheck disable=SC2206 # RUN_ARGS is a list of options, split on spaces
  run+=($RUN_ARGS)
  "${run[@]}" > "$T/$gen-$seed-static.json" 2> "$T/$gen-$seed-static.err" || true
  for r in $RANGES; do
    "${run[@]}" --planner online --range "$r" > "$T/$gen-$seed-online$r.json" 2> "$T/$gen-$seed-online$r.err" || true
  done
}
export -f one
export S T RANGES RUN_ARGS

for seed in $(seq "$SEED0" $((SEED0 + N - 1))); do
  echo rough "$seed"
  echo hazards "$seed"
done | xargs -n 2 -P 2 bash -c 'one "$@"' _

python3 - "$T" "$SEED0" "$N" "$RANGES" "$RUN_ARGS" <<'EOF'
import json, os, sys

t, seed0, n, ranges, run_args = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4].split(), sys.argv[5]
gens = ["rough", "hazards"]
difficulty = ["0", "0.33", "0.67", "1"]

def result(gen, seed, planner):
    """The run's JSON, or a record of why there is none."""
    path = os.path.join(t, f"{gen}-{seed}-{planner}")
    try:
        with open(path + ".json") as f:
            return json.load(f)
    except (OSError, ValueError):
        try:
            with open(path + ".err") as f:
                err = f.read().strip().replace("\n", " ")
        except OSError:
            err = "course not generated: " + open(os.path.join(t, f"{gen}-{seed}.json.err")).read().strip()
        return {"reached_goal": False, "steps": 0, "failure": "error", "failure_detail": err}

def cell(x):
    return "" if x is None else str(x).replace("|", "\\|")

extra = f", `{run_args}`" if run_args else ""
print(f"## online against static: {n} courses per generator, seeds {seed0}..{seed0 + n - 1}, lengths 20-60 m{extra}")
print()
print("| generator | range (m) | courses | static reached | online reached | regressions | online only |")
print("|---|---|---|---|---|---|---|")
regressions = []
for gen in gens:
    static = {s: result(gen, s, "static") for s in range(seed0, seed0 + n)}
    for r in ranges:
        st = on = reg = gain = 0
        for s in range(seed0, seed0 + n):
            a, b = static[s]["reached_goal"] is True, result(gen, s, f"online{r}")
            st += a
            on += b["reached_goal"] is True
            if a and b["reached_goal"] is not True:
                reg += 1
                label = gen if gen == "hazards" else f"rough d={difficulty[s % 4]}"
                regressions.append((label, s, 20 + 10 * (s % 5), r, b.get("failure"), b.get("failure_detail"), b.get("steps")))
            gain += (not a) and b["reached_goal"] is True
        print(f"| {gen} | {r} | {n} | {st} | {on} | {reg} | {gain} |")
print()
print(f"## regressions ({len(regressions)})")
print()
if regressions:
    print("| generator | seed | length (m) | range (m) | failure | failure_detail | steps |")
    print("|---|---|---|---|---|---|---|")
    for row in regressions:
        print("| " + " | ".join(cell(x) for x in row) + " |")
else:
    print("none")
EOF
echo
echo "took $(( $(date +%s) - start )) s"
