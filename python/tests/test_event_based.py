"""One HybridSystem for the optimizer and the event simulator: a policy optimized with time-based
switching replayed on event-based dynamics; guards written in Python; bad input as ValueError."""
import math

import numpy as np
import pytest

import multiphase as mp

WALL = 1.0


def cart_dynamics(kind):
    """x1' = x2, x2' = u: a C++ model (Table I's oscillator with k = 0) or the same in Python."""
    if kind == "cpp":
        return mp.LinearOscillator(0.0)
    return mp.PythonDynamics(
        lambda x, u: np.array([x[1], u[0]]),
        2,
        1,
        lambda x, u: (np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]])),
    )


def cart_system(kind="cpp", guard=None):
    """A cart that bounces off a wall at x1 = 1 (velocity times -0.8)."""
    system = mp.HybridSystem()
    system.add_mode("cart", cart_dynamics(kind))
    system.add_transition(
        mp.Transition(
            name="bounce",
            from_mode=0,
            to_mode=0,
            guard=guard if guard is not None else mp.AffineGuard(np.array([1.0, 0.0]), -WALL),
            direction=mp.CrossingDirection.RISING,
            jump=mp.AffineJump(np.diag([1.0, -0.8]), np.zeros(2)),
        )
    )
    return system


def cart_problem(system):
    """To the wall, bounce, back to rest at the origin, in a free time."""
    cost = mp.QuadraticRunningCost(np.zeros((2, 2)), np.zeros(2), 0.01 * np.eye(1), np.zeros(1))
    phases = [
        mp.Phase(
            name="out" if j == 0 else "back",
            mode=0,
            running_cost=cost,
            steps=50,
            duration=1.0,
            time_cost_weight=0.5,
            control_lower=np.array([-5.0]),
            control_upper=np.array([5.0]),
        )
        for j in range(2)
    ]
    impact = mp.Switch(via_cost=mp.QuadraticPointCost(np.diag([1000.0, 0.0]), np.array([WALL, 0.0])))
    return mp.HybridProblem(
        system=system,
        initial_state=np.zeros(2),
        phases=phases,
        switches=[impact],
        terminal_cost=mp.QuadraticPointCost(1000.0 * np.eye(2), np.zeros(2)),
    )


@pytest.fixture(scope="module", params=["cpp", "python"])
def optimized(request):
    system = cart_system(request.param)
    problem = cart_problem(system)
    summary, solution = mp.TemporalOptimizer(mp.make_integrator("rk4")).solve(problem)
    assert summary.termination == mp.TemporalTermination.CONVERGENCE, summary.brief_report()
    return system, problem, solution


def test_the_optimized_policy_replays_on_the_event_based_dynamics(optimized):
    system, problem, solution = optimized
    T = solution.problem.switch_times()
    optimal = solution.solution.trajectory
    assert abs(optimal.phases[0].x[-1][0] - WALL) < 1e-3  # at the wall at T_1
    assert T[0] != 1.0 and T[1] != 2.0  # the durations moved

    by_events = mp.PolicyOptions(indexing=mp.PolicyIndexing.TIME_SINCE_EVENT)
    policy = solution.solution.make_policy(solution.problem, by_events)
    assert policy.options.indexing == mp.PolicyIndexing.TIME_SINCE_EVENT
    simulator = mp.EventSimulator(system, mp.EventSimulatorOptions(max_time=T[1]))
    assert simulator.system.transition_label(0) == "transition 0 (bounce)"
    run = simulator.simulate(problem.initial_state, policy)
    assert run.termination == mp.SimulationTermination.TIME_LIMIT, run.brief_report()
    # The bounce fires where and when the optimizer put the switch; the run ends where the
    # optimized one does (RK4's step error only).
    assert len(run.events) == 1 and run.events[0].transition == 0
    assert abs(run.events[0].time - T[0]) < 5e-4
    assert abs(run.events[0].state_before[1] - optimal.phases[0].x[-1][1]) < 2e-3
    assert np.linalg.norm(run.final_state - optimal.final_state) < 2e-3
    # The samples follow the optimized states: the first phase's, step by step.
    first = np.array(run.modes) == 0
    times = run.times[first & (run.times < T[0] - 1e-9)]
    states = run.states[first & (run.times < T[0] - 1e-9)]
    steps = np.rint(times / solution.problem.phases[0].step_length).astype(int)
    assert len(steps) >= 40
    assert np.max(np.abs(states - optimal.phases[0].x[steps])) < 2e-3
    assert np.allclose(run.controls[:5], optimal.phases[0].u[:5], atol=1e-6)

    # From a start 5 cm off, the feedback brings the cart back to rest; the feedforward alone
    # ends farther away.
    off = np.array([-0.05, 0.0])
    closed = simulator.simulate(off, policy)
    open_loop = mp.PolicyOptions(indexing=mp.PolicyIndexing.TIME_SINCE_EVENT, feedback_scale=0.0)
    policy.options = open_loop
    opened = simulator.simulate(off, policy)
    assert len(closed.events) == 1
    assert np.linalg.norm(closed.final_state) < 0.5 * np.linalg.norm(opened.final_state)


def test_a_policy_from_its_parts_and_a_batch_of_runs(optimized):
    system, _, solution = optimized
    inner = solution.solution
    policy = mp.Policy(
        solution.problem, inner.trajectory, inner.gains, mp.PolicyOptions(indexing=mp.PolicyIndexing.TIME_SINCE_EVENT)
    )
    x = inner.trajectory.phases[1].x[7]
    assert np.allclose(policy.control_at_step(1, 7, x), inner.trajectory.phases[1].u[7])
    h = policy.step_length(1)
    assert np.allclose(policy.control_at_time(1, 7.5 * h, x), inner.trajectory.phases[1].u[7])
    assert policy.next_phase(1) == -1 and policy.reference(0).shape == (51, 2)
    options = mp.EventSimulatorOptions(max_time=float(solution.problem.switch_times()[1]))
    runs = [mp.PolicyRun(options=options, x0=np.array([dx, 0.0]), policy=policy) for dx in (0.0, -0.02)]
    results = mp.simulate_policies(system, runs, threads=2)
    alone = mp.EventSimulator(system, options).simulate(np.array([-0.02, 0.0]), policy)
    assert [len(r.events) for r in results] == [1, 1]
    assert np.array_equal(results[1].final_state, alone.final_state)


def test_a_python_guard_triggers_as_the_affine_one():
    guard = mp.PythonGuard(lambda x: x[0] - WALL, 2)
    assert not guard.has_gradient
    g, gradient = guard.evaluate(np.array([0.3, 2.0]))
    assert g == pytest.approx(0.3 - WALL) and np.allclose(gradient, [1.0, 0.0], atol=1e-9)
    law = lambda mode, t, x: np.array([1.0])  # noqa: E731
    options = mp.EventSimulatorOptions(max_time=2.0)
    a = mp.EventSimulator(cart_system("cpp"), options).simulate(0, np.zeros(2), law)
    b = mp.EventSimulator(cart_system("cpp", guard), options).simulate(0, np.zeros(2), law)
    assert len(a.events) == len(b.events) == 1
    assert abs(a.events[0].time - math.sqrt(2 * WALL)) < 1e-7  # CVODES's tolerance
    assert abs(b.events[0].time - a.events[0].time) < 1e-8
    exact = mp.PythonGuard(lambda x: x[0] ** 2 - 1.0, 2, lambda x: np.array([2 * x[0], 0.0]))
    assert exact.has_gradient and np.allclose(exact.evaluate(np.array([3.0, 0.0]))[1], [6.0, 0.0])


def test_a_python_guard_of_the_wrong_size_raises():
    law = lambda mode, t, x: np.array([1.0])  # noqa: E731
    two_values = mp.PythonGuard(lambda x: np.array([x[0], x[1]]), 2)
    with pytest.raises(ValueError, match=r"PythonGuard: g\(x\) returned shape \(2,\): expected a float"):
        mp.EventSimulator(cart_system("cpp", two_values)).simulate(0, np.zeros(2), law)
    short_gradient = mp.PythonGuard(lambda x: x[0], 2, lambda x: np.array([1.0]))
    with pytest.raises(ValueError, match=r"gradient\(x\) returned shape \(1,\): expected a 1-D array of 2"):
        short_gradient.evaluate(np.zeros(2))
    with pytest.raises(ValueError, match="guard state has size 3: expected 2"):
        mp.AffineGuard(np.array([1.0, 0.0]), 0.0).evaluate(np.zeros(3))
    # A guard on a state of another size than its mode's: the system's validation names it.
    with pytest.raises(ValueError, match="guard"):
        cart_system("cpp", mp.PythonGuard(lambda x: x[0], 3)).validate()

    # An exception in the guard names it (here raised where the mode starts, outside CVODES).
    def broken(x):
        raise ZeroDivisionError("no wall")

    with pytest.raises(RuntimeError, match="PythonGuard: ZeroDivisionError: no wall"):
        mp.EventSimulator(cart_system("cpp", mp.PythonGuard(broken, 2))).simulate(0, np.zeros(2), law)


def test_bad_input_is_a_value_error_naming_it():
    with pytest.raises(ValueError, match=r"mode 0 \(empty\) has no dynamics"):
        mp.HybridSystem(modes=[mp.Mode(name="empty")])
    with pytest.raises(ValueError, match="to_mode = 3"):
        mp.HybridSystem(
            modes=[mp.Mode(name="m", dynamics=mp.LinearOscillator(1.0))],
            transitions=[mp.Transition(from_mode=0, to_mode=3)],
        )
    with pytest.raises(ValueError, match="has no guard"):
        mp.EventSimulator(mp.make_linear_switching_system())  # switches at instants only
    with pytest.raises(ValueError, match="max_time"):
        mp.EventSimulator(cart_system(), mp.EventSimulatorOptions(max_time=-1.0))
    simulator = mp.EventSimulator(cart_system())
    with pytest.raises(ValueError, match="x0"):
        simulator.simulate(0, np.zeros(3), lambda mode, t, x: np.zeros(1))
    with pytest.raises(ValueError, match="initial_mode"):
        simulator.simulate(2, np.zeros(2), lambda mode, t, x: np.zeros(1))
    with pytest.raises(ValueError, match="law"):
        simulator.simulate(0, np.zeros(2), lambda mode, t, x: np.zeros(2))
    with pytest.raises(ValueError, match="policy has no phases"):
        simulator.simulate(np.zeros(2), mp.Policy())
    with pytest.raises(ValueError, match="^feedback_scale"):
        mp.PolicyOptions(feedback_scale=math.inf)
    problem = cart_problem(cart_system())
    problem.phases[1].mode = 1
    with pytest.raises(ValueError, match="mode"):
        problem.validate()
    problem = cart_problem(cart_system())
    trajectory = mp.HybridIlqr(mp.make_integrator("euler"), max_iterations=1).solve(problem)[1]
    with pytest.raises(ValueError, match="gains"):
        mp.Policy(problem, trajectory.trajectory, [np.zeros((50, 1, 2))])  # one phase of two
    with pytest.raises(ValueError, match="gains of phase 0"):
        mp.Policy(problem, trajectory.trajectory, [np.zeros((50, 2)), np.zeros((50, 2))])
    with pytest.raises(ValueError, match="phase = 5"):
        problem.dynamics(5)
