"""Domain of attraction of the deployed policies, like Fig. 16 of the paper.

Sweeps every start of a grid over the whole course that lies in the deployed
domain (``stride.sweep``, the same runs as ``stride sweep``), and plots each start
by its outcome: the strides it took to reach the goal, or a cross where it failed.

    python examples/python/domain_of_attraction.py OUT_DIR [--terrain rough-10m]
        [--spacing 0.05] [--wind -0.2] [--sensor-noise 0.05]

writes OUT_DIR/domain_of_attraction.png.
"""

import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import stride  # noqa: E402


def draw_terrain(ax, terrain):
    """The ground as filled blocks down to the lowest height less a margin."""
    r = terrain.regions
    floor = r[:, 2].min() - 0.3
    for a, b, h in r:
        ax.fill_between([a, b], [floor, floor], [h, h], color="0.55", linewidth=0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="output folder")
    ap.add_argument("--terrain", default="rough-10m")
    ap.add_argument("--spacing", type=float, default=0.05, help="grid spacing, m")
    ap.add_argument("--wind", type=float, default=0.0, help="m/s^2 (the paper: -0.2)")
    ap.add_argument("--sensor-noise", type=float, default=0.0, help="±m and ±m/s")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()

    terrain = stride.Terrain.load(a.terrain)
    noise = (a.sensor_noise, a.sensor_noise) if a.sensor_noise > 0 else None
    res = stride.sweep(
        terrain,
        spacing=(a.spacing, a.spacing),
        wind=a.wind,
        sensor_noise=noise,
        seed=a.seed,
    )
    starts, ok = res.starts, res.reached

    fig, ax = plt.subplots(figsize=(11, 3.6))
    draw_terrain(ax, terrain)
    sc = ax.scatter(
        starts[ok, 0],
        starts[ok, 1],
        c=res.steps[ok],
        s=6,
        marker="s",
        cmap="viridis",
        linewidths=0,
    )
    fig.colorbar(sc, ax=ax, label="strides to the goal", pad=0.01)
    bad = ~ok
    if bad.any():
        ax.scatter(starts[bad, 0], starts[bad, 1], s=10, marker="x", color="red", label="failed")
        ax.legend(loc="upper left")
    goal = terrain.default_goal()
    ax.plot(goal[0], goal[1], marker="*", color="gold", markersize=14, markeredgecolor="k")
    ax.set_xlabel("y (m)")
    ax.set_ylabel("apex height z (m)")
    ax.set_title(
        f"Domain of attraction on {a.terrain}, ydot0 = 0.5 m/s: "
        f"{ok.sum()} of {res.runs} starts reach the goal ({100 * res.success_rate:.1f} %)"
    )
    ax.set_aspect("equal")
    fig.tight_layout()
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "domain_of_attraction.png")
    fig.savefig(path, dpi=130, bbox_inches="tight")
    print(f"{path}: {res.runs} starts, success {100 * res.success_rate:.2f} %, {res.seconds:.2f} s")
    assert np.all(res.starts[:, 2] == 0.5)


if __name__ == "__main__":
    main()
