"""The stiff study's section of the report (studies/stiff_servo.cc writes the numbers): which
integrator wins where on the servo joint, the benchmark at matched accuracy, the fast-servo
brachiation and the time optimization with radau5, from the stiff.* ids of the result file."""
from report_format import fmt, is_number

META_KEYS = ("paper", "note")

STIFF_LEVELS = ("1e_4", "1e_6", "1e_8")


def _setting(point):
    if "rtol" in point:
        return f"{point['integrator']} rtol {fmt(point['rtol'])}"
    growth = point.get("substep_growth")
    return f"{point['integrator']} x{point['substeps']}" + (f" growth {fmt(growth)}" if growth else "")


def _ratio(point, other):
    if not isinstance(point, dict) or not isinstance(other, dict) or not other.get("wall_time"):
        return "-"
    return f"{point['wall_time'] / other['wall_time']:.3g}"


def which_integrator(results):
    """Problem -> the cheapest integrator to each accuracy, with its time against the cheapest rk4
    and cvodes_bdf that reach it (stiff.servo_*.cheapest_*)."""
    problems = sorted(
        {rid.split(".")[1] for rid in results if rid.startswith("stiff.servo_")},
        key=lambda name: float(name[len("servo_ah") :].replace("p", ".")),
    )
    if not problems:
        return []
    lines = [
        "Which integrator wins where (`stiff.servo_*.cheapest_*`, Figs. `stiff_servo_*.png`): the "
        "servo joint (`models/servo_joint.h`, h = 0.01) at each alpha h, the cheapest configuration "
        "(wall time of the iLQR solve from zero controls) whose J* is within the accuracy of the exact "
        "zero-order-hold optimum; x k: k substeps (growth r: each sub-step r times the one before, "
        "IntegratorOptions::substep_growth). Columns /rk4 and /bdf: its time over the cheapest "
        "rk4 and cvodes_bdf reaching the same accuracy (- : that one reaches it nowhere in the sweep).",
        "",
        "| problem | accuracy | cheapest | wall time [s] | /rk4 | /bdf | cheapest rk4 | cheapest cvodes_bdf |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in problems:
        alpha_h = name[len("servo_ah") :].replace("p", ".")
        for level in STIFF_LEVELS:
            entry = results.get(f"stiff.{name}.cheapest_{level}")
            if not entry:
                continue
            best, rk4, bdf = entry.get("best"), entry.get("rk4"), entry.get("cvodes_bdf")
            lines.append(
                f"| alpha h = {alpha_h} | {level.replace('_', '-')} | "
                f"{_setting(best) if isinstance(best, dict) else 'none'} | "
                f"{fmt(best['wall_time']) if isinstance(best, dict) else '-'} | "
                f"{_ratio(best, rk4)} | {_ratio(best, bdf)} | "
                f"{_setting(rk4) if isinstance(rk4, dict) else '-'} | "
                f"{_setting(bdf) if isinstance(bdf, dict) else '-'} |"
            )
    benchmarks = []
    for rid in sorted(r for r in results if r.startswith("stiff.benchmark.")):
        entry = results[rid]
        ratio, target = entry.get("radau5"), entry.get("target")
        text = f"`{rid.split('.')[-1]}` {fmt(ratio)}"
        if is_number(target):
            text += f" (target <= {fmt(target)}: {'met' if entry.get('met') else 'not met'})"
        benchmarks.append(text)
    if benchmarks:
        lines += [
            "",
            "Benchmark, radau5 over rk4 at matched accuracy, one run (`stiff.benchmark.*`): "
            + "; ".join(benchmarks)
            + ".",
        ]
    brach = sorted(
        (rid for rid in results if rid.startswith("stiff.brach_a") and rid.endswith(".reference")),
        key=lambda rid: float(rid.split(".")[1][len("brach_a") :]),
    )
    if brach:
        lines += [
            "",
            "Brachiation with faster servos (`stiff.brach_a*`): the paper's model (Sec. IV-B) with its "
            "servo bandwidth raised from 50 rad/s, the individual problem at the paper's times on a 10 ms "
            "grid, every solve from the same start (the 50 rad/s optimum, carried over by radau5 x1 to the "
            "faster ones); J_ref by radau5 with K equal sub-steps, K = 32 up to alpha h 5 and 128 above "
            "(uncertainty: against K / 2). The cheapest rk4 and radau5 to 1e-6 by time per iLQR "
            "iteration (the iteration counts from a shared start measure the path, not the integrator).",
            "",
            "| servo bandwidth [rad/s] | alpha h | J_ref | uncertainty | cheapest rk4 | cheapest radau5 | "
            "radau5/rk4 per iteration | whole solves |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for rid in brach:
            name = rid.split(".")[1]
            ref = results[rid].get("radau5", {})
            cheap = results.get(f"stiff.{name}.cheapest_1e_6", {})
            rk4, radau = cheap.get("rk4"), cheap.get("radau5")
            lines.append(
                f"| {name[len('brach_a'):]} | {fmt(ref.get('alpha_h'))} | {fmt(ref.get('J'))} | "
                f"{fmt(ref.get('uncertainty'))} | "
                f"{_setting(rk4) if isinstance(rk4, dict) else 'none'} | "
                f"{_setting(radau) if isinstance(radau, dict) else 'none'} | "
                f"{fmt(cheap.get('radau5_vs_rk4'))} | {fmt(cheap.get('radau5_vs_rk4_solve'))} |"
            )
    t = results.get("stiff.timeopt_radau5.result", {}).get("radau5")
    if isinstance(t, dict):
        lines += [
            "",
            f"Time optimization with radau5 at alpha h = {fmt(t.get('alpha_h'))} "
            f"(`stiff.timeopt_radau5.*`): {t.get('termination')}, tau = {fmt(t.get('durations'))}, "
            f"J* = {fmt(t.get('J'))}, {t.get('outer_iterations')} outer iterations.",
        ]
    converged = results.get("stiff.all_converged", {})
    if converged:
        lines += [
            "",
            "Every solve ended CONVERGENCE (`stiff.all_converged`): "
            + ", ".join(f"{k} {fmt(v)}" for k, v in converged.items() if k not in META_KEYS)
            + ".",
        ]
    return lines
