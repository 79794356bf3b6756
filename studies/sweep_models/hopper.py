"""The hopper (Sec. IV-C): the paper's claims on its ASSUMED parameters and weights."""
import math

import numpy as np

from report_format import fmt, share, spread
from sweep_statistics import distribution, fraction

from . import Model, Varied, multiphase as _mp, termination as _termination

# The cycles the runs start from, by their ids in the study and their names in a sample's keys.
CASES = {"complete_timeopt": "complete", "ind_timeopt": "individual"}
DESIGNS = ("one_cycle", "periodic", "periodic_bryson")
# The report's columns and rows: each design's claims.
REPORT_DESIGNS = [
    ("one_cycle", "the paper's one-cycle gains"),
    ("periodic", "periodic gains"),
    ("periodic_bryson", "periodic gains, Bryson's weights"),
]
REPORT_CLAIMS = [
    ("complete_runs_on", "the complete controller runs on (60 s)"),
    ("complete_survives_pushes", "it survives the pushes"),
    ("individual_falls", "the individual one falls"),
]


def _defaults():
    mp = _mp()
    p, t = mp.HopperParameters(), mp.HopperTaskParameters()
    return p, t


def run_hopper(options, values):
    mp = _mp()
    params = mp.HopperParameters(
        m_b=values["m_b"], m_l=values["m_l"], I_b=values["I_b"], I_l=values["I_l"], r0=values["r0"]
    )
    task = mp.HopperTaskParameters(dt=options["dt"])
    task.Q_Tf = np.asarray(values["Q_Tf"], dtype=float)
    task.Q_T1_1, task.Q_T1_2 = values["Q_T1"]
    task.R = np.asarray(values["R"], dtype=float)
    initial = mp.compute_passive_initial_condition(params, task)
    problem = mp.make_hopper_problem(params, task, initial)
    integrator = mp.make_integrator(options["integrator"])
    settings = mp.HopperSolverSettings()
    ilqr = settings.ilqr
    ilqr.num_threads = 1
    ilqr.function_tolerance = ilqr.expected_reduction_tolerance = options["inner_tolerance"]
    settings.temporal.max_iterations = options["temporal_max_iterations"]
    out = {"k_h": initial.k_h, "k_r": initial.k_r}

    # The one-cycle optimizations, the four ways of hopper.cc (OptimizeCycles): complete and
    # individual (flight, then stance), each timed one from its solution at the passive durations.
    ways = mp.compare_methods(problem, integrator, ilqr, settings.time_optimization())
    if not ways.is_solution_usable():
        raise RuntimeError(ways.message)
    cs, complete = ways.complete_timed.summary, ways.complete_timed.solution
    ind = ways.individual_timed.solution
    out["complete.T"] = [float(v) for v in complete.problem.switch_times()]
    out["complete.J"] = float(complete.solution.cost())
    out["complete.termination"] = _termination(cs)
    out["individual.T"] = [float(v) for v in ind.problem.switch_times()]
    out["individual.J"] = float(ind.cost())
    out["individual.termination"] = ind.message or "usable"
    out["complete_beats_individual_J"] = out["complete.J"] < out["individual.J"]

    # The controllers on both cycles and their runs on the event-based dynamics.
    cycles = {
        "complete_timeopt": mp.NominalCycle.of(complete.problem, complete.solution),
        "ind_timeopt": mp.NominalCycle.of(ind.problem, ind.combined),
    }
    designs = {name: getattr(mp.HopperFeedback, name.upper()) for name in options["designs"]}
    controllers = {
        name: {
            c: mp.design_cycle_controller(cycle, mp.hopper_cycle_design(d, task), integrator)
            for c, cycle in cycles.items()
        }
        for name, d in designs.items()
    }
    simulator = mp.EventSimulatorOptions(sample_interval=0.01, rtol=options["sim_rtol"], atol=options["sim_atol"])
    run_options = mp.HopperRunOptions(
        multicycle_time=options["multicycle_time"],
        push_time=options["push_time"],
        record_push_runs_fully=False,
        simulator=simulator,
    )
    runs = mp.make_hopper_runs(params, controllers, initial.state, run_options).simulate(problem.system, threads=1)
    limit = mp.SimulationTermination.TIME_LIMIT
    for name in designs:
        for case, short in CASES.items():
            run = runs[mp.RunKey(name, case, mp.HOPPER_MULTICYCLE)]
            push = runs[mp.RunKey(name, case, mp.HOPPER_PUSH)]
            key = f"{name}.{short}."
            out[key + "hops"] = int(run.completed_cycles)
            out[key + "runs_on"] = run.termination == limit
            out[key + "run_termination"] = _termination(run)
            out[key + "push_survived"] = push.termination == limit
            out[key + "push_hops"] = int(push.completed_cycles)
            out[key + "push_termination"] = _termination(push)
    return out


class Hopper(Model):
    varied = {
        "m_b": Varied(lambda: _defaults()[0].m_b, "body mass (kg)"),
        "m_l": Varied(lambda: _defaults()[0].m_l, "leg mass (kg)"),
        "I_b": Varied(lambda: _defaults()[0].I_b, "body inertia (kg m^2)"),
        "I_l": Varied(lambda: _defaults()[0].I_l, "leg inertia (kg m^2)"),
        "r0": Varied(lambda: _defaults()[0].r0, "leg rest length (m)"),
        "Q_Tf": Varied(lambda: list(_defaults()[1].Q_Tf), "terminal (periodicity) weight, diagonal"),
        "Q_T1": Varied(
            lambda: [_defaults()[1].Q_T1_1, _defaults()[1].Q_T1_2],
            "touchdown via-point weights (Q_T1_1 on y_foot^2, Q_T1_2 on mu^2)",
        ),
        "R": Varied(lambda: list(_defaults()[1].R), "running cost u' R u, diagonal"),
    }
    quantities = tuple(
        [
            "complete.T",
            "complete.J",
            "complete.termination",
            "individual.T",
            "individual.J",
            "individual.termination",
            "complete_beats_individual_J",
            "k_h",
            "k_r",
        ]
        + [
            f"{d}.{c}.{q}"
            for d in DESIGNS
            for c in ("complete", "individual")
            for q in ("hops", "runs_on", "run_termination", "push_survived", "push_hops", "push_termination")
        ]
    )
    integrators = ("euler", "rk4", "cvodes_bdf", "cvodes_adams")
    subset_options = ("designs",)

    def default_options(self):
        settings = _mp().HopperSolverSettings()
        return {
            "dt": 1e-3,  # the nominal step (s), the C++ study's
            "multicycle_time": 60.0,  # the unpushed runs (s)
            "push_time": 6.0,  # the runs under the paper's two pushes (s)
            # The model's settings, changed by a definition as hopper.cc's command line does.
            "temporal_max_iterations": settings.temporal.max_iterations,
            "inner_tolerance": settings.ilqr.function_tolerance,  # and expected_reduction_tolerance
            "sim_rtol": 1e-10,
            "sim_atol": 1e-12,
            "designs": list(DESIGNS),
        }

    def run(self, options, values, index):
        return run_hopper(options, values)

    def summarize(self, definition, results):
        r, o, d = results, {}, {}
        record = set(definition["record"])
        if "complete_beats_individual_J" in record:
            o["complete_beats_individual_J"] = fraction(r, lambda x: x["complete_beats_individual_J"])
        for key in ("complete.J", "individual.J"):
            if key in record:
                d[key] = distribution(x[key] for x in r)
        for key, i in (("complete.T_1", 0), ("complete.T_f", 1), ("individual.T_1", 0), ("individual.T_f", 1)):
            source = key.rsplit(".", 1)[0] + ".T"
            if source in record:
                d[key] = distribution(x[source][i] for x in r)
        designs = definition.get("options", {}).get("designs", list(DESIGNS))
        for design in designs:
            claims = {
                "complete_runs_on": (f"{design}.complete.runs_on", lambda v: v),
                "complete_survives_pushes": (f"{design}.complete.push_survived", lambda v: v),
                "individual_falls": (f"{design}.individual.runs_on", lambda v: not v),
            }
            for claim, (key, test) in claims.items():
                if key in record:
                    o[f"{design}.{claim}"] = fraction(r, lambda x, k=key, t=test: t(x[k]))
            for case in ("complete", "individual"):
                key = f"{design}.{case}.hops"
                if key in record:
                    d[key] = distribution(x[key] for x in r)
        return o, d, {}

    @staticmethod
    def _figure_designs(definition):
        return definition.get("options", {}).get("designs") or ["one_cycle"]

    def histograms(self, definition):
        hists = [
            (
                "J_ratio",
                "log10 J_complete / J_individual",
                lambda s: math.log10(s["result"]["complete.J"] / s["result"]["individual.J"]),
            )
        ]
        hists += [
            (
                f"{d}.complete.hops",
                f"{d}: hops of the complete controller",
                (lambda s, d=d: s["result"][f"{d}.complete.hops"]),
            )
            for d in self._figure_designs(definition)
        ]
        return hists

    def scatter_outcome(self, definition):
        first = self._figure_designs(definition)[0]
        return ("hops", f"{first}: hops of the complete controller", lambda s: s["result"][f"{first}.complete.hops"])

    def scatter_colour(self, definition):
        key = f"{self._figure_designs(definition)[0]}.complete.push_survived"
        return (lambda s: s["result"].get(key)), "green: it survives the pushes"

    def report_lines(self, summary, reference_value):
        def paper(rid):
            return fmt(reference_value(rid))

        o, d = summary.get("outcomes", {}), summary.get("distributions", {})
        designs = [(k, label) for k, label in REPORT_DESIGNS if any(x.startswith(k + ".") for x in o)]
        lines = ["| claim | " + " | ".join(label for _, label in designs) + " |", "|---|" + "---|" * len(designs)]
        for claim, label in REPORT_CLAIMS:
            lines.append(f"| {label} | " + " | ".join(share(o.get(f"{k}.{claim}")) for k, _ in designs) + " |")
        lines.append(
            "| hops of the complete controller, median [quartiles] | "
            + " | ".join(spread(d.get(f"{k}.complete.hops")) for k, _ in designs)
            + " |"
        )
        lines += [
            "",
            f"- complete beats individual in J: {share(o.get('complete_beats_individual_J'))}",
            f"- complete, time opt.: T_1 {spread(d.get('complete.T_1'))}, T_f "
            f"{spread(d.get('complete.T_f'))} s, J {spread(d.get('complete.J'))} (paper: "
            f"{paper('hop.complete_timeopt.T')}, J {paper('hop.complete_timeopt.J')})",
            f"- individual, time opt.: T_1 {spread(d.get('individual.T_1'))}, T_f "
            f"{spread(d.get('individual.T_f'))} s, J {spread(d.get('individual.J'))} (paper: "
            f"{paper('hop.ind_timeopt.T')}, J {paper('hop.ind_timeopt.J')})",
            "",
        ]
        return lines
