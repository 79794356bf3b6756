"""Fig. 7 of the paper: the hopper's complete (time-optimized) feedback controller on the
event-based dynamics under two pushes (+150 N at 1.0 s, -250 N at 2.0 s, 0.05 s each).

  <figure>: (b) forward speed, body height, leg and hip angles; (c) u1 and u2, u3, u4; 0-6 s.
  <strip>:  (a) the movement as a stick-figure strip, 0.7-3.9 s (the paper's span).

Usage: fig7_hopper.py <fig7_hopper.csv> <hopper_events.csv> <figure.png> <strip.png> [<design> <label>]

  <design>: the feedback design whose runs to draw, the prefix of their run names in the CSV
            files ("" or one_cycle: the paper's controller; periodic, periodic_bryson: ours).
  <label>:  its name in the titles.
"""
import csv
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

PUSHES = [(1.0, 0.05, 150.0), (2.0, 0.05, -250.0)]  # start (s), duration (s), F_x (N) [PAPER]
STRIP_SPAN = (0.7, 3.9)  # Fig. 7(a) [PAPER]
BODY_HALF_LENGTH = 0.2  # drawing only (m)
STYLES = {"cvodes_bdf": dict(color="tab:blue", lw=1.3, ls="-"), "euler": dict(color="tab:orange", lw=1.0, ls="--")}
FIELDS = ["t", "mode", "x", "y", "th", "phi", "r", "xd", "yd", "thd", "phid", "rd", "u1", "u2", "u3", "u4"]


def load_runs(path, run):
    series = defaultdict(lambda: defaultdict(list))
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["run"] != run:
                continue
            s = series[row["integrator"]]
            for name in FIELDS:
                s[name].append(float(row[name]))
    return series


def load_events(path, run):
    events = defaultdict(list)
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["run"] == run:
                events[row["integrator"]].append((float(row["t"]), row["event"]))
    return events


def style(integrator):
    return dict(STYLES.get(integrator, dict(color="tab:green", lw=1.0, ls="-.")))


def shade_pushes(ax):
    for start, duration, force in PUSHES:
        ax.axvspan(start, start + duration, color="tab:red" if force < 0 else "tab:green", alpha=0.25, lw=0)


def step(ax, t, v, **kw):
    # The controls are held from each sample to the next; the last sample has none.
    pts = [(a, b) for a, b in zip(t, v) if not math.isnan(b)]
    if pts:
        ax.step([p[0] for p in pts], [p[1] for p in pts], where="post", **kw)


def figure(series, reference, png_path, label):
    """series: the time-optimized controller per integrator; reference: the complete controller at
    the passive durations (drawn in grey, the better-behaved one of the study's extra cases)."""
    fig, axes = plt.subplots(3, 2, figsize=(13, 8.5), sharex=True)
    t_end = 6.0
    runs = [(integrator, s, style(integrator), "complete, time-optimized") for integrator, s in sorted(series.items())]
    if reference:
        ref = "cvodes_bdf" if "cvodes_bdf" in reference else sorted(reference)[0]
        runs.append((ref, reference[ref], dict(color="0.55", lw=0.9, ls="-"), "complete, passive durations"))
    for integrator, s, st, what in runs:
        t = s["t"]
        fell = t[-1] < t_end - 1e-6
        legend = f"{what}, {integrator}" + (f" (falls at {t[-1]:.2f} s)" if fell else " (runs on)")
        axes[0, 0].plot(t, s["xd"], label=legend, **st)
        axes[1, 0].plot(t, s["y"], **st)
        axes[2, 0].plot(t, [math.degrees(v) for v in s["th"]], **st)
        phi_style = dict(st, lw=st["lw"] * 0.8, alpha=0.6, ls=":" if st["ls"] == "-" else "-.")
        axes[2, 0].plot(t, [math.degrees(v) for v in s["phi"]], **phi_style)
        step(axes[0, 1], t, s["u1"], **st)
        step(axes[1, 1], t, s["u3"], **st)
        step(axes[2, 1], t, s["u4"], **st)
        if fell:
            for ax in axes.flat:
                ax.axvline(t[-1], color=st["color"], lw=0.8, ls=":")
    # u2 on its own scale, beside u1.
    twin = axes[0, 1].twinx()
    for integrator, s, st, what in runs:
        color = "0.75" if st["color"] == "0.55" else ("tab:purple" if integrator == "cvodes_bdf" else "plum")
        step(twin, s["t"], s["u2"], **dict(st, color=color, lw=0.8))
    twin.set_ylabel("$u_2$ leg force [N] (purple)")
    axes[0, 0].set_ylabel(r"forward speed $\dot x$ [m/s]")
    axes[1, 0].set_ylabel("body height $y$ [m]")
    axes[2, 0].set_ylabel(r"leg $\theta$ (solid/dashed), hip $\phi$ (dotted) [deg]")
    axes[0, 1].set_ylabel("$u_1$ hip torque [N m]")
    axes[1, 1].set_ylabel("$u_3$ hip stiffness [N m/rad]")
    axes[2, 1].set_ylabel("$u_4$ leg stiffness [N/m]")
    for ax in axes.flat:
        shade_pushes(ax)
        ax.grid(alpha=0.3)
        ax.set_xlim(0, t_end)
    for ax in axes[2]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=8, loc="lower left")
    axes[0, 0].set_title("(b) state", fontsize=10)
    axes[0, 1].set_title("(c) commands", fontsize=10)
    fig.suptitle(
        f"Fig. 7: {label}, on event-based dynamics; pushes +150 N at 1.0 s (green), "
        "-250 N at 2.0 s (red), 0.05 s each",
        fontsize=11,
    )
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    plt.close(fig)


def strip(series, events, png_path, label):
    integrator = "cvodes_bdf" if "cvodes_bdf" in series else sorted(series)[0]
    s = series[integrator]
    t0, t1 = STRIP_SPAN
    t1 = min(t1, s["t"][-1])
    frames = []  # flight every 50 ms, the short stance every 20 ms
    next_t = {0: t0, 1: t0}
    for i, t in enumerate(s["t"]):
        mode = int(s["mode"][i])
        if t0 - 1e-9 <= t <= t1 + 1e-9 and t >= next_t[mode] - 1e-9:
            frames.append(i)
            next_t[0] = t + 0.05
            next_t[1] = t + 0.02
    xs = [s["x"][i] for i in frames]
    x_min, x_max = min(xs) - 0.45, max(xs) + 0.45
    fig, ax = plt.subplots(figsize=(max(7.0, 2.3 * (x_max - x_min)), 3.6))
    for i in frames:
        t, x, y, th, phi, r = (s[k][i] for k in ("t", "x", "y", "th", "phi", "r"))
        foot = (x + r * math.sin(th), y - r * math.cos(th))
        pushed = any(a <= t < a + d for a, d, _ in PUSHES)
        color = "tab:red" if pushed else ("0.1" if s["mode"][i] == 1 else "tab:blue")
        ax.plot([x, foot[0]], [y, foot[1]], color=color, lw=1.0, alpha=0.8)
        bx, by = BODY_HALF_LENGTH * math.cos(phi), BODY_HALF_LENGTH * math.sin(phi)
        ax.plot([x - bx, x + bx], [y - by, y + by], color=color, lw=2.4, alpha=0.8, solid_capstyle="round")
        ax.plot([x], [y], "o", color=color, ms=2.5)
    for t, kind in events.get(integrator, []):
        if kind == "touchdown" and t0 <= t <= t1:
            i = min(range(len(s["t"])), key=lambda k: abs(s["t"][k] - t))
            foot_x = s["x"][i] + s["r"][i] * math.sin(s["th"][i])
            ax.plot([foot_x], [0.0], "^", color="0.1", ms=6)
            ax.text(foot_x, -0.09, f"{t:.2f} s", ha="center", va="top", fontsize=7, color="0.3")
    for start, _, force in PUSHES:
        if not (t0 <= start <= t1):
            continue
        i = min(range(len(s["t"])), key=lambda k: abs(s["t"][k] - start))
        x, y = s["x"][i], s["y"][i]
        direction = 1 if force > 0 else -1
        ax.annotate(
            f"{force:+.0f} N at {start:.1f} s",
            xy=(x, y + 0.04),
            xytext=(x - direction * 0.5, y + 0.3),
            arrowprops=dict(arrowstyle="->", color="tab:red", lw=1.5),
            color="tab:red",
            fontsize=9,
            ha="center",
        )
    ax.axhline(0.0, color="0.4", lw=1.0)
    ax.set_xlim(x_min, x_max)
    ax.set_ylim(-0.2, 1.4)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fell = s["t"][-1] < 6.0 - 1e-6
    ax.set_title(
        f"Fig. 7(a): complete time-optimized cycle, {label} ({integrator}), {t0:.1f}-{t1:.2f} s"
        + (f", falls at {s['t'][-1]:.2f} s" if fell else "")
        + "\nblue: flight (every 50 ms), black: stance (every 20 ms), red: during a push; triangles: touchdowns",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    plt.close(fig)


def main(csv_path, events_path, png_path, strip_path, design="", label="one-cycle iLQR gains (the paper's)"):
    prefix = "" if design in ("", "one_cycle") else design + "_"
    series = load_runs(csv_path, prefix + "push_complete_timeopt")
    reference = load_runs(csv_path, prefix + "push_complete_fixed")
    events = load_events(events_path, prefix + "push_complete_timeopt")
    if not series:
        sys.exit(f"no run {prefix}push_complete_timeopt in {csv_path}")
    figure(series, reference, png_path, label)
    strip(series, events, strip_path, label)


if __name__ == "__main__":
    if len(sys.argv) not in (5, 7):
        sys.exit(__doc__)
    main(*sys.argv[1:])
