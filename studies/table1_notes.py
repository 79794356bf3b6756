"""The Table I study's words (studies/table1_linear.cc writes the numbers): the notes on its
ids, written from the numbers of its own result file (report.py calls add_notes on the run's
file before it merges it), and the report's lines on what it adds beyond the paper."""
from report_format import fmt, format_number, format_vector, short, value_of


def percent(a, b):
    """|a - b| / |b| in percent, two decimals."""
    return "%.2f%%" % (100.0 * abs(a - b) / abs(b))


def worst(T, integrator):
    """The largest relative distance of an integrator's instants (an entry T of a .T id) from the
    paper's."""
    return max([0.0] + [abs(t - p) / p for t, p in zip(T[integrator], T["paper"])])


def add_notes(r):
    """Adds the "note" of the Table I ids the notes explain to the result file r (a dict of id ->
    entry), in place. The rows comparing the paper with Euler and cvodes_bdf get theirs only if
    both ran; ids the run did not write get none."""
    step = format_number(r["table1.step"]["all"])
    fixed = r["table1.complete_fixed.J"]
    both = "euler" in fixed and "cvodes_bdf" in fixed
    if both:
        for row in ("table1.ind_fixed", "table1.complete_fixed"):
            J = r[row + ".J"]
            euler, cvodes, paper = J["euler"], J["cvodes_bdf"], J["paper"]
            J["note"] = (
                "the paper's value is "
                + percent(paper, cvodes)
                + " from accurate integration (cvodes_bdf) and "
                + percent(paper, euler)
                + " from Euler at h = "
                + step
                + " s, whose O(h) bias is "
                + percent(euler, cvodes)
            )
        for row in ("table1.ind_timeopt", "table1.complete_timeopt"):
            T = r[row + ".T"]
            T["note"] = (
                "with accurate integration (cvodes_bdf) the paper's descent stops within %.1f%% of the "
                "paper's instants; on Euler at h = %g s (h grows with the phase) it stops %s"
                % (
                    100 * worst(T, "cvodes_bdf"),
                    r["table1.step"]["all"],
                    "elsewhere: Euler's J* landscape differs, and with no time cost nothing holds the phases short"
                    if worst(T, "euler") > 0.1
                    else "close by too",
                )
            )
    descent = r["table1.paper_descent"]["all"]
    for row in ("table1.ind_timeopt", "table1.complete_timeopt"):
        r[row + ".J"]["note"] = (
            "the paper's descent (28), eta = %g, stopped when an iteration lowers J by less than %g J; "
            "where it stops the gradient is not zero (see .gradient_norm): not an optimum"
            % (descent["learning_rate"], descent["function_tolerance"])
        )
    r["table1.complete_timeopt_lbfgs.J"]["note"] = (
        "Ceres L-BFGS with a Newton endgame from the same start: on accurate integration it "
        "converges to the stationary point of the discretized problem (table1.stationary_point); "
        "on Euler it runs off to T_1 of about 50 s, an artifact of Euler's energy gain "
        "(table1.euler_endpoint_accurate)"
    )
    r["table1.ind_timeopt_lbfgs.J"]["note"] = "Ceres L-BFGS with a Newton endgame, phase by phase from the same start"
    r["table1.complete_timeopt.J_at_paper_T"]["note"] = (
        "J* at the paper's own switch times (1.43, 2.65, 4.05): where its descent stopped; the "
        "gradient there (gradient_at_paper_T) is not zero, so this is not an optimum"
    )
    if "table1.euler_endpoint_accurate.J" in r:
        T = r["table1.complete_timeopt_lbfgs.T"]["euler"]
        r["table1.euler_endpoint_accurate.J"]["note"] = (
            "J* at Euler's L-BFGS endpoint T = "
            + format_vector(T)
            + " on Euler and on accurate integration (cvodes_bdf, same steps): explicit Euler "
            "at h = tau / n adds energy to the oscillators, which makes long phases look cheap"
        )
    if "table1.stationary_point.flat_direction_lowest" in r:
        lowest = r["table1.stationary_point.flat_direction_lowest"]["rk4"]
        r["table1.stationary_point.J"]["note"] = (
            "the stationary point of the discretized problem, where every exact descent from "
            "(1, 2, 3) stops; a shallow local minimum: along its flat direction (lengthen phase 1) "
            "J* falls again further out, to "
            + format_number(lowest["J"])
            + " at s = "
            + format_number(lowest["s"])
            + " s (table1_stationary.png, b)"
        )
    scan = r["table1.stationary_point.vs_steps"]["rk4"]
    first, last = scan[0], scan[-1]
    shrink = first["eigenvalues"][0] / last["eigenvalues"][0]
    ratio = format_number(last["steps_per_phase"] / first["steps_per_phase"])
    r["table1.stationary_point.vs_steps"]["note"] = (
        "smallest Hessian eigenvalue "
        + format_number(first["eigenvalues"][0])
        + " at "
        + str(first["steps_per_phase"])
        + " steps per phase, "
        + format_number(last["eigenvalues"][0])
        + " at "
        + str(last["steps_per_phase"])
        + ": it shrinks by "
        + format_number(shrink)
        + " for "
        + ratio
        + " times the steps (1/N would be "
        + ratio
        + "); its direction is 'lengthen phase 1', and in the continuous limit the point is an "
        "inflection, not a minimum"
    )


def beyond_the_paper(results):
    """The report's line on what Table I's row (4) is (none without table1.stationary_point)."""

    def v(rid, integrator="cvodes_bdf"):
        return fmt(value_of(results, rid, integrator))

    if "table1.stationary_point.T" not in results:
        return []
    return [
        "- **What Table I's row (4) is** (`table1.stationary_point.*`, `table1_stationary.png`): the "
        "discretized complete problem (100 steps a phase) has a stationary point at T = "
        f"{v('table1.stationary_point.T', 'rk4')}, J* = {v('table1.stationary_point.J', 'rk4')}, where "
        "L-BFGS with its Newton endgame ends on accurate integration "
        f"({v('table1.complete_timeopt_lbfgs.T')}, J = {v('table1.complete_timeopt_lbfgs.J')}, "
        f"{short(value_of(results, 'table1.complete_timeopt_lbfgs.termination', 'cvodes_bdf'))}). Its flat "
        "direction is 'lengthen phase 1' and its smallest Hessian eigenvalue falls like 1/N with the "
        "steps: in continuous time the point is an inflection. The paper's (1.43, 2.65, 4.05) is where "
        "its gradient descent stops (gradient there: "
        f"{v('table1.complete_timeopt.gradient_at_paper_T')}). Euler's L-BFGS runs off to T = "
        f"{v('table1.complete_timeopt_lbfgs.T', 'euler')}: an artifact of Euler's energy gain, J* there "
        f"is {v('table1.euler_endpoint_accurate.J', 'euler')} on Euler but "
        f"{v('table1.euler_endpoint_accurate.J')} on accurate integration."
    ]
