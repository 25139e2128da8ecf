"""A sweep of rough-10m's global domain from Python against the CLI, side by side.

Alternates `stride sweep --terrain rough-10m --goal 9.5,1.3,0 --json` (the CLI's
defaults: 5 cm grid, ydot0 0.5, bhop, static plan) and `stride.sweep("rough-10m",
goal=(9.5, 1.3, 0))` REPS times each (default 3), checks that they give the same
outcomes, and prints each wall time (planning included) and the median ratio.

    python3 scripts/py_sweep_speed.py [REPS] [STRIDE_BIN]
"""

import json
import pathlib
import statistics
import subprocess
import sys
import time

import stride

reps = int(sys.argv[1]) if len(sys.argv) > 1 else 3
repo = pathlib.Path(__file__).resolve().parents[1]
binary = sys.argv[2] if len(sys.argv) > 2 else str(repo / "target" / "release" / "stride")
cli_args = [binary, "sweep", "--terrain", "rough-10m", "--goal", "9.5,1.3,0", "--json"]

cli_t, py_t = [], []
for i in range(reps):
    t = time.perf_counter()
    out = subprocess.run(cli_args, check=True, capture_output=True, text=True).stdout
    cli_t.append(time.perf_counter() - t)
    t = time.perf_counter()
    res = stride.sweep("rough-10m", goal=(9.5, 1.3, 0.0))
    py_t.append(time.perf_counter() - t)
    want = json.loads(out)
    want.pop("seconds")
    assert json.loads(res.to_json()) == want, "the Python sweep differs from the CLI's"
    print(f"run {i + 1}: CLI {cli_t[-1]:.2f} s, Python {py_t[-1]:.2f} s ({res.runs} starts)")
c, p = statistics.median(cli_t), statistics.median(py_t)
print(f"median: CLI {c:.2f} s, Python {p:.2f} s, ratio {p / c:.2f}")
