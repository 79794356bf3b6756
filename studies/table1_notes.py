"""The Table I study's lines of the report (studies/table1_linear.cc writes the numbers): what
it adds beyond the paper."""
from report_format import fmt, short, value_of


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
