"""The hopper study's notes: one line of explanation on each of the paper's hopper ids, written
from the numbers of the study's own result file (studies/hopper.cc writes the numbers, the
report the words). report.py calls add_notes on a hopper run's file before it renames a
variant's ids, so that hopper_qtf100 gets the same notes on its own numbers.

The integrators are named cvodes_bdf first, then in the report's order (euler, rk4,
cvodes_adams). beyond_the_paper writes the report's lines on what the hopper studies add.
"""
from report_format import fmt, value_of

# The nominal cycles, in the order of every table of feedback designs (studies/hopper.cc).
CASES = ("complete_timeopt", "ind_timeopt", "complete_fixed", "ind_fixed")
ORDER = ("cvodes_bdf", "euler", "rk4", "cvodes_adams")


def num(value, digits=4):
    """C's %.<digits>g."""
    return "%.*g" % (digits, value)


def percent(ours, paper):
    return "%+.1f%%" % (100.0 * (ours - paper) / abs(paper))


def add_notes(r):
    """Adds the "note" of every hopper id the notes explain to the result file r (a dict of
    id -> entry), in place. Ids the run did not write (scans skipped) get no note."""
    order = [n for n in ORDER if n in r["hop.complete_timeopt.J"]]

    def value(rid, key):
        return r[rid][key]

    def per_integrator(text):
        return "; ".join(f"{n}: {text(n)}" for n in order)

    def set_note(rid, text):
        r[rid]["note"] = text

    paper_T = r["hop.complete_timeopt.T"]["paper"]
    passive_T = value("hop.passive.T", "all")

    def complete_T(n):
        T = value("hop.complete_timeopt.T", n)
        return (
            "T_1 "
            + percent(T[0], paper_T[0])
            + ", T_f "
            + percent(T[1], paper_T[1])
            + " from the paper; from the passive start T_1 moved "
            + num(1e3 * (T[0] - passive_T[0]), 2)
            + " ms and the stance "
            + num(1e3 * ((T[1] - T[0]) - (passive_T[1] - passive_T[0])), 2)
            + " ms (to "
            + num(1e3 * (T[1] - T[0]), 3)
            + " ms against the paper's 77 ms); |dJ/dtau| "
            + num(value("hop.complete_timeopt.gradient_norm", n), 2)
        )

    set_note(
        "hop.complete_timeopt.T",
        per_integrator(complete_T) + "; passive gait (" + num(passive_T[0], 3) + ", " + num(passive_T[1], 3) + ") s",
    )

    def complete_J(n):
        J = value("hop.complete_timeopt.J", n)

        def part(what):
            return 100 * value("hop.complete_timeopt.J_" + what, n) / J

        return (
            "J "
            + num(J)
            + " = running "
            + num(part("running"), 3)
            + "% + via "
            + num(part("via"), 2)
            + "% + terminal "
            + num(part("terminal"), 3)
            + "%"
        )

    set_note(
        "hop.complete_timeopt.J",
        per_integrator(complete_J) + ". The paper's weights and robot parameters are unpublished; ours are ASSUMED "
        "(docs/models.md Sec. 3), so only J's make-up and the comparison with the individual "
        "case are meaningful, not its size",
    )

    def individual(n):
        Ti = value("hop.ind_timeopt.T", n)
        fixed_costs = value("hop.ind_fixed.phase_costs", n)
        costs = value("hop.ind_timeopt.phase_costs", n)
        return (
            "flight cost "
            + num(fixed_costs[0], 2)
            + " at T_1 = "
            + num(passive_T[0], 3)
            + " s, "
            + num(costs[0], 2)
            + " at the optimized T_1 = "
            + num(Ti[0], 3)
            + " s (touchdown leg angle "
            + num(value("hop.ind_timeopt.touchdown_leg_angle_deg", n), 3)
            + " deg), and the stance from there costs "
            + num(costs[1], 3)
        )

    ind_why = (
        ". At the passive (= the paper's individual) durations the individual J is "
        + per_integrator(lambda n: num(value("hop.ind_fixed.J", n)))
        + " (hop.ind_fixed.J)"
    )
    for rid in ("hop.ind_timeopt.T", "hop.ind_timeopt.stance", "hop.ind_timeopt.J"):
        set_note(rid, per_integrator(individual) + ind_why)

    def hops(run, n):
        s = value("hop.multicycle." + run + "_run", n)
        if s["termination"] == "time limit":
            return (
                f"{s['hops']} hops, runs on for the whole "
                + num(s["final_time"], 3)
                + " s"
                + (" at " + num(s["mean_speed"], 3) + " m/s" if "mean_speed" in s else "")
            )
        return f"falls after {s['hops']} hops (t = " + num(s["final_time"], 3) + " s)"

    def radii(run):
        rid = "hop.multicycle." + run + "_time_based_radius"
        return {n: r[rid][n] for n in order if rid in r and n in r[rid]}

    def radius(run, n):
        found = radii(run)
        return num(found[n], 3) if n in found else "?"

    complete_radii = radii("complete_timeopt")
    set_note(
        "hop.multicycle.complete_hops",
        "complete, time-optimized: "
        + per_integrator(lambda n: hops("complete_timeopt", n))
        + ". Complete at the passive durations: "
        + per_integrator(lambda n: hops("complete_fixed", n))
        + ". Unpowered: "
        + str(value("hop.multicycle.passive_hops", "simulator"))
        + " hops. Spectral radius of the time-based closed-loop cycle map (< 1: stable): "
        + per_integrator(lambda n: radius("complete_timeopt", n))
        + (
            ", so even repeated with time-based switching the one-cycle design does not stabilize its cycle"
            if min(complete_radii.values(), default=float("inf")) > 1
            else ""
        )
        + ". The paper: runs on stably",
    )
    set_note(
        "hop.multicycle.individual_hops",
        "individual, time-optimized: "
        + per_integrator(lambda n: hops("ind_timeopt", n))
        + " (touchdown leg angle "
        + per_integrator(lambda n: num(value("hop.ind_timeopt.touchdown_leg_angle_deg", n), 3) + " deg")
        + "). Individual at the passive durations: "
        + per_integrator(lambda n: hops("ind_fixed", n))
        + ". Spectral radius of the time-based closed-loop cycle map (the design's own model; "
        "< 1: stable): "
        + per_integrator(
            lambda n: radius("ind_fixed", n)
            + " individual, "
            + radius("complete_fixed", n)
            + " complete, at the passive durations"
        )
        + ". The paper: falls after 25",
    )

    for design in ("periodic", "periodic_bryson"):
        prefix = "hop." + design + "."
        if prefix + "hops" not in r:
            continue

        def cases(n, table, text, prefix=prefix):
            return ", ".join(c + " " + text(value(prefix + table, n)[c]) for c in CASES)

        def periodic_hops(n, prefix=prefix, cases=cases):
            return (
                "hops in "
                + num(value(prefix + "complete_timeopt_run", n)["final_time"], 3)
                + " s: "
                + cases(n, "hops", str)
                + "; event-based cycle-map radius "
                + cases(n, "gains", lambda v: num(v["event_based_radius"], 2))
            )

        set_note(
            prefix + "complete_hops",
            per_integrator(periodic_hops)
            + ". The same nominal cycles as hop.multicycle, other gains (the study's header)",
        )
        set_note(
            prefix + "push.survived",
            per_integrator(lambda n, cases=cases: cases(n, "push_survived", lambda v: "runs on" if v else "falls"))
            + " (pushes at 1.0 s and 2.0 s; fall times in "
            + prefix
            + "push_<case>_run)",
        )

    if "hop.push_scale_scan" in r:

        def margins(n):
            parts = []
            for design, cycles in sorted(value("hop.push_scale_scan", n).items()):
                text = design + ":"
                for c in CASES:
                    margin = 0.0  # the largest scale up to which every scale tried is survived
                    for scale, survived in sorted((float(s), v) for s, v in cycles[c].items()):
                        if not survived:
                            break
                        margin = scale
                    text += " " + c + " " + num(margin, 3)
                parts.append(text)
            return "; ".join(parts)

        set_note(
            "hop.push_scale_scan",
            per_integrator(margins)
            + " (push margin: the largest force scale up to which every scale tried, 0.25 to 2, "
            "is survived; 0: not even 0.25)",
        )

    def pushes(n):
        def outcome(run):
            if run["termination"] == "time limit":
                return "runs on"
            return "falls at t = " + num(run["final_time"], 3) + " s"

        return (
            "time-optimized controller "
            + outcome(value("hop.push.run", n))
            + "; at the passive durations "
            + outcome(value("hop.push.complete_fixed_run", n))
        )

    set_note("hop.push.survived", per_integrator(pushes) + " (pushes at 1.0 s and 2.0 s)")


def beyond_the_paper(results):
    """The report's lines on the hopper's periodic gains and its sensitivity variant (merged
    results; none for ids absent)."""

    def v(rid, integrator="cvodes_bdf"):
        return fmt(value_of(results, rid, integrator))

    lines = []
    if "hop.periodic_bryson.push.survived" in results:
        lines.append(
            "- **Periodic event-based gains** (`hybrid/periodic_gains.h`, `hop.periodic.*`, "
            "`hop.periodic_bryson.*`): on the same nominal hopping cycle, hops in 60 s "
            f"{v('hop.periodic.complete_hops')} (cvodes_bdf design) with the problem's own weights; "
            "with Bryson's control weights the complete time-optimized controller survives both "
            f"pushes: {v('hop.periodic_bryson.push.survived')} (cvodes_bdf), "
            f"{v('hop.periodic_bryson.push.survived', 'euler')} (Euler)."
        )
    if any(r.startswith("hopsens_qtf100.") for r in results):
        lines.append(
            "- **Sensitivity to an ASSUMED weight** (`hopsens_qtf100.*`): the hopper with the periodicity "
            f"weight Q_Tf times 100: complete controller hops {v('hopsens_qtf100.multicycle.complete_hops')}, "
            f"survives the pushes: {v('hopsens_qtf100.push.survived')}."
        )
    return lines
