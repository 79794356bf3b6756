"""The models a sweep (studies/sweep.py) can run, one sample at a time, on a Dask worker.

Each model declares what a definition may vary (with the default it varies around: the
ASSUMED values of models/*.h, read from the bindings), its options (with their defaults: the
sizes of the C++ study, studies/hopper.cc and studies/brachiation.cc, and the solver settings of
models/*.h, HopperSolverSettings and BrachiationSolverSettings, read from the bindings: this
module holds none of its own) and the quantities a sample can record. run_sample(model, options, values, index, seed) is the
task: it returns the sample's quantities, or raises (the engine records the message).

Workers import this module by name: a worker started by hand needs studies/ and build/python on
its PYTHONPATH (README.md, "Uncertainty sweeps").
"""
import os
import time

import numpy as np


class Varied:
    """A value a sweep may vary: a scalar or a vector (varied as one factor on every entry)."""

    def __init__(self, default, doc):
        self.default = default  # a callable: the model's default, from the bindings
        self.doc = doc


def _mp():
    import multiphase  # on the worker: imported when the first sample runs
    return multiphase


# ---- the hopper (Sec. IV-C): the paper's claims on its ASSUMED parameters and weights ----

def _hopper_options():
    settings = _mp().HopperSolverSettings()
    return {
        "dt": 1e-3,                 # the nominal step (s), the C++ study's
        "multicycle_time": 60.0,    # the unpushed runs (s)
        "push_time": 6.0,           # the runs under the paper's two pushes (s)
        # The model's settings, changed by a definition as hopper.cc's command line does.
        "temporal_max_iterations": settings.temporal.max_iterations,
        "inner_tolerance": settings.ilqr.function_tolerance,  # and expected_reduction_tolerance
        "sim_rtol": 1e-10,
        "sim_atol": 1e-12,
        "designs": ["one_cycle", "periodic", "periodic_bryson"],
    }
HOPPER_CASES = ("complete_timeopt", "ind_timeopt")


def _hopper_defaults():
    mp = _mp()
    p, t = mp.HopperParameters(), mp.HopperTaskParameters()
    return p, t


HOPPER_VARIED = {
    "m_b": Varied(lambda: _hopper_defaults()[0].m_b, "body mass (kg)"),
    "m_l": Varied(lambda: _hopper_defaults()[0].m_l, "leg mass (kg)"),
    "I_b": Varied(lambda: _hopper_defaults()[0].I_b, "body inertia (kg m^2)"),
    "I_l": Varied(lambda: _hopper_defaults()[0].I_l, "leg inertia (kg m^2)"),
    "r0": Varied(lambda: _hopper_defaults()[0].r0, "leg rest length (m)"),
    "Q_Tf": Varied(lambda: list(_hopper_defaults()[1].Q_Tf), "terminal (periodicity) weight, diagonal"),
    "Q_T1": Varied(lambda: [_hopper_defaults()[1].Q_T1_1, _hopper_defaults()[1].Q_T1_2],
                   "touchdown via-point weights (Q_T1_1 on y_foot^2, Q_T1_2 on mu^2)"),
    "R": Varied(lambda: list(_hopper_defaults()[1].R), "running cost u' R u, diagonal"),
}

HOPPER_QUANTITIES = (
    ["complete.T", "complete.J", "complete.termination", "individual.T", "individual.J",
     "individual.termination", "complete_beats_individual_J", "k_h", "k_r"] +
    [f"{d}.{c}.{q}" for d in ("one_cycle", "periodic", "periodic_bryson")
     for c in ("complete", "individual")
     for q in ("hops", "runs_on", "run_termination", "push_survived", "push_hops",
               "push_termination")])


def _termination(outcome):
    """The name of a run's or a summary's termination (e.g. TIME_LIMIT, CONVERGENCE)."""
    return str(outcome.termination).split(".")[-1]


def run_hopper(options, values):
    mp = _mp()
    params = mp.HopperParameters(m_b=values["m_b"], m_l=values["m_l"], I_b=values["I_b"],
                                 I_l=values["I_l"], r0=values["r0"])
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
    cycles = {"complete_timeopt": mp.NominalCycle.of(complete.problem, complete.solution),
              "ind_timeopt": mp.NominalCycle.of(ind.problem, ind.combined)}
    designs = {name: getattr(mp.HopperFeedback, name.upper()) for name in options["designs"]}
    controllers = {name: {c: mp.design_cycle_controller(cycle, mp.hopper_cycle_design(d, task),
                                                        integrator)
                          for c, cycle in cycles.items()} for name, d in designs.items()}
    simulator = mp.EventSimulatorOptions(sample_interval=0.01, rtol=options["sim_rtol"],
                                         atol=options["sim_atol"])
    run_options = mp.HopperRunOptions(multicycle_time=options["multicycle_time"],
                                      push_time=options["push_time"],
                                      record_push_runs_fully=False, simulator=simulator)
    runs = mp.make_hopper_runs(params, controllers, initial.state, run_options).simulate(
        problem.system, threads=1)
    limit = mp.SimulationTermination.TIME_LIMIT
    for name in designs:
        for case, short in (("complete_timeopt", "complete"), ("ind_timeopt", "individual")):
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


# ---- brachiation (Sec. IV-B): the ratio J_ind_fixed / J_complete_timeopt ----

def _brachiation_options():
    settings = _mp().BrachiationSolverSettings()
    lbfgs = settings.temporal.method == _mp().TemporalMethod.LBFGS
    return {
        "step": 1e-3,                  # Euler's step (s), the C++ study's
        "bars": 4,                     # the first n bars of the task (the paper: 4)
        # The model's settings, changed by a definition as brachiation.cc's command line does.
        "ilqr_iterations": settings.ilqr.max_iterations,
        "ilqr_tolerance": settings.ilqr.function_tolerance,
        "outer_iterations": settings.temporal.max_iterations,
        "temporal_method": "lbfgs" if lbfgs else "gradient_descent",
        "learning_rate": settings.temporal.learning_rate,
        "min_duration": settings.min_duration,  # lbfgs only
        "bar_tolerance_mm": 10.0,      # a bar is reached when the gripper ends within this
    }


def _brachiation_task():
    return _mp().BrachiationTaskParameters()


BRACHIATION_VARIED = {
    "R1": Varied(lambda: list(_brachiation_task().R1), "running cost on the servo commands, diagonal"),
    "R2": Varied(lambda: _brachiation_task().R2, "running cost on the spring tension F^2"),
    "Q": Varied(lambda: list(_brachiation_task().via_weights),
                "Q_Tj = Q_Tf on [r, rdot] at every bar, diagonal"),
    "w_T": Varied(lambda: _brachiation_task().time_weight, "time cost w_T on T_1"),
}

BRACHIATION_QUANTITIES = (
    "J_ratio", "ind_fixed.J", "complete.J", "ind_fixed.T", "complete.T", "ind_fixed.bars_reached",
    "complete.bars_reached", "ind_fixed.max_gripper_error_mm", "complete.max_gripper_error_mm",
    "complete.termination")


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
        problem, integrator, ilqr, settings.time_optimization(problem.phase_count),
        mp.MethodComparisonOptions(
            complete_fixed=False, individual_timed=False,
            complete_timed_start=mp.TimedStart.INDIVIDUAL_FIXED,
            phase_guess=lambda sub, j: mp.brachiation_guess_controls(sub.phases[0], j,
                                                                     sub.initial_state)))
    if not ways.is_solution_usable():
        raise RuntimeError(ways.message)
    individual = ways.individual_fixed.solution
    summary, complete = ways.complete_timed.summary, ways.complete_timed.solution
    ind_errors = [1e3 * e for e in mp.brachiation_bar_errors(parameters, task,
                                                              individual.combined.trajectory)]
    c_errors = [1e3 * e for e in mp.brachiation_bar_errors(parameters, task,
                                                            complete.solution.trajectory)]
    tol = options["bar_tolerance_mm"]
    j_ind, j_c = float(individual.cost()), float(complete.solution.cost())
    return {"J_ratio": j_ind / j_c, "ind_fixed.J": j_ind, "complete.J": j_c,
            "ind_fixed.T": [float(v) for v in individual.problem.switch_times()],
            "complete.T": [float(v) for v in complete.problem.switch_times()],
            "ind_fixed.bars_reached": max(ind_errors) < tol,
            "complete.bars_reached": max(c_errors) < tol,
            "ind_fixed.max_gripper_error_mm": max(ind_errors),
            "complete.max_gripper_error_mm": max(c_errors),
            "complete.termination": _termination(summary)}


# ---- a toy model for the tests of the engine: y = a * b, and failures on demand ----

TOY_OPTIONS = {"sleep": 0.0, "fail_indices": [], "fail_marker": ""}
TOY_VARIED = {"a": Varied(lambda: 1.0, "a number"), "b": Varied(lambda: [1.0, 2.0], "a vector")}
TOY_QUANTITIES = ("y", "positive", "pid")


def run_toy(options, values, index):
    if options["sleep"]:
        time.sleep(options["sleep"])
    # Fails while the marker file exists (a test removes it, then reruns the sweep).
    if index in options["fail_indices"] and options["fail_marker"] and \
            os.path.exists(options["fail_marker"]):
        raise RuntimeError(f"sample {index} fails on purpose (marker {options['fail_marker']})")
    y = values["a"] * sum(values["b"])
    return {"y": y, "positive": y > 0, "pid": os.getpid()}


class Model:
    """`options`: a dict, or a callable returning it (read from the bindings when first asked
    for, as the varied values' defaults are)."""

    def __init__(self, varied, options, quantities, integrators, run):
        self.varied, self._options, self.quantities = varied, options, tuple(quantities)
        self.integrators, self.run = integrators, run

    @property
    def options(self):
        if callable(self._options):
            self._options = self._options()
        return self._options


MODELS = {
    "hopper": Model(HOPPER_VARIED, _hopper_options, HOPPER_QUANTITIES,
                    ("euler", "rk4", "cvodes_bdf", "cvodes_adams"),
                    lambda o, v, i: run_hopper(o, v)),
    "brachiation": Model(BRACHIATION_VARIED, _brachiation_options, BRACHIATION_QUANTITIES,
                         ("euler", "rk4", "cvodes_bdf", "cvodes_adams"),
                         lambda o, v, i: run_brachiation(o, v)),
    "toy": Model(TOY_VARIED, TOY_OPTIONS, TOY_QUANTITIES, ("none",), run_toy),
}


def run_sample(model, options, values, index, seed, record):
    """The task of one sample: its recorded quantities, wall time and worker (raises on failure;
    the seed is the sample's, for a model that draws random numbers of its own)."""
    start = time.time()
    out = MODELS[model].run(options, values, index)
    result = {q: out[q] for q in record}
    return {"result": result, "wall_time": time.time() - start,
            "worker": f"{os.uname().nodename}:{os.getpid()}"}
