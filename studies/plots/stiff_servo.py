"""Work-precision figure of the stiff servo joint at one alpha h: wall time of the iLQR solve
against |J* - J_ref| / J_ref (the exact zero-order-hold optimum), one marker series per
integrator (fixed-step: along substeps; CVODES: along rtol), with the accuracy levels of the map.

Usage: stiff_servo.py <stiff_servo_data.csv> <alpha_h> <output.png>
"""
import csv
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

STYLE = {
    "euler": ("tab:red", "v"),
    "rk4": ("tab:orange", "o"),
    "radau5": ("tab:purple", "s"),
    "implicit_euler": ("tab:brown", "^"),
    "cvodes_bdf": ("tab:blue", "D"),
    "cvodes_adams": ("tab:green", "P"),
}
LEVELS = (1e-4, 1e-6, 1e-8)


def main(csv_path, alpha_h, png_path):
    series = defaultdict(list)
    with open(csv_path) as f:
        for row in csv.DictReader(f):
            if not math.isclose(float(row["alpha_h"]), float(alpha_h)) or row["termination"] == "FAILURE":
                continue
            error = float(row["relative_error"])
            # An error at roundoff is drawn at 1e-14 (log axis).
            name = row["integrator"]
            if float(row.get("substep_growth") or 1) != 1:
                name += f" growth {float(row['substep_growth']):g}"
            series[name].append(
                (
                    max(error, 1e-14),
                    float(row["wall_time"]),
                    row["substeps"] if float(row["rtol"]) == 0 else row["rtol"],
                )
            )
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for name, points in series.items():
        color, marker = STYLE.get(name.split(" ")[0], ("black", "x"))
        ax.loglog(
            [p[0] for p in points],
            [p[1] for p in points],
            marker=marker,
            color=color,
            label=name,
            linestyle="--" if " growth " in name else "-",
            linewidth=0.8,
        )
    for level in LEVELS:
        ax.axvline(level, color="gray", linestyle=":", linewidth=0.8)
    ax.set_xlabel("|J* - J_ref| / J_ref")
    ax.set_ylabel("wall time of the solve [s]")
    ax.set_title(f"servo joint, alpha h = {alpha_h}")
    ax.invert_xaxis()
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    main(*sys.argv[1:])
