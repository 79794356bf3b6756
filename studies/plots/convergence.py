"""Convergence figure of one problem: |J* - J_ref| against the step (euler, rk4), against the
tolerance (cvodes_bdf, cvodes_adams), against wall time (work-precision), and the work-precision
on one grid (the tolerance study's): rk4 on that grid (setting_kind "grid") and the CVODES
tolerance sweeps against the same exact-flow reference, with the 1e-6 |J_ref| target.

Usage: convergence.py <conv_data.csv> <problem> <output.png>
"""
import csv
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

COLORS = {"euler": "tab:red", "rk4": "tab:orange", "cvodes_bdf": "tab:blue", "cvodes_adams": "tab:green"}


def slope(xs, ys, points=3):
    """Least-squares slope of log y against log x over the `points` smallest x (as the study)."""
    pts = [(math.log(x), math.log(y)) for x, y in sorted(zip(xs, ys))[:points] if y > 0]
    if len(pts) < 2:
        return float("nan")
    n = len(pts)
    sx = sum(p[0] for p in pts)
    sy = sum(p[1] for p in pts)
    sxx = sum(p[0] ** 2 for p in pts)
    sxy = sum(p[0] * p[1] for p in pts)
    return (n * sxy - sx * sy) / (n * sxx - sx * sx)


def main(csv_path, problem, png_path):
    data = defaultdict(lambda: defaultdict(list))
    grid = {}  # rk4 on the tolerance study's grid
    with open(csv_path) as f:
        for row in csv.DictReader(f):
            if row["problem"] != problem:
                continue
            if row["setting_kind"] == "grid":
                grid = {k: float(row[k]) for k in ("setting", "J", "error", "wall_time")}
                continue
            d = data[row["integrator"]]
            d["kind"] = row["setting_kind"]
            for key in ("setting", "error", "wall_time"):
                d[key].append(float(row[key]))
    fig, axes = plt.subplots(1, 4, figsize=(18, 4))
    for name, d in data.items():
        err = [max(e, 1e-16) for e in d["error"]]
        ax = axes[0] if d["kind"] == "step" else axes[1]
        ax.loglog(
            d["setting"],
            err,
            "o-",
            color=COLORS.get(name),
            label=f"{name} (slope {slope(d['setting'], d['error']):.2f})",
        )
        axes[2].loglog(d["wall_time"], err, "o-", color=COLORS.get(name), label=name)
    if grid:
        target = 1e-6 * abs(grid["J"])  # |J_ref| to 1e-6 relative, as good as the study's
        for name, d in data.items():
            if d["kind"] != "step":
                axes[3].loglog(
                    d["wall_time"],
                    [max(e, 1e-16) for e in d["error"]],
                    "o-",
                    color=COLORS.get(name),
                    label=f"{name} (rtol sweep)",
                )
        axes[3].loglog(
            [grid["wall_time"]],
            [max(grid["error"], 1e-16)],
            "s",
            ms=9,
            color=COLORS["rk4"],
            label=f"rk4, step {grid['setting']:g}",
        )
        axes[3].axhline(target, color="k", ls="--", lw=1, label="1e-6 |J_ref|")
        axes[3].set_xlabel("wall time per solve [s]")
        bdf = data.get("cvodes_bdf", {})
        passing = [t for e, t in zip(bdf.get("error", []), bdf.get("wall_time", [])) if e <= target]
        ratio = f"cvodes_bdf/rk4 = {min(passing) / grid['wall_time']:.1f}x" if passing else "cvodes_bdf misses 1e-6"
        axes[3].set_title(f"one grid (step {grid['setting']:g}) vs its exact-flow J*: {ratio}", fontsize=9)
    axes[0].set_xlabel("step h [s]")
    axes[0].set_title("fixed step: error of J* vs h")
    axes[1].set_xlabel("rtol (atol = rtol/100)")
    axes[1].set_title("CVODES on a fixed grid: error vs tolerance")
    axes[2].set_xlabel("wall time per solve [s]")
    axes[2].set_title("work-precision")
    for ax in axes:
        ax.set_ylabel("|J* - J*_ref|")
        ax.grid(alpha=0.3, which="both")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.suptitle(f"Convergence: {problem}")
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
