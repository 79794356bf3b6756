"""Fig. 4 of the paper: (a) the movement of the complete, time-optimized solution over the four
bars as a stick-figure sequence; (b) joint angles q1, q2 and servo positions qm1, qm2 of both
cases (thick blue: complete optimization with time optimization; thin gray: individual
optimization at the fixed times), switch instants marked by vertical lines.

Usage: fig4_brachiation.py <brachiation_trajectories.csv> <output.png> <integrator> [<output.png> <integrator> ...]
(one figure per integrator; several in one call save the interpreter's start-up)
"""
import csv
import sys
from collections import defaultdict

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

COLUMNS = (
    "phase",
    "t",
    "q1",
    "q2",
    "qm1",
    "qm2",
    "u1",
    "u2",
    "F",
    "cum_running",
    "bar_x",
    "target_x",
    "elbow_x",
    "elbow_y",
    "gripper_x",
    "gripper_y",
)
STYLE = {
    "complete_timeopt": dict(color="tab:blue", lw=2.2, label="complete, time-optimized"),
    "ind_fixed": dict(color="0.55", lw=1.0, label="individual, fixed times"),
}
STICK_INTERVAL = 0.08  # s between drawn postures


def load(path, integrator):
    series = defaultdict(lambda: defaultdict(list))
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["integrator"] != integrator:
                continue
            for name in COLUMNS:
                series[row["case"]][name].append(float(row[name]))
    return {case: {k: np.array(v) for k, v in s.items()} for case, s in series.items()}


def switch_times(s):
    """T_1..T_K (the first row of each new phase) and T_f."""
    phase = s["phase"]
    starts = [s["t"][i] for i in range(1, len(phase)) if phase[i] != phase[i - 1]]
    return starts, s["t"][-1]


def draw_sticks(ax, s):
    """Postures every STICK_INTERVAL (and the last of each phase, thick), gripper paths, bars."""
    cmap = plt.get_cmap("viridis")
    t_end = s["t"][-1]
    next_sample = 0.0
    n = len(s["t"])
    for i in range(n):
        last_of_phase = i + 1 == n or s["phase"][i + 1] != s["phase"][i]
        sample = s["t"][i] + 1e-9 >= next_sample
        if not (sample or last_of_phase):
            continue
        if sample:
            next_sample += STICK_INTERVAL
        color = cmap(s["t"][i] / t_end)
        xs = [s["bar_x"][i], s["elbow_x"][i], s["gripper_x"][i]]
        ys = [0.0, s["elbow_y"][i], s["gripper_y"][i]]
        ax.plot(
            xs,
            ys,
            "-",
            color=color,
            lw=2.8 if last_of_phase else 1.0,
            alpha=1.0 if last_of_phase else 0.75,
            solid_capstyle="round",
        )
        ax.plot(xs[1], ys[1], "o", color=color, ms=2.5)
    for p in np.unique(s["phase"]):
        m = s["phase"] == p
        ax.plot(s["gripper_x"][m], s["gripper_y"][m], ":", color="0.3", lw=0.8)
    bars = sorted(set(np.round(np.concatenate([s["bar_x"], s["target_x"]]), 9)))
    ax.plot(bars, np.zeros(len(bars)), "ks", ms=7, label="bars")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.25)
    return plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, t_end))


def main(csv_path, png_path, integrator):
    series = load(csv_path, integrator)
    if "complete_timeopt" not in series:
        sys.exit(f"no complete_timeopt rows for integrator {integrator} in {csv_path}")
    fig = plt.figure(figsize=(13, 10.5))
    grid = fig.add_gridspec(3, 2, height_ratios=[1.25, 1, 1], hspace=0.38, wspace=0.18, top=0.93)
    ax_stick = fig.add_subplot(grid[0, :])
    complete = series["complete_timeopt"]
    sm = draw_sticks(ax_stick, complete)
    T, Tf = switch_times(complete)
    ax_stick.plot(
        [complete["gripper_x"][-1]],
        [complete["gripper_y"][-1]],
        "s",
        mfc="none",
        mec="k",
        ms=9,
        label="gripper at $T_f$",
    )
    ax_stick.legend(loc="lower right", fontsize=8)
    cbar = fig.colorbar(sm, ax=ax_stick, fraction=0.025, pad=0.01)
    cbar.set_label("t [s]")
    ax_stick.set_title(
        f"(a) complete, time-optimized solution [{integrator}]: postures every "
        f"{STICK_INTERVAL * 1e3:.0f} ms, thick at each grasp; "
        f"T = ({', '.join(f'{t:.3f}' for t in T)}), $T_f$ = {Tf:.3f} s",
        fontsize=10,
    )

    panels = [
        ("q1", "$q_1$ [rad] (link 1 from the downward vertical)"),
        ("q2", "$q_2$ [rad] (elbow)"),
        ("qm1", "$q_{m1}$ [rad] (MACCEPA lever servo)"),
        ("qm2", "$q_{m2}$ [rad] (pretension servo)"),
    ]
    axes = [fig.add_subplot(grid[1 + i // 2, i % 2]) for i in range(4)]
    for case in ("ind_fixed", "complete_timeopt"):
        if case not in series:
            continue
        s = series[case]
        style = STYLE[case]
        T, Tf = switch_times(s)
        for ax, (name, _) in zip(axes, panels):
            first = True
            for p in np.unique(s["phase"]):
                m = s["phase"] == p
                ax.plot(
                    s["t"][m], s[name][m], color=style["color"], lw=style["lw"], label=style["label"] if first else None
                )
                first = False
            for t in T:
                ax.axvline(t, color=style["color"], ls="--" if case == "complete_timeopt" else ":", lw=0.9)
            ax.axvline(Tf, color=style["color"], ls="-", lw=0.6, alpha=0.6)
    for ax, (name, label) in zip(axes, panels):
        ax.set_title(label, fontsize=10)
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper left")
    fig.suptitle(
        "Brachiation (Fig. 4): switch instants dashed (complete) and dotted (individual); "
        "jumps at the switches are the change of coordinates to the new handhold",
        fontsize=11,
        y=0.975,
    )
    fig.savefig(png_path, dpi=110, bbox_inches="tight")


if __name__ == "__main__":
    if len(sys.argv) < 4 or len(sys.argv) % 2 != 0:
        sys.exit(__doc__)
    for png, integrator in zip(sys.argv[2::2], sys.argv[3::2]):
        main(sys.argv[1], png, integrator)
        plt.close("all")
