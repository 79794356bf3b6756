"""The stiff study's words (studies/stiff_servo.cc writes the numbers): the notes on its ids,
written from the numbers of its own result file (report.py calls add_notes on the run's file
before it merges it), and its section of the report: which integrator wins where on the servo
joint, the benchmark at matched accuracy, the fast-servo brachiation and the time optimization
with radau5, from the stiff.* ids of the result file."""
from report_format import META_KEYS, fmt, format_number, is_number

STIFF_LEVELS = ("1e_4", "1e_6", "1e_8")


def _level(tag):
    """The accuracy level an id's tag names: 1e_6 -> "1e-06" (as the study's FormatNumber)."""
    return format_number(float(tag.replace("_", "-")))


def _alpha_h(tag):
    """The alpha h an id's tag names: ah0p1 -> "0.1" (the tag is the study's FormatNumber)."""
    return tag[len("ah") :].replace("p", ".")


def add_notes(r):
    """Adds the "note" of the stiff ids the notes explain to the result file r (a dict of id ->
    entry), in place; for every id the run wrote."""

    def note(rid, text):
        if rid in r:
            r[rid]["note"] = text

    timing = r["stiff.solve_timing"]["all"]
    for rid in sorted(r):
        parts = rid.split(".")
        if len(parts) < 3:
            continue
        if parts[1].startswith("servo_") and parts[2] == "sweep":
            note(
                rid,
                "per configuration: |J* - J_ref| / J_ref against the exact ZOH optimum, the wall time of "
                "the iLQR solve from zero controls (fastest of %d repeats or more, up to 20, until 0.1 s of "
                "them; none after %s s of them), its iterations and termination; fixed-step: also "
                "|J* - J_disc| / J_disc against the integrator's own discrete optimum"
                % (timing["repeats"], format_number(timing["max_repeat_seconds"])),
            )
        elif parts[1].startswith("servo_") and parts[2] == "unstable_substeps":
            note(rid, "substeps the explicit integrator refused (its step past the stability bound)")
        elif parts[1].startswith("servo_") and parts[2].startswith("cheapest_"):
            note(
                rid,
                "the cheapest configuration (wall time) with |J* - J_ref| <= "
                + _level(parts[2][len("cheapest_") :])
                + " J_ref that ends CONVERGENCE, overall (best) and per integrator (null: none of the "
                "sweep reached it); best_vs_*: its time over that integrator's cheapest",
            )
        elif parts[1] == "benchmark":
            alpha_tag, level_tag = parts[2][len("radau5_vs_rk4_") :].split("_", 1)
            target = r[rid]["target"]
            note(
                rid,
                "wall time of the cheapest radau5 over that of the cheapest rk4 (with substeps), both "
                "reaching |J* - J_ref| <= "
                + _level(level_tag)
                + " J_ref at alpha h "
                + _alpha_h(alpha_tag)
                + ", measured in the same run"
                + ("; the issue's target: at most " + format_number(target) if target is not None else "; no target"),
            )
        elif parts[1].startswith("brach_a") and parts[2] == "sweep":
            note(
                rid,
                "brachiation (the paper's model, Sec. IV-B) with the servo bandwidth "
                + parts[1][len("brach_a") :]
                + " rad/s (the paper's: 50), the individual problem at the paper's fixed times on a 10 ms "
                "grid, every solve once from the same start (the 50 rad/s optimum): |J* - J_ref| / J_ref "
                "against radau5 with 32 (128 above alpha h 5) sub-steps, wall time, iLQR iterations, "
                "whether every phase ended CONVERGENCE",
            )
        elif parts[1].startswith("brach_a") and parts[2] == "cheapest_1e_6":
            note(
                rid,
                "the cheapest radau5 and rk4 configuration (time per iLQR iteration) with "
                "|J* - J_ref| <= 1e-6 J_ref whose phases all converged; radau5_vs_rk4: the ratio of their "
                "times per iteration, radau5_vs_rk4_solve: of their whole solves (one solve each)",
            )
    note(
        "stiff.timeopt_radau5.termination",
        "how the time optimization with radau5 ended (stiff.timeopt_radau5.result)",
    )
    if "stiff.timeopt_radau5.result" in r:
        note(
            "stiff.timeopt_radau5.result",
            "TemporalOptimizer with radau5 on the servo problem at alpha h "
            + format_number(r["stiff.timeopt_radau5.result"]["radau5"]["alpha_h"])
            + " (at the initial durations: h = 0.01) with a unit time cost per phase, from tau = (1, 1) "
            "and zero controls",
        )
    note(
        "stiff.all_converged",
        "whether every solve of the integrator's sweeps (every alpha h, every setting it did not "
        "refuse) ended CONVERGENCE",
    )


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
        key=lambda name: float(_alpha_h(name[len("servo_") :])),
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
        alpha_h = _alpha_h(name[len("servo_") :])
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
