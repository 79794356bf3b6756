"""The convergence study's words (studies/convergence.cc writes the numbers): the notes on its
ids, written from the numbers of its own result file (report.py calls add_notes on the run's
file before it merges it), and the report's lines on what it adds beyond the paper."""
from report_format import fmt, format_number, is_number

# The accuracy of J* the work-precision ratio asks of cvodes_bdf, relative to |J_ref|
# (kWorkPrecisionTarget of studies/convergence.cc).
WORK_PRECISION_TARGET = 1e-6


def problems(r, suffix):
    """The problems with an id conv.<problem><suffix>, sorted."""
    return sorted(rid[len("conv.") : -len(suffix)] for rid in r if rid.startswith("conv.") and rid.endswith(suffix))


def add_notes(r):
    """Adds the "note" of the convergence ids the notes explain to the result file r (a dict of
    id -> entry), in place; for every problem the run studied."""
    for name in problems(r, ".euler_bias_at_paper_step"):
        bias = r["conv." + name + ".euler_bias_at_paper_step"]
        bias["note"] = (
            "relative error of Euler's J* at the paper's step "
            + format_number(bias["paper_step"])
            + " s against the continuous-time reference"
        )
    for rid in sorted(r):
        if not rid.startswith("conv.work_precision_ratio."):
            continue
        name = rid[len("conv.work_precision_ratio.") :]
        point = r["conv.work_precision." + name]
        met, rk4 = point["cvodes_bdf"], point["rk4"]
        if met is not None:
            note = (
                "wall time of cvodes_bdf at rtol "
                + format_number(met["rtol"])
                + " (the cheapest of the sweep with |J* - J_ref| <= 1e-6 |J_ref|) over rk4's, both on "
                "the grid of step " + format_number(rk4["step"]) + " s (J_ref: cvodes_bdf at rtol 1e-12 on that grid)"
            )
        else:
            # The sweep point closest to J_ref (the first of equals), from the sweep's own errors.
            J_ref = r["conv." + name + ".reference"]["tolerance"]["J"]
            errors = r["conv." + name + ".J_error"]["cvodes_bdf"]
            closest = min(range(len(errors)), key=lambda i: errors[i])
            note = (
                "cvodes_bdf reached 1e-6 |J_ref| at no tolerance of the sweep (closest: "
                + format_number(errors[closest] / abs(J_ref))
                + " at rtol "
                + format_number(r["conv." + name + ".settings"]["cvodes_bdf"][closest])
                + ")"
            )
        if rk4["relative_error"] > WORK_PRECISION_TARGET:
            note += "; rk4 on this grid misses 1e-6 |J_ref| (" + format_number(rk4["relative_error"]) + ")"
        r[rid]["note"] = note
    for rid in sorted(r):
        if rid.startswith("conv.work_precision_steps."):
            r[rid]["note"] = (
                "each control step of the solution at that rtol taken again with derivatives by "
                "cvodes_bdf and by rk4: CVODES internal steps per control step (each control step "
                "restarts it at order 1: u jumps there), and wall time against rk4's"
            )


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
