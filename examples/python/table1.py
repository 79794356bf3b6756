#!/usr/bin/env python3
"""Table I of the paper from Python: the linear switching system's four cases.

  (1) individual, fixed times      (2) individual, time optimization
  (3) complete, fixed times        (4) complete, time optimization

as studies/table1_linear.cc computes them (the time-optimized rows by the paper's gradient
descent (28), eta = 3e-3, stopped when an iteration lowers J by less than 1e-6 J), printed as a
table beside the paper's values, and one figure: x1 and u of the complete movement at fixed and
at optimized times.

    PYTHONPATH=build/python python3 examples/python/table1.py [--quick] [--figure table1.png]
"""
import argparse
import json
import pathlib

import matplotlib

matplotlib.use("Agg")  # a file, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import multiphase as mp  # noqa: E402

ROWS = ["ind_fixed", "ind_timeopt", "complete_fixed", "complete_timeopt"]
TITLES = {
    "ind_fixed": "(1) individual, fixed",
    "ind_timeopt": "(2) individual, time opt.",
    "complete_fixed": "(3) complete, fixed",
    "complete_timeopt": "(4) complete, time opt.",
}


def paper_values():
    """The paper's Table I from paper/reference.json, if this is a checkout of the repository."""
    path = pathlib.Path(__file__).resolve().parents[2] / "paper" / "reference.json"
    if not path.exists():
        return {}
    reference = json.loads(path.read_text())
    return {row: reference.get(f"table1.{row}.J", {}).get("value") for row in ROWS}


def solve_rows(integrator_name, problem, descent_iterations):
    """The four rows on one integrator: {row: (switch times, J, trajectory or None)}."""
    integrator = mp.make_integrator(integrator_name)
    settings = mp.LinearSwitchingSolverSettings()  # the C++ study's (models/linear_switching.h)
    ilqr = mp.HybridIlqr(integrator, settings.ilqr)
    options = settings.time_optimization(mp.TemporalMethod.GRADIENT_DESCENT)
    options.max_iterations = descent_iterations
    descent = mp.TemporalOptimizer(integrator, options)
    rows = {}
    individual = mp.solve_individually(problem, ilqr)
    rows["ind_fixed"] = (problem.switch_times(), individual.cost(), None)
    _, individual = mp.solve_individually_timed(problem, descent)
    rows["ind_timeopt"] = (individual.problem.switch_times(), individual.cost(), None)
    summary, fixed = ilqr.solve(problem)
    if not summary.is_solution_usable():
        raise RuntimeError(summary.brief_report())
    rows["complete_fixed"] = (problem.switch_times(), fixed.cost(), (problem, fixed.trajectory))
    summary, timed = descent.solve(problem)
    if not summary.is_solution_usable():
        raise RuntimeError(summary.brief_report())
    rows["complete_timeopt"] = (
        timed.problem.switch_times(),
        timed.solution.cost(),
        (timed.problem, timed.solution.trajectory),
    )
    return rows


def phase_times(problem):
    """The time of every state of every phase (T_j + k h_j), for plotting."""
    starts = np.concatenate([[problem.initial_time], problem.switch_times()[:-1]])
    return [t0 + phase.step_length * np.arange(phase.steps + 1) for t0, phase in zip(starts, problem.phases)]


def plot(rows, integrator_name, path):
    figure, (ax_x, ax_u) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    for row, style in (("complete_fixed", "--"), ("complete_timeopt", "-")):
        problem, trajectory = rows[row][2]
        for j, (t, phase) in enumerate(zip(phase_times(problem), trajectory.phases)):
            label = TITLES[row] if j == 0 else None
            ax_x.plot(t, phase.x[:, 0], style, color=f"C{j}", label=label)
            ax_u.step(t[:-1], phase.u[:, 0], style, where="post", color=f"C{j}")
        for T in problem.switch_times()[:-1]:
            ax_x.axvline(T, linestyle=style, color="0.6", linewidth=0.8)
    ax_x.plot([], [], "o", color="k", label="via and final targets of x1")
    problem = rows["complete_timeopt"][2][0]
    targets = [2.0, 5.0, -5.0]  # x1 at T_1-, T_2- and T_f (linear_switching.h)
    ax_x.plot(problem.switch_times(), targets, "o", color="k")
    ax_x.set_ylabel("x1")
    ax_u.set_ylabel("u")
    ax_u.set_xlabel("t [s] (colours: phases 1-3)")
    ax_x.legend(fontsize=8)
    ax_x.set_title(f"Table I, complete movement ({integrator_name})")
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--integrator",
        action="append",
        help="euler, rk4, cvodes_bdf, cvodes_adams (repeatable; default: euler " "and cvodes_bdf)",
    )
    parser.add_argument(
        "--quick", action="store_true", help="step 0.05 s and 40 descent iterations (the test suite's run)"
    )
    parser.add_argument("--figure", default="table1.png", help="where to write the figure")
    args = parser.parse_args()
    integrators = args.integrator or ["euler", "cvodes_bdf"]
    step = 0.05 if args.quick else 0.01  # 0.01 s: the study's step (ASSUMED, not in the paper)
    problem = mp.make_linear_switching_problem(mp.LinearSwitchingParameters(step=step))
    paper = paper_values()

    print(f"Table I: linear switching system (step {step} s)")
    print(f"{'case':28s} {'integrator':12s} {'(T_1, T_2, T_f)':26s} {'J':>9s} {'paper J':>8s}")
    results = {}
    for name in integrators:
        results[name] = solve_rows(name, problem, 40 if args.quick else 3000)
        for row in ROWS:
            T, J, _ = results[name][row]
            times = "(" + ", ".join(f"{t:.3f}" for t in T) + ")"
            reported = paper.get(row)
            print(
                f"{TITLES[row]:28s} {name:12s} {times:26s} {J:9.4f} " f"{reported if reported is not None else '-':>8}"
            )
    pathlib.Path(args.figure).parent.mkdir(parents=True, exist_ok=True)
    plot(results[integrators[-1]], integrators[-1], args.figure)
    print(f"figure: {args.figure}")


if __name__ == "__main__":
    main()
