"""Stream a generated course into an OnlinePlanner, as a mapping pipeline would.

A virtual range sensor walks with the robot along ``stride.course(...)``: at every
apex the ground within ``range`` ahead (and 0.5 m behind) is sent as a terrain
patch together with the apex (``planner.update_at``: one repair for both), and the stride
controller picks a policy from the live list (``planner.select``). The robot then
hops to that policy's goal with the BHop deadbeat control (``stride.bhop``).
Plots the live policy count and the update times along the course.

    python examples/python/stream_course.py OUT_DIR [--length 60] [--seed 3] [--range 3]

writes OUT_DIR/stream_course.png.
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import stride  # noqa: E402


def window_regions(regions, lo, hi):
    """The regions of the course seen in [lo, hi], clipped to it."""
    out = []
    for a, b, h in regions:
        if b > lo and a < hi:
            out.append((max(a, lo), min(b, hi), h))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="output folder")
    ap.add_argument("--length", type=float, default=60.0, help="course length, m")
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--difficulty", type=float, default=0.5)
    ap.add_argument("--range", type=float, default=3.0, help="sensor range, m")
    a = ap.parse_args()

    course = stride.course(a.length, a.seed, a.difficulty)
    regions = [tuple(r) for r in course.regions]
    planner = stride.OnlinePlanner(course.default_goal())
    z = np.array([0.3, 1.5, 0.5])
    ys, live, update_ms = [], [], []
    reached = False
    for stamp in range(1, 2000):
        lo, hi = z[0] - 0.5, z[0] + a.range
        seen = window_regions(regions, lo, hi)
        r = planner.update_at(seen, (lo, hi), stamp, tuple(z))
        ys.append(z[0])
        live.append(r["policies"])
        update_ms.append(1e3 * r["seconds"])
        sel = planner.select(z, recovery=0.1)
        if sel is None:
            break
        ground = sel.segment[1]
        u = stride.bhop.deadbeat(z, sel.goal, ground)
        z = stride.bhop.return_map(z, u, ground)
        if sel.is_goal_policy:
            reached = True
            break

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    ax1.plot(ys, live, color="C0")
    ax1.set_ylabel("live policies")
    ax1.set_title(
        f"OnlinePlanner on course(length={a.length:g}, seed={a.seed}), sensor range {a.range:g} m: "
        + (f"goal reached in {len(ys)} strides" if reached else f"stopped after {len(ys)} strides")
    )
    ax2.plot(ys, update_ms, color="C1", marker=".", linewidth=0.8)
    ax2.set_ylabel("update time (ms)")
    ax2.set_xlabel("robot position y (m)")
    fig.tight_layout()
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "stream_course.png")
    fig.savefig(path, dpi=130)
    med = float(np.median(update_ms)) if update_ms else 0.0
    print(
        f"{path}: {len(ys)} strides, reached={reached}, peak {max(live)} live policies, "
        f"median update {med:.2f} ms"
    )


if __name__ == "__main__":
    main()
