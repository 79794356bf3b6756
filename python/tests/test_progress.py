"""Progress and safety nets: the log through Python, the outer loop's callback, the derivative
check."""
import copy
import logging
import re
import sys

import numpy as np
import pytest

import multiphase as mp


def table1(step=0.05):
    return mp.make_linear_switching_problem(mp.LinearSwitchingParameters(step=step))


def timed_table1():
    """Table I with a time cost on every phase: a true interior minimum in the durations."""
    problem = table1()
    for phase in problem.phases:
        phase.time_cost_weight = 1.0
    return problem


# --- the log through Python -------------------------------------------------------------


def test_ilqr_log_goes_to_python_stderr(capsys):
    # capsys replaces sys.stderr only (not file descriptor 2): what it sees went through Python.
    solver = mp.HybridIlqr(mp.make_integrator("euler"), log_to_stderr=True)
    summary, _ = solver.solve(table1())
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == len(summary.iterations) + 1, err
    assert lines[0].startswith("  iLQR   1  J "), err
    assert lines[-1] == "  " + summary.brief_report()
    assert solver.options.log_sink is None  # the default route is not a user's sink


def test_temporal_log_goes_to_python_stderr(capsys):
    optimizer = mp.TemporalOptimizer(mp.make_integrator("euler"), max_iterations=2, log_to_stderr=True)
    summary, _ = optimizer.solve(timed_table1())
    err = capsys.readouterr().err
    assert re.search(r"^  time-opt   0  J ", err, re.M), err
    assert "iLQR   1" not in err  # the inner solves log by inner.log_to_stderr
    assert err.splitlines()[-1] == "  " + summary.brief_report()


def test_log_sink_to_the_logging_module(caplog):
    logger = logging.getLogger("multiphase.test")
    options = mp.IlqrOptions(log_to_stderr=True, log_sink=logger.info)
    assert options.log_sink == logger.info
    with caplog.at_level(logging.INFO, logger="multiphase.test"):
        summary, _ = mp.HybridIlqr(mp.make_integrator("rk4"), options).solve(table1())
    messages = [r.getMessage() for r in caplog.records if r.name == "multiphase.test"]
    assert len(messages) == len(summary.iterations) + 1
    assert messages[-1] == "  " + summary.brief_report()


def test_a_failing_log_sink_does_not_stop_the_solve(monkeypatch):
    reported = []
    monkeypatch.setattr(sys, "unraisablehook", lambda info: reported.append(info.exc_value))

    def sink(line):
        raise RuntimeError("sink is broken")

    summary, _ = mp.HybridIlqr(mp.make_integrator("euler"), log_to_stderr=True, log_sink=sink).solve(table1())
    assert summary.termination == mp.IlqrTermination.CONVERGENCE
    assert reported and all(str(e) == "sink is broken" for e in reported)
    with pytest.raises(TypeError, match="log_sink must be a callable or None, not a int"):
        mp.IlqrOptions(log_sink=3)


# --- the outer loop's callback ------------------------------------------------------------


@pytest.mark.parametrize("method", [mp.TemporalMethod.LBFGS, mp.TemporalMethod.GRADIENT_DESCENT])
def test_callback_sees_each_outer_iteration(method):
    seen = []
    optimizer = mp.TemporalOptimizer(
        mp.make_integrator("euler"),
        method=method,
        learning_rate=1e-3,
        max_iterations=4,
        callback=lambda it: seen.append(it),
    )
    summary, _ = optimizer.solve(timed_table1())
    assert summary.is_solution_usable(), summary.brief_report()
    assert [it.iteration for it in seen] == list(range(len(summary.iterations)))
    assert [it.cost for it in seen] == [it.cost for it in summary.iterations]
    assert len(seen) >= 3


@pytest.mark.parametrize(
    "stop, termination, usable",
    [
        (mp.CallbackReturn.ABORT, mp.TemporalTermination.USER_ABORT, False),
        (mp.CallbackReturn.TERMINATE_SUCCESSFULLY, mp.TemporalTermination.USER_SUCCESS, True),
    ],
)
def test_a_stop_returns_at_once(stop, termination, usable):
    calls = []

    def callback(it):
        calls.append(it.iteration)
        return stop if it.iteration == 2 else None

    optimizer = mp.TemporalOptimizer(mp.make_integrator("euler"), callback=callback)
    summary, solution = optimizer.solve(timed_table1())
    assert calls == [0, 1, 2]
    assert summary.termination == termination
    assert summary.is_solution_usable() == usable
    assert len(summary.iterations) == 3
    assert summary.message == (f"the iteration callback returned {stop.name} at outer " "iteration 2")
    assert np.array_equal(solution.problem.durations(), summary.iterations[-1].durations)
    assert optimizer.options.callback is callback


def test_a_callback_that_raises_stops_the_solve_and_raises():
    def callback(it):
        if it.iteration == 1:
            raise KeyError("stop here")

    optimizer = mp.TemporalOptimizer(mp.make_integrator("euler"), callback=callback)
    with pytest.raises(KeyError, match="stop here"):
        optimizer.solve(timed_table1())
    # The next solve starts clean: the error was raised once.
    optimizer = mp.TemporalOptimizer(mp.make_integrator("euler"), max_iterations=1, callback=lambda it: "go on")
    with pytest.raises(TypeError, match="returned a str: expected None or a CallbackReturn"):
        optimizer.solve(timed_table1())
    with pytest.raises(TypeError, match="callback must be a callable or None"):
        mp.TemporalOptions(callback=1)
    assert mp.TemporalOptions(callback=None).callback is None


def test_callback_with_a_python_model_and_individually_timed():
    # With a Python part the solve keeps the GIL; the callback is called the same way, and
    # solve_individually_timed calls it for each phase's outer loop.
    problem = timed_table1()
    system = copy.copy(problem.system)
    mode = system.modes[0]
    k = mode.dynamics.stiffness
    mode.dynamics = mp.PythonDynamics(lambda x, u: np.array([x[1], -k * x[0] + u[0]]), 2, 1)
    problem.system = system
    phases = []
    optimizer = mp.TemporalOptimizer(
        mp.make_integrator("euler"),
        max_iterations=2,
        callback=lambda it: phases.append(it.iteration) or mp.CallbackReturn.CONTINUE,
    )
    summaries, _ = mp.solve_individually_timed(problem, optimizer)
    assert phases.count(0) == len(problem.phases)
    assert len(phases) == sum(len(s.iterations) for s in summaries)


# --- the iLQR's callback ------------------------------------------------------------------


@pytest.mark.parametrize(
    "stop, termination, usable",
    [
        (mp.CallbackReturn.ABORT, mp.IlqrTermination.USER_ABORT, False),
        (mp.CallbackReturn.TERMINATE_SUCCESSFULLY, mp.IlqrTermination.USER_SUCCESS, True),
    ],
)
def test_the_ilqr_callback_stops_the_solve_with_gains_of_the_returned_trajectory(stop, termination, usable):
    calls = []

    def callback(it):
        calls.append(it.iteration)
        return stop if it.iteration == 2 else None

    # One swing of the brachiation robot from its pumping guess: many iterations (Table I, an
    # LQ problem, converges in two).
    task = mp.BrachiationTaskParameters(bar_distances=[0.45], durations=[2.0], step=0.02)
    problem = mp.make_brachiation_problem(mp.BrachiationParameters(), task)
    guess = [mp.brachiation_guess_controls(problem.phases[0], 0, problem.initial_state)]
    solver = mp.HybridIlqr(mp.make_integrator("euler"), callback=callback, num_threads=1)
    summary, solution = solver.solve(problem, guess)
    assert calls == [1, 2]
    assert summary.termination == termination
    assert summary.is_solution_usable() == usable
    assert summary.message == f"the iteration callback returned {stop.name} at iteration 2"
    # The same as a solve ended by max_iterations after the second iterate's backward pass.
    _, reference = mp.HybridIlqr(mp.make_integrator("euler"), max_iterations=3, num_threads=1).solve(problem, guess)
    assert summary.final_cost == reference.trajectory.cost.total()
    for ours, theirs in zip(solution.gains, reference.gains):
        assert np.array_equal(ours, theirs)
    assert solver.options.callback is callback


def test_an_ilqr_callback_that_raises_stops_the_solve_and_raises_also_inside_the_outer_loop():
    def callback(it):
        raise KeyError("inner stop")

    solver = mp.HybridIlqr(mp.make_integrator("euler"), callback=callback)
    with pytest.raises(KeyError, match="inner stop"):
        solver.solve(table1())
    solver = mp.HybridIlqr(mp.make_integrator("euler"), callback=lambda it: 3)
    with pytest.raises(TypeError, match="IlqrOptions.callback returned a int: expected None or a CallbackReturn"):
        solver.solve(table1())
    # As the inner options of a time optimization: raised once the outer solve has returned.
    optimizer = mp.TemporalOptimizer(mp.make_integrator("euler"), inner=mp.IlqrOptions(callback=callback))
    with pytest.raises(KeyError, match="inner stop"):
        optimizer.solve(timed_table1())
    assert mp.IlqrOptions(callback=None).callback is None
    with pytest.raises(TypeError, match="callback must be a callable or None"):
        mp.IlqrOptions(callback="no")


# --- the derivative check -----------------------------------------------------------------


def with_wrong_jacobian(problem):
    """Every mode in Python with fx's (1, 0) entry of the wrong sign (+k for -k)."""
    system = copy.copy(problem.system)
    for mode in system.modes:
        k = mode.dynamics.stiffness

        def f(x, u, k=k):
            return np.array([x[1], -k * x[0] + u[0]])

        def jacobian(x, u, k=k):
            return np.array([[0.0, 1.0], [k, 0.0]]), np.array([[0.0], [1.0]])

        mode.dynamics = mp.PythonDynamics(f, 2, 1, jacobian)
    problem.system = system
    return problem


def test_derivative_check_names_a_wrong_python_jacobian():
    problem = with_wrong_jacobian(table1())
    solver = mp.HybridIlqr(mp.make_integrator("rk4"))
    unchecked, _ = solver.solve(problem)
    assert unchecked.is_solution_usable()  # what the check is for: this is not an optimum

    checked = mp.HybridIlqr(mp.make_integrator("rk4"), check_derivatives=True)
    summary, solution = checked.solve(problem)
    assert summary.termination == mp.IlqrTermination.FAILURE
    assert re.match(
        r"derivative check at the first iterate: phase 0( \('[^']*'\))?, step 0: "
        r"dynamics fx\(1, 0\) = (\S+), central difference (\S+) \(\|difference\| "
        r"\S+ > tolerance 1e-06 max\(1, \|values\|\)\)$",
        summary.message,
    ), summary.message
    given, central = re.search(r"fx\(1, 0\) = (\S+), central difference (\S+) ", summary.message).groups()
    assert float(given) == pytest.approx(-float(central), rel=1e-6)
    assert len(summary.iterations) == 0
    # The same check as a function, on any trajectory of the problem.
    message = mp.check_derivatives(problem, solution.trajectory)
    assert message in summary.message
    assert mp.check_derivatives(table1(), solution.trajectory) is None


def test_derivative_check_passes_exact_python_parts():
    problem = table1()
    system = copy.copy(problem.system)
    for mode in system.modes:
        k = mode.dynamics.stiffness
        mode.dynamics = mp.PythonDynamics(
            lambda x, u, k=k: np.array([x[1], -k * x[0] + u[0]]),
            2,
            1,
            lambda x, u, k=k: (np.array([[0.0, 1.0], [-k, 0.0]]), np.array([[0.0], [1.0]])),
        )
    problem.system = system
    summary, _ = mp.HybridIlqr(mp.make_integrator("rk4"), check_derivatives=True).solve(problem)
    assert summary.termination == mp.IlqrTermination.CONVERGENCE, summary.brief_report()
    with pytest.raises(ValueError, match="derivative_check_tolerance = -1: must be > 0"):
        mp.IlqrOptions(derivative_check_tolerance=-1)
