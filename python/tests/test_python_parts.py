"""PythonRunningCost, PythonPointCost, PythonJump and PythonGuard against the C++ parts they
mirror: the same values and derivatives, the same solve, and the errors named."""
import threading

import numpy as np
import pytest

import multiphase as mp

Q, X_REF = np.diag([0.5, 0.1]), np.array([0.2, 0.0])
R, U_REF = 0.1 * np.eye(1), np.array([0.3])


def quadratic_running(gradient=True, hessian=True):
    def running(x, u):
        dx, du = x - X_REF, u - U_REF
        return dx @ Q @ dx + du @ R @ du

    def g(x, u):
        return 2 * Q @ (x - X_REF), 2 * R @ (u - U_REF)

    def h(x, u):
        return 2 * Q, np.zeros((1, 2)), 2 * R

    return mp.PythonRunningCost(running, 2, 1, gradient=g if gradient else None, hessian=h if hessian else None)


def quadratic_point(W, target, gradient=True, hessian=True):
    return mp.PythonPointCost(
        lambda x: (x - target) @ W @ (x - target),
        2,
        gradient=(lambda x: 2 * W @ (x - target)) if gradient else None,
        hessian=(lambda x: 2 * W) if hessian else None,
    )


def affine_jump(G, g, jacobian=True):
    return mp.PythonJump(lambda x: G @ x + g, 2, jacobian=(lambda x: G) if jacobian else None)


def table1(python):
    """Table I's problem with its running cost, via costs, terminal cost and jumps in Python
    (python=True) or C++ (the same numbers)."""
    problem = mp.make_linear_switching_problem(mp.LinearSwitchingParameters(step=0.02))
    G = np.diag([1.0, 0.5])
    if python:
        system = mp.HybridSystem(
            modes=list(problem.system.modes),
            transitions=[
                mp.Transition(from_mode=t.from_mode, to_mode=t.to_mode, jump=affine_jump(G, np.zeros(2)))
                for t in problem.system.transitions
            ],
        )
    else:
        system = mp.HybridSystem(
            modes=list(problem.system.modes),
            transitions=[
                mp.Transition(from_mode=t.from_mode, to_mode=t.to_mode, jump=mp.AffineJump(G, np.zeros(2)))
                for t in problem.system.transitions
            ],
        )
    problem.system = system
    running = quadratic_running() if python else mp.QuadraticRunningCost(Q, X_REF, R, U_REF)
    for phase in problem.phases:
        phase.running_cost = running
    W = np.diag([500.0, 0.0])
    for switch, target in zip(problem.switches, (2.0, 5.0)):
        t = np.array([target, 0.0])
        switch.via_cost = quadratic_point(W, t) if python else mp.QuadraticPointCost(W, t)
    end = np.array([-5.0, 0.0])
    problem.terminal_cost = (
        quadratic_point(500.0 * np.eye(2), end) if python else mp.QuadraticPointCost(500.0 * np.eye(2), end)
    )
    return problem


def test_values_and_derivatives_equal_the_cpp_parts():
    x, u = np.array([0.7, -0.4]), np.array([1.2])
    expected = mp.QuadraticRunningCost(Q, X_REF, R, U_REF).evaluate(x, u)
    for cost, tolerance in (
        (quadratic_running(), 1e-15),
        (quadratic_running(hessian=False), 1e-7),
        (quadratic_running(gradient=False, hessian=False), 1e-5),
    ):
        for got, want in zip(cost.evaluate(x, u), expected):
            assert np.allclose(got, want, rtol=0, atol=tolerance)
    W, t = np.diag([3.0, 1.0]), np.array([1.0, -1.0])
    expected = mp.QuadraticPointCost(W, t).evaluate(x)
    for cost, tolerance in (
        (quadratic_point(W, t), 1e-15),
        (quadratic_point(W, t, gradient=False, hessian=False), 1e-5),
    ):
        for got, want in zip(cost.evaluate(x), expected):
            assert np.allclose(got, want, rtol=0, atol=tolerance)
    G, g = np.array([[1.0, 0.2], [0.0, -0.8]]), np.array([0.1, 0.0])
    expected = mp.AffineJump(G, g).evaluate(x)
    for jump, tolerance in ((affine_jump(G, g), 1e-15), (affine_jump(G, g, False), 1e-9)):
        for got, want in zip(jump.evaluate(x), expected):
            assert np.allclose(got, want, rtol=0, atol=tolerance)
    guard = mp.PythonGuard(lambda z: z[0] - 1.0, 2)
    value, gradient = guard.evaluate(x)
    assert value == pytest.approx(-0.3) and np.allclose(gradient, [1.0, 0.0], atol=1e-9)


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_a_solve_with_every_part_in_python_equals_the_cpp_one(integrator):
    solver = mp.HybridIlqr(mp.make_integrator(integrator))
    summary, expected = solver.solve(table1(python=False))
    py_summary, got = solver.solve(table1(python=True))
    assert summary.termination == py_summary.termination == mp.IlqrTermination.CONVERGENCE
    assert got.cost() == pytest.approx(expected.cost(), rel=1e-12, abs=0)
    assert len(py_summary.iterations) == len(summary.iterations)


def test_central_differences_solve_to_the_same_optimum():
    """Without derivatives the Python parts differ by central differences' error only."""
    problem = table1(python=True)
    for phase in problem.phases:
        phase.running_cost = quadratic_running(gradient=False, hessian=False)
    solver = mp.HybridIlqr(mp.make_integrator("rk4"))
    expected = solver.solve(table1(python=False))[1].cost()
    summary, solution = solver.solve(problem)
    assert summary.is_solution_usable(), summary.brief_report()
    assert solution.cost() == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize(
    "part, call, message",
    [
        (
            lambda: mp.PythonRunningCost(lambda x, u: np.zeros(2), 2, 1),
            lambda c: c.evaluate(np.zeros(2), np.zeros(1)),
            r"PythonRunningCost: l\(x, u\) returned shape \(2,\): expected a float",
        ),
        (
            lambda: mp.PythonRunningCost(lambda x, u: 0.0, 2, 1, gradient=lambda x, u: (np.zeros(3), np.zeros(1))),
            lambda c: c.evaluate(np.zeros(2), np.zeros(1)),
            r"PythonRunningCost: gradient\(x, u\)\[0\] returned shape \(3,\): expected a 1-D array of " r"2 floats",
        ),
        (
            lambda: mp.PythonRunningCost(lambda x, u: 0.0, 2, 1, gradient=lambda x, u: np.zeros(3)),
            lambda c: c.evaluate(np.zeros(2), np.zeros(1)),
            r"PythonRunningCost: gradient\(x, u\) must return a tuple \(lx, lu\)",
        ),
        (
            lambda: mp.PythonRunningCost(
                lambda x, u: 0.0, 2, 1, hessian=lambda x, u: (np.eye(2), np.zeros((2, 1)), np.eye(1))
            ),
            lambda c: c.evaluate(np.zeros(2), np.zeros(1)),
            r"PythonRunningCost: hessian\(x, u\)\[1\] returned shape \(2, 1\): expected shape \(1, 2\)",
        ),
        (
            lambda: mp.PythonPointCost(lambda x: 0.0, 2, hessian=lambda x: np.eye(3)),
            lambda c: c.evaluate(np.zeros(2)),
            r"PythonPointCost: hessian\(x\) returned shape \(3, 3\): expected shape \(2, 2\)",
        ),
        (
            lambda: mp.PythonJump(lambda x: x[:1], 2),
            lambda j: j.evaluate(np.zeros(2)),
            r"PythonJump: delta\(x\) returned shape \(1,\): expected a 1-D array of 2 floats",
        ),
        (
            lambda: mp.PythonJump(lambda x: x, 2, jacobian=lambda x: "no"),
            lambda j: j.evaluate(np.zeros(2)),
            r"PythonJump: jacobian\(x\) returned a str: expected shape \(2, 2\)",
        ),
    ],
)
def test_wrong_shapes_are_named(part, call, message):
    with pytest.raises(ValueError, match=message):
        call(part())


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="PythonRunningCost: n = 0: must be >= 1"):
        mp.PythonRunningCost(lambda x, u: 0.0, 0, 1)
    with pytest.raises(ValueError, match="PythonPointCost: phi is not callable"):
        mp.PythonPointCost(3.0, 2)
    with pytest.raises(ValueError, match="PythonJump: jacobian is neither None nor callable"):
        mp.PythonJump(lambda x: x, 2, jacobian=1)
    assert mp.PythonJump(lambda x: x[:1], 2, n_out=1).output_size == 1


def test_exceptions_keep_their_python_message():
    def bad(x, u):
        raise ZeroDivisionError("the cost's own message")

    cost = mp.PythonRunningCost(bad, 2, 1)
    with pytest.raises(ZeroDivisionError, match="the cost's own message"):  # the exception itself
        cost.evaluate(np.zeros(2), np.zeros(1))
    problem = table1(python=True)
    problem.phases[1].running_cost = cost
    summary, _ = mp.HybridIlqr(mp.make_integrator("rk4")).solve(problem)
    assert summary.termination == mp.IlqrTermination.FAILURE
    assert "PythonRunningCost: ZeroDivisionError: the cost's own message" in summary.message
    problem = table1(python=True)
    problem.switches[0].via_cost = mp.PythonPointCost(lambda x: 1 / 0, 2)
    summary, _ = mp.HybridIlqr(mp.make_integrator("euler")).solve(problem)
    assert summary.termination == mp.IlqrTermination.FAILURE
    assert "switch 0 via cost: PythonPointCost: ZeroDivisionError" in summary.message


def test_a_keyboard_interrupt_in_a_cost_stops_the_solve():
    calls = []

    def running(x, u):
        calls.append(1)
        if len(calls) == 50:
            raise KeyboardInterrupt
        return float(u @ u)

    problem = table1(python=True)
    for phase in problem.phases:
        phase.running_cost = mp.PythonRunningCost(running, 2, 1)
    with pytest.raises(KeyboardInterrupt):
        mp.HybridIlqr(mp.make_integrator("euler")).solve(problem)
    assert len(calls) < 200  # every later call failed at once


def test_a_problem_with_a_python_cost_solves_on_one_thread():
    """The GIL is kept (the costs need it) and the solve is serial, as with PythonDynamics."""
    seen = set()

    def running(x, u):
        seen.add(threading.get_ident())
        return float(u @ u)

    problem = table1(python=False)
    for phase in problem.phases:
        phase.running_cost = mp.PythonRunningCost(running, 2, 1)
    summary, _ = mp.HybridIlqr(mp.make_integrator("rk4"), num_threads=2).solve(problem)
    assert summary.is_solution_usable()
    assert seen == {threading.get_ident()}
