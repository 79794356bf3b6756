"""Brachiation (Sec. IV-B): the ratio J_ind_fixed / J_complete_timeopt."""
import json
import os

import numpy as np

from report_format import fmt, is_number, share, spread
from sweep_statistics import distribution, fraction

from . import Model, Varied, multiphase as _mp, termination as _termination

REFERENCE = os.path.join(
    os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "paper", "reference.json"
)


def paper_value(rid):
    """A value the paper reports, from paper/reference.json."""
    with open(REFERENCE) as f:
        return json.load(f)[rid]["value"]


def paper_ratio():
    """The paper's J_ind_fixed / J_complete_timeopt (Sec. IV-B: 94.65 / 33.10)."""
    return paper_value("brach.ind_fixed.J") / paper_value("brach.complete_timeopt.J")


def _task():
    return _mp().BrachiationTaskParameters()


def run_brachiation(options, values):
    mp = _mp()
    parameters = mp.BrachiationParameters()
    task = mp.BrachiationTaskParameters()
    n = options["bars"]
    task.bar_distances = list(task.bar_distances)[:n]
    task.durations = list(task.durations)[:n]
    task.step = options["step"]
    task.R1 = np.asarray(values["R1"], dtype=float)
    task.R2 = float(values["R2"])
    task.via_weights = np.asarray(values["Q"], dtype=float)
    task.terminal_weights = np.asarray(values["Q"], dtype=float)
    task.time_weight = float(values["w_T"])
    problem = mp.make_brachiation_problem(parameters, task)
    integrator = mp.make_integrator(options["integrator"])
    settings = mp.BrachiationSolverSettings()
    ilqr = settings.ilqr
    ilqr.num_threads = 1
    ilqr.max_iterations = options["ilqr_iterations"]
    ilqr.function_tolerance = options["ilqr_tolerance"]
    lbfgs = options["temporal_method"] == "lbfgs"
    settings.temporal.method = mp.TemporalMethod.LBFGS if lbfgs else mp.TemporalMethod.GRADIENT_DESCENT
    settings.temporal.max_iterations = options["outer_iterations"]
    settings.temporal.learning_rate = options["learning_rate"]
    settings.min_duration = options["min_duration"]
    # The two ways of brachiation.cc: the individual one at the paper's fixed times from the
    # model's first guess, then the complete one with time optimization, warm-started from it.
    ways = mp.compare_methods(
        problem,
        integrator,
        ilqr,
        settings.time_optimization(problem.phase_count),
        mp.MethodComparisonOptions(
            complete_fixed=False,
            individual_timed=False,
            complete_timed_start=mp.TimedStart.INDIVIDUAL_FIXED,
            phase_guess=lambda sub, j: mp.brachiation_guess_controls(sub.phases[0], j, sub.initial_state),
        ),
    )
    if not ways.is_solution_usable():
        raise RuntimeError(ways.message)
    individual = ways.individual_fixed.solution
    summary, complete = ways.complete_timed.summary, ways.complete_timed.solution
    ind_errors = [1e3 * e for e in mp.brachiation_bar_errors(parameters, task, individual.combined.trajectory)]
    c_errors = [1e3 * e for e in mp.brachiation_bar_errors(parameters, task, complete.solution.trajectory)]
    tol = options["bar_tolerance_mm"]
    j_ind, j_c = float(individual.cost()), float(complete.solution.cost())
    return {
        "J_ratio": j_ind / j_c,
        "ind_fixed.J": j_ind,
        "complete.J": j_c,
        "ind_fixed.T": [float(v) for v in individual.problem.switch_times()],
        "complete.T": [float(v) for v in complete.problem.switch_times()],
        "ind_fixed.bars_reached": max(ind_errors) < tol,
        "complete.bars_reached": max(c_errors) < tol,
        "ind_fixed.max_gripper_error_mm": max(ind_errors),
        "complete.max_gripper_error_mm": max(c_errors),
        "complete.termination": _termination(summary),
    }


class Brachiation(Model):
    varied = {
        "R1": Varied(lambda: list(_task().R1), "running cost on the servo commands, diagonal"),
        "R2": Varied(lambda: _task().R2, "running cost on the spring tension F^2"),
        "Q": Varied(lambda: list(_task().via_weights), "Q_Tj = Q_Tf on [r, rdot] at every bar, diagonal"),
        "w_T": Varied(lambda: _task().time_weight, "time cost w_T on T_1"),
    }
    quantities = (
        "J_ratio",
        "ind_fixed.J",
        "complete.J",
        "ind_fixed.T",
        "complete.T",
        "ind_fixed.bars_reached",
        "complete.bars_reached",
        "ind_fixed.max_gripper_error_mm",
        "complete.max_gripper_error_mm",
        "complete.termination",
    )
    integrators = ("euler", "rk4", "cvodes_bdf", "cvodes_adams")

    def default_options(self):
        settings = _mp().BrachiationSolverSettings()
        lbfgs = settings.temporal.method == _mp().TemporalMethod.LBFGS
        return {
            "step": 1e-3,  # Euler's step (s), the C++ study's
            "bars": 4,  # the first n bars of the task (the paper: 4)
            # The model's settings, changed by a definition as brachiation.cc's command line does.
            "ilqr_iterations": settings.ilqr.max_iterations,
            "ilqr_tolerance": settings.ilqr.function_tolerance,
            "outer_iterations": settings.temporal.max_iterations,
            "temporal_method": "lbfgs" if lbfgs else "gradient_descent",
            "learning_rate": settings.temporal.learning_rate,
            "min_duration": settings.min_duration,  # lbfgs only
            "bar_tolerance_mm": 10.0,  # a bar is reached when the gripper ends within this
        }

    def run(self, options, values, index):
        return run_brachiation(options, values)

    def summarize(self, definition, results):
        r, o, d = results, {}, {}
        paper = definition.get("summary", {}).get("paper_ratio") or paper_ratio()
        if "J_ratio" in definition["record"]:
            d["J_ratio"] = distribution(x["J_ratio"] for x in r)
            o["J_ratio_above_1"] = fraction(r, lambda x: x["J_ratio"] > 1)
            o["J_ratio_at_least_paper"] = fraction(r, lambda x: x["J_ratio"] >= paper)
        for case in ("complete", "ind_fixed"):
            if f"{case}.bars_reached" in definition["record"]:
                o[f"{case}.every_bar_reached"] = fraction(r, lambda x, c=case: x[f"{c}.bars_reached"])
            if f"{case}.T" in definition["record"]:
                d[f"{case}.T_f"] = distribution(x[f"{case}.T"][-1] for x in r)
                d[f"{case}.T_1"] = distribution(x[f"{case}.T"][0] for x in r)
        return o, d, {"paper_ratio": paper}

    def histograms(self, definition):
        return [
            self.scatter_outcome(definition),
            ("complete.T_f", "complete, time opt.: T_f (s)", lambda s: s["result"]["complete.T"][-1]),
        ]

    def scatter_outcome(self, definition):
        return ("J_ratio", "J_ind_fixed / J_complete_timeopt", lambda s: s["result"]["J_ratio"])

    def scatter_colour(self, definition):
        return (lambda s: s["result"]["complete.bars_reached"]), "green: every bar reached"

    def mark_histogram(self, ax, summary):
        paper = summary["paper_ratio"]
        ax.axvline(paper, color="r", ls="--", label=f"paper {paper:.2f}")
        ax.axvline(1.0, color="k", ls=":", label="1")
        ax.legend(fontsize=8)

    def report_lines(self, summary, reference_value):
        o, d = summary.get("outcomes", {}), summary.get("distributions", {})
        ratio = summary.get("paper_ratio") or (
            reference_value("brach.ind_fixed.J") / reference_value("brach.complete_timeopt.J")
            if is_number(reference_value("brach.ind_fixed.J"))
            and is_number(reference_value("brach.complete_timeopt.J"))
            else float("nan")
        )
        return [
            f"- J_ind_fixed / J_complete_timeopt: median [quartiles] {spread(d.get('J_ratio'))} "
            f"against the paper's {ratio:.2f}",
            f"- ratio above 1 (time optimization pays): {share(o.get('J_ratio_above_1'))}; at "
            f"least the paper's {ratio:.2f}: {share(o.get('J_ratio_at_least_paper'))}",
            f"- every bar reached (gripper within 10 mm): complete {share(o.get('complete.every_bar_reached'))}, "
            f"individual {share(o.get('ind_fixed.every_bar_reached'))}",
            f"- complete, time opt.: T_f {spread(d.get('complete.T_f'))} s (paper "
            f"{fmt((reference_value('brach.complete_timeopt.T') or [None])[-1])})",
            "",
        ]
