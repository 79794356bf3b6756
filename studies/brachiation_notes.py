"""The brachiation study's notes: one line of explanation on each of its main ids, written from
the numbers of the study's own result file (studies/brachiation.cc writes the numbers, among
them brach.J_ratio and brach.J_ratio_without_time_cost; the report the words). report.py calls
add_notes on the run's file before it merges it.

The integrators are named in the report's order (euler first, as the study runs them by
default: the adaptive ones are warm-started from euler's solution).
"""
from report_format import INTEGRATOR_ORDER, META_KEYS, format_number


def add_setup_notes(r):
    """The notes on the study's setup, from the settings it writes as results: the ASSUMED
    values, the CVODES tolerances, the strategy, the zero first guess, the wall time."""
    assumed = r["brach.assumed"]["all"]
    R1, via, guess = assumed["R1"], assumed["Q_Tj"], assumed["first_guess"]
    r["brach.assumed"]["note"] = (
        "ASSUMED (docs/models.md Sec. 2), not published: R1 = diag(%g, %g), R2 = %g, Q_Tj = Q_Tf = "
        "diag(%g, %g, %g, %g), w_T = %g, x0 = 0 (hanging at rest), nominal step %g s; first guess "
        "qm1 = %g sin(%g t), qm2 = %g for the swing-up, qm1 = qm1(0+) cos(pi t/tau), qm2 = qm2(0+) "
        "after"
        % (
            R1[0],
            R1[1],
            assumed["R2"],
            *via[:4],
            assumed["w_T"],
            assumed["nominal_step"],
            guess["A"],
            guess["omega"],
            guess["c"],
        )
    )
    tolerances = r["brach.cvodes_tolerances"]
    tolerances["note"] = (
        "rtol " + format_number(tolerances["all"]["rtol"]) + ", atol " + format_number(tolerances["all"]["atol"])
    )
    strategy = r["brach.strategy_settings"]["all"]
    if strategy["time_optimization"] == "gradient_descent":
        time_optimization = "the paper's gradient descent on beta (28), eta = " + format_number(
            strategy["learning_rate"]
        )
    else:
        time_optimization = "Ceres L-BFGS"
    r["brach.strategy"]["note"] = (
        "euler at "
        + format_number(strategy["fine_dt"])
        + " s; adaptive integrators on a "
        + format_number(strategy["coarse_dt"])
        + " s control grid, warm-started from the euler solution resampled; complete case started "
        "from the individual solution at the paper's times; time optimization by "
        + time_optimization
        + " (free final time), alternating with warm-started iLQR"
    )
    r["brach.zero_first_guess"][
        "note"
    ] = "the swing-up alone from u = 0 (hanging at rest): a stationary point of J, iLQR stops at once"
    r["brach.study_wall_time"]["note"] = (
        "the whole study (every integrator, figures excluded): %.1f s" % r["brach.study_wall_time"]["all"]
    )


def add_notes(r):
    """Adds the "note" of every main brachiation id and of the setup's ids to the result file r
    (a dict of id -> entry), in place."""
    add_setup_notes(r)
    ran = [k for k in r["brach.complete_timeopt.J"] if k not in META_KEYS]
    names = [n for n in INTEGRATOR_ORDER if n in ran] + [n for n in ran if n not in INTEGRATOR_ORDER]

    def value(rid, name):
        return r[rid][name]

    def per_integrator(text, separator=", "):
        return separator.join(name + text(name) for name in names)

    paper_ratio = r["brach.ind_fixed.J"]["paper"] / r["brach.complete_timeopt.J"]["paper"]
    ratios = per_integrator(lambda n: " %.2f" % value("brach.J_ratio", n))
    effort_ratios = per_integrator(lambda n: " %.2f" % value("brach.J_ratio_without_time_cost", n))
    tf = per_integrator(lambda n: " %.3f s" % value("brach.complete_timeopt.T", n)[-1])
    errors = per_integrator(lambda n: " %.1f mm" % value("brach.complete_timeopt.max_gripper_error_mm", n))

    r["brach.J_ratio"]["note"] = "J_ind_fixed / J_complete_timeopt; the paper's 94.65 / 33.10 = %.2f" % paper_ratio
    r["brach.J_ratio_without_time_cost"][
        "note"
    ] = "the same ratio without the time cost w_T T_1 (about 2 of each J here, with w_T = 1 ASSUMED)"
    weights = (
        "the cost weights are ASSUMED (docs/models.md Sec. 2; see brach.assumed), so absolute J is "
        "not comparable with the paper's; "
    )
    r["brach.complete_timeopt.J"]["note"] = (
        weights
        + "what must hold is the ratio J_ind_fixed / J_complete_timeopt: "
        + ratios
        + " (paper %.2f); without the time cost w_T T_1: " % paper_ratio
        + effort_ratios
    )
    r["brach.ind_fixed.J"]["note"] = (
        weights
        + "same fixed switch times as the paper; ratio to the complete solution "
        + ratios
        + " (paper %.2f)" % paper_ratio
    )
    paper_tf = r["brach.complete_timeopt.T"]["paper"][-1]
    r["brach.complete_timeopt.T"]["note"] = (
        "switch instants of the ASSUMED cost's local optimum from the paper's times: T_f "
        + tf
        + " (paper %.3f s)" % paper_tf
        + "; largest gripper error at a bar "
        + errors
    )
    r["brach.ind_fixed.T"]["note"] = "fixed by the task (the paper's times)"

    def start(n):
        tau = value("brach.complete_timeopt.start_durations", n)
        return " %.4f at durations (%.3f, %.3f, %.3f, %.3f)" % (
            value("brach.complete_timeopt.J_at_start_times", n),
            *tau[:4],
        )

    r["brach.complete_timeopt.J_at_start_times"]["note"] = (
        "J* of the complete optimization where the time optimization started (the paper's fixed times, "
        "or euler's optimized durations for a warm-started integrator): " + per_integrator(start, "; ")
    )
