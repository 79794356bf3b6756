"""Fig. 5 of the paper: the cumulative running cost, integral of u' R1 u + R2 F^2 dt, of the
complete, time-optimized solution (blue) and of the individual optimization at the fixed times
(gray), for every integrator in the data (Euler solid, others dashed), switch instants marked;
below, the MACCEPA spring tension F.

Usage: fig5_brachiation.py <brachiation_trajectories.csv> <output.png>
"""
import csv
import sys
from collections import defaultdict

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

CASES = {
    "complete_timeopt": dict(color="tab:blue", lw=2.2, label="complete, time-optimized"),
    "ind_fixed": dict(color="0.5", lw=1.3, label="individual, fixed times"),
}
DASHES = ["-", "--", "-.", ":"]


def load(path):
    series = defaultdict(lambda: defaultdict(list))
    integrators = []
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["integrator"] not in integrators:
                integrators.append(row["integrator"])
            key = (row["case"], row["integrator"])
            for name in ("phase", "t", "F", "cum_running"):
                series[key][name].append(float(row[name]))
    return {k: {n: np.array(v) for n, v in s.items()} for k, s in series.items()}, integrators


def main(csv_path, png_path):
    series, integrators = load(csv_path)
    fig, (ax, ax_f) = plt.subplots(2, 1, figsize=(10, 7.5), sharex=True, gridspec_kw=dict(height_ratios=[2, 1]))
    for case, style in CASES.items():
        for i, integrator in enumerate(integrators):
            s = series.get((case, integrator))
            if s is None:
                continue
            ls = DASHES[i % len(DASHES)]
            label = f"{style['label']} [{integrator}]: {s['cum_running'][-1]:.3f} at {s['t'][-1]:.3f} s"
            ax.plot(s["t"], s["cum_running"], ls, color=style["color"], lw=style["lw"], label=label)
            for p in np.unique(s["phase"]):
                m = s["phase"] == p
                ax_f.plot(s["t"][m], s["F"][m], ls, color=style["color"], lw=style["lw"] * 0.7)
            phase = s["phase"]
            switches = [s["t"][k] for k in range(1, len(phase)) if phase[k] != phase[k - 1]]
            if i == 0:
                for t in switches:
                    for a in (ax, ax_f):
                        a.axvline(t, color=style["color"], ls=":", lw=0.9)
    ax.set_ylabel("cumulative running cost")
    ax.set_title(
        "Brachiation (Fig. 5): cumulative running cost $\\int (u^T R_1 u + R_2 F^2)\\,dt$; " "switch instants dotted",
        fontsize=11,
    )
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    ax_f.set_ylabel("spring tension F [N]")
    ax_f.set_xlabel("t [s]")
    ax_f.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
