"""Fig. 2 of the paper: x1 (via points and target marked), x2 and u of the linear switching system.

Usage: fig2_linear.py <fig2_linear.csv> <output.png>
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

VIA = [2.0, 5.0]  # x1 targets at T_1-, T_2- [PAPER]
TARGET = (-5.0, 0.0)  # x(T_f) target [PAPER]


def load(path):
    series = defaultdict(lambda: defaultdict(list))
    with open(path) as f:
        for row in csv.DictReader(f):
            key = (row["case"], row["integrator"])
            for name in ("phase", "t", "x1", "x2", "u"):
                series[key][name].append(float(row[name]))
    return series


def switch_times(s):
    times = []
    for i in range(1, len(s["phase"])):
        if s["phase"][i] != s["phase"][i - 1]:
            times.append(s["t"][i])
    return times + [s["t"][-1]]


def main(csv_path, png_path):
    series = load(csv_path)
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    styles = {
        "complete_fixed": dict(color="0.6", lw=1.0, label="complete, fixed times (1, 2, 3)"),
        "complete_timeopt": dict(color="tab:blue", lw=2.0, label="complete, time optimization"),
    }
    for (case, integrator), s in sorted(series.items()):
        style = dict(styles[case])
        style["label"] += f" [{integrator}]"
        T = switch_times(s)
        axes[0].plot(s["t"], s["x1"], **style)
        axes[1].plot(s["t"], s["x2"], **style)
        axes[2].step(s["t"], s["u"], where="post", **style)
        for ax in axes:
            for t in T[:-1]:
                ax.axvline(t, color=style["color"], ls=":", lw=0.8)
        axes[0].plot(T[:2], VIA, "o", mfc="none", mec=style["color"], ms=9)
        axes[0].plot([T[2]], [TARGET[0]], "o", mfc="none", mec=style["color"], ms=9)
        axes[1].plot([T[2]], [TARGET[1]], "o", mfc="none", mec=style["color"], ms=9)
    for ax, label in zip(axes, ["position $x_1$", "velocity $x_2$", "control $u$"]):
        ax.set_xlabel("time [s]")
        ax.set_title(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("Linear switching system (Fig. 2): via points and target circled, switches dotted")
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
