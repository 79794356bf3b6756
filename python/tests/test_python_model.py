"""PythonDynamics: a model written in Python against the same model in C++, exceptions, threads."""
import copy
import threading
import time

import numpy as np
import pytest

import multiphase as mp

INTEGRATORS = ["euler", "rk4", "cvodes_bdf", "cvodes_adams"]


def oscillator(k, with_jacobian=True):
    """Table I's mode x1' = x2, x2' = -k x1 + u, written in Python."""

    def f(x, u):
        return np.array([x[1], -k * x[0] + u[0]])

    def jacobian(x, u):
        return np.array([[0.0, 1.0], [-k, 0.0]]), np.array([[0.0], [1.0]])

    return mp.PythonDynamics(f, 2, 1, jacobian if with_jacobian else None)


def with_dynamics(problem, make):
    """The problem on a copy of its system with each mode's C++ model replaced by
    make(stiffness) (the system itself is shared: changed in place, it would change every
    problem built on it)."""
    system = copy.copy(problem.system)
    for mode in system.modes:
        mode.dynamics = make(mode.dynamics.stiffness)
    problem.system = system
    return problem


def table1(step=0.01):
    return mp.make_linear_switching_problem(mp.LinearSwitchingParameters(step=step))


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_python_linear_model_gives_the_cpp_cost(integrator):
    # Exact Jacobians: the same arithmetic as the C++ model.
    step = 0.01 if integrator in ("euler", "rk4") else 0.05
    solver = mp.HybridIlqr(mp.make_integrator(integrator))
    cpp_summary, cpp = solver.solve(table1(step))
    py_summary, py = solver.solve(with_dynamics(table1(step), oscillator))
    assert cpp_summary.termination == mp.IlqrTermination.CONVERGENCE
    assert py_summary.termination == mp.IlqrTermination.CONVERGENCE, py_summary.brief_report()
    assert abs(py.cost() - cpp.cost()) <= 1e-8 * abs(cpp.cost())
    assert np.allclose(py.trajectory.phases[2].x, cpp.trajectory.phases[2].x, rtol=0, atol=1e-8)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_central_differences_without_a_jacobian(integrator):
    step = 0.01 if integrator in ("euler", "rk4") else 0.05
    solver = mp.HybridIlqr(mp.make_integrator(integrator))
    _, cpp = solver.solve(table1(step))
    summary, py = solver.solve(with_dynamics(table1(step), lambda k: oscillator(k, False)))
    assert summary.termination == mp.IlqrTermination.CONVERGENCE, summary.brief_report()
    if integrator in ("euler", "rk4"):
        assert abs(py.cost() - cpp.cost()) <= 1e-8 * abs(cpp.cost())
    else:
        # CVODES's Newton iteration and step sizes see the approximate Jacobian, so J moves
        # within the integrator's own accuracy (rtol = 1e-8), not by rounding.
        assert abs(py.cost() - cpp.cost()) <= 100 * 1e-8 * abs(cpp.cost())


def test_central_differences_match_the_exact_jacobian():
    def f(x, u):
        return np.array([x[1], -9.81 * np.sin(x[0]) - 0.1 * x[1] + u[0] * np.cos(x[0])])

    def jacobian(x, u):
        fx = np.array([[0.0, 1.0], [-9.81 * np.cos(x[0]) - u[0] * np.sin(x[0]), -0.1]])
        return fx, np.array([[0.0], [np.cos(x[0])]])

    x, u = np.array([0.7, -1.3]), np.array([2.5])
    _, fx, fu = mp.PythonDynamics(f, 2, 1).evaluate(x, u)
    exact_fx, exact_fu = jacobian(x, u)
    assert np.allclose(fx, exact_fx, rtol=0, atol=1e-8)
    assert np.allclose(fu, exact_fu, rtol=0, atol=1e-8)
    assert not np.array_equal(fx, exact_fx)  # differences, not the Jacobian


def test_step_with_a_python_model_equals_the_cpp_step():
    cpp, py = mp.LinearOscillator(2.0), oscillator(2.0)
    cost = mp.QuadraticRunningCost(np.eye(2), np.zeros(2), 0.1 * np.eye(1), np.zeros(1))
    x, u = np.array([0.3, -0.2]), np.array([0.5])
    for name in INTEGRATORS:
        integrator = mp.make_integrator(name)
        a = mp.step(integrator, cpp, cost, x, u, 0.01)
        b = mp.step(integrator, py, cost, x, u, 0.01)
        assert a.ok and b.ok
        for field in ("x_next", "A", "B", "F_h", "cost_x", "cost_u"):
            assert np.allclose(getattr(a, field), getattr(b, field), rtol=1e-12, atol=1e-14), field
        assert abs(a.cost - b.cost) <= 1e-12 * abs(a.cost)


def failing(message):
    def f(x, u):
        raise ValueError(message)

    return mp.PythonDynamics(f, 2, 1)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_an_exception_in_the_model_is_a_failure_naming_it(integrator):
    # As for a C++ model that throws (integrators/integrator.h): the step fails with the
    # message, and the solve ends with FAILURE, on every integrator.
    problem = with_dynamics(table1(0.05), lambda k: failing("model broke at k = %g" % k))
    summary, _ = mp.HybridIlqr(mp.make_integrator(integrator)).solve(problem)
    assert summary.termination == mp.IlqrTermination.FAILURE
    assert "ValueError: model broke at k = 1" in summary.message
    assert not summary.is_solution_usable()
    result = mp.step(mp.make_integrator(integrator), failing("boom"), None, np.zeros(2), np.zeros(1), 0.01)
    assert not result.ok and "ValueError: boom" in result.message


def test_an_exception_in_the_model_fails_the_time_optimization():
    problem = with_dynamics(table1(0.05), lambda k: failing("boom"))
    summary, _ = mp.TemporalOptimizer(mp.make_integrator("cvodes_bdf")).solve(problem)
    assert summary.termination == mp.TemporalTermination.FAILURE
    assert "ValueError: boom" in summary.message + summary.last_inner_failure


def test_evaluate_from_python_reraises_the_model_exception():
    with pytest.raises(ValueError, match="^boom$"):
        failing("boom").evaluate(np.zeros(2), np.zeros(1))


def test_a_wrongly_shaped_result_is_a_failure_naming_it():
    bad = mp.PythonDynamics(lambda x, u: np.zeros(3), 2, 1)
    result = mp.step(mp.make_integrator("euler"), bad, None, np.zeros(2), np.zeros(1), 0.01, derivatives=False)
    assert not result.ok and "f has size 3: expected 2" in result.message  # the C++ check
    result = mp.step(mp.make_integrator("euler"), bad, None, np.zeros(2), np.zeros(1), 0.01)
    assert not result.ok and "returned size 3: expected 2" in result.message  # differences
    matrix = mp.PythonDynamics(lambda x, u: np.zeros((2, 1)), 2, 1)
    result = mp.step(mp.make_integrator("rk4"), matrix, None, np.zeros(2), np.zeros(1), 0.01)
    assert not result.ok and "returned shape (2, 1): expected a 1-D array" in result.message
    with pytest.raises(ValueError, match="n = 0"):
        mp.PythonDynamics(lambda x, u: x, 0, 1)
    with pytest.raises(ValueError, match="not callable"):
        mp.PythonDynamics(3, 2, 1)


def test_a_python_model_runs_on_one_thread_with_any_num_threads():
    # Two linearization threads asked for: the solver takes one for a Python model (a second
    # would only wait for the GIL) and gives the same answer, with no deadlock.
    calls = set()

    def f(x, u):
        calls.add(threading.get_ident())
        return np.array([x[1], -x[0] + u[0]])

    problem = with_dynamics(table1(0.01), lambda k: mp.PythonDynamics(f, 2, 1))
    two = mp.HybridIlqr(mp.make_integrator("euler"), num_threads=2)
    one = mp.HybridIlqr(mp.make_integrator("euler"), num_threads=1)
    s2, a = two.solve(problem)
    s1, b = one.solve(problem)
    assert s2.termination == s1.termination == mp.IlqrTermination.CONVERGENCE
    assert a.cost() == b.cost()
    assert calls == {threading.get_ident()}
    assert two.options.num_threads == 2  # the options stay as given


def test_a_cpp_model_solve_releases_the_gil():
    # While C++ solves a C++ model, another Python thread keeps running.
    problem = table1(0.01)
    solver = mp.HybridIlqr(mp.make_integrator("cvodes_bdf"))
    ticks, stop = [0], threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1
            time.sleep(0.0005)

    thread = threading.Thread(target=count)
    thread.start()
    try:
        time.sleep(0.01)
        before = ticks[0]
        started = time.perf_counter()
        summary, _ = solver.solve(problem)
        elapsed = time.perf_counter() - started
        during = ticks[0] - before
    finally:
        stop.set()
        thread.join()
    assert summary.termination == mp.IlqrTermination.CONVERGENCE
    assert elapsed > 0.05, "the solve is too short to tell"
    assert during >= 10, f"{during} ticks in {elapsed:.3f} s"


def test_callback_records_and_one_solve_at_a_time():
    problem = table1(0.05)
    seen = []
    solver = mp.HybridIlqr(mp.make_integrator("euler"), callback=lambda it: seen.append(it))
    summary, _ = solver.solve(problem)
    assert [it.cost for it in seen] == [it.cost for it in summary.iterations]

    def reenter(_):
        solver.solve(problem)  # the same solver, inside its own solve

    solver = mp.HybridIlqr(mp.make_integrator("euler"), callback=reenter)
    with pytest.raises(RuntimeError, match="already solving"):
        solver.solve(problem)
    solver.set_options(mp.IlqrOptions())  # no callback: usable again
    assert solver.solve(problem)[0].termination == mp.IlqrTermination.CONVERGENCE


def test_a_keyboard_interrupt_stops_the_solve_and_is_reraised():
    # Ctrl-C inside a Python model: the solve ends at once (later calls fail without calling
    # Python) and the interrupt reaches the caller, instead of failing one trial rollout.
    calls = [0]

    def f(x, u):
        calls[0] += 1
        if calls[0] == 500:
            raise KeyboardInterrupt
        return np.array([x[1], -x[0] + u[0]])

    problem = with_dynamics(table1(0.01), lambda k: mp.PythonDynamics(f, 2, 1))
    solver = mp.HybridIlqr(mp.make_integrator("rk4"))
    with pytest.raises(KeyboardInterrupt):
        solver.solve(problem)
    assert calls[0] == 500
    calls[0] = 10**9  # the next solve runs normally: the interrupt was taken
    assert solver.solve(problem)[0].termination == mp.IlqrTermination.CONVERGENCE
