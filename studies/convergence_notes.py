"""The convergence study's lines of the report (studies/convergence.cc writes the numbers):
what it adds beyond the paper."""
from report_format import fmt, is_number


def beyond_the_paper(results):
    """The report's lines on the convergence and work-precision ids (none if they are absent)."""
    lines = []
    if any(r.startswith("conv.") for r in results):
        biases = [
            (rid.split(".")[1], results[rid].get("euler"))
            for rid in sorted(results)
            if rid.startswith("conv.") and rid.endswith(".euler_bias_at_paper_step")
        ]
        biases = [f"{name} {100 * b:+.3g}%" for name, b in biases if is_number(b)]
        extra = f" Euler's relative error on J* at the paper's steps: {', '.join(biases)}." if biases else ""
        lines.append(
            "- **Convergence and work-precision** (`conv.*`, Figs. `conv_*.png`): how J*, the switch "
            "instants and dJ/dbeta converge with the step (euler, rk4) and the tolerance (CVODES), with "
            f"observed orders.{extra}"
        )
    ratios = [
        (rid.split(".")[-1], results[rid].get("cvodes_bdf"))
        for rid in sorted(results)
        if rid.startswith("conv.work_precision_ratio.")
    ]
    if ratios:
        shown = ", ".join(f"{name} {fmt(r)}x" if is_number(r) else f"{name} not reached" for name, r in ratios)
        text = (
            "- **Accurate integration at a price** (`conv.work_precision_ratio.*`): on the same grid, "
            "cvodes_bdf at its cheapest tolerance within 1e-6 |J_ref| costs, in wall time, "
            f"{shown} that of rk4 (target 3x)."
        )
        steps = {
            rid.split(".")[-1]: results[rid].get("cvodes_bdf")
            for rid in sorted(results)
            if rid.startswith("conv.work_precision_steps.")
        }
        steps = {name: s for name, s in steps.items() if isinstance(s, dict)}
        if steps:
            parts = [
                f"{name} {fmt(s['control_step_vs_rk4'])}x at rtol {fmt(s['rtol'])}: "
                f"{fmt(s['internal_steps_per_control_step'])} internal steps, each "
                f"{fmt(s['internal_step_vs_rk4_step'])}x a whole rk4 step"
                for name, s in steps.items()
            ]
            floor = min(s["internal_step_vs_rk4_step"] for s in steps.values())
            text += (
                " Where the time goes (`conv.work_precision_steps.*`, each control step taken "
                "again with derivatives): a cvodes_bdf control step costs " + "; ".join(parts) + ". "
                "Every control step restarts BDF at order 1 (u jumps there; "
                "`integrators/cvodes_integrator.cc`), and "
            )
            if floor > 3:
                text += (
                    "one internal step with its sensitivities already costs more than 3 rk4 steps "
                    f"(at least {fmt(floor)}x): the 3x target is out of reach for CVODES "
                    "restarted at every control step, whatever its tolerance."
                )
            else:
                text += f"one internal step costs as little as {fmt(floor)}x an rk4 step."
        lines.append(text)
    return lines
