"""The module's surface: problems built from Python, arrays in and out, warm starts, the
models, the event simulator, and installation by cmake --install."""
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import multiphase as mp
from conftest import build_dir


def test_problem_from_python_equals_the_cpp_constructor():
    cpp = mp.make_linear_switching_problem()
    system = mp.HybridSystem()
    for k in (1.0, 2.0, 5.0):
        system.add_mode("k = %g" % k, mp.LinearOscillator(k))
    jump = mp.AffineJump(np.diag([1.0, 0.5]), np.zeros(2))
    for i in range(2):
        system.add_transition(mp.Transition(from_mode=i, to_mode=i + 1, jump=jump))
    cost = mp.QuadraticRunningCost(np.zeros((2, 2)), np.zeros(2), 0.1 * np.eye(1), np.zeros(1))
    phases = [
        mp.Phase(name=p.name, mode=j, running_cost=cost, steps=p.steps, duration=p.duration)
        for j, p in enumerate(cpp.phases)
    ]
    switches = [
        mp.Switch(via_cost=mp.QuadraticPointCost(np.diag([500.0, 0.0]), np.array([t, 0.0]))) for t in (2.0, 5.0)
    ]
    terminal = mp.QuadraticPointCost(500.0 * np.eye(2), np.array([-5.0, 0.0]))
    py = mp.HybridProblem(
        system=system, initial_state=np.zeros(2), phases=phases, switches=switches, terminal_cost=terminal
    )
    py.validate()
    assert [py.transition_index(j) for j in range(2)] == [0, 1]  # switch.transition = -1: found
    solver = mp.HybridIlqr(mp.make_integrator("euler"))
    assert solver.solve(py)[1].cost() == solver.solve(cpp)[1].cost()
    # The C++ system builder gives the same modes and transitions.
    built = mp.make_linear_switching_system()
    assert built.mode_count == 3 and built.transition_count == 2
    assert [t.from_mode for t in built.transitions] == [0, 1] and built.transitions[0].guard is None


def test_phases_refer_to_the_problem_and_validation_names_the_fault():
    problem = mp.make_linear_switching_problem()
    problem.phases[1].steps = 7
    assert problem.phases[1].steps == 7 and problem.total_steps == 207
    problem.set_durations(np.array([1.0, 2.0, 0.5]))
    assert np.allclose(problem.switch_times(), [1.0, 3.0, 3.5])
    problem.switches = [problem.switches[0]]
    with pytest.raises(ValueError, match="switch"):
        problem.validate()
    with pytest.raises(ValueError):
        mp.QuadraticPointCost(np.array([[1.0, 2.0], [0.0, 1.0]]), np.zeros(2))  # asymmetric


def test_copies_are_independent_but_share_the_models():
    problem = mp.make_linear_switching_problem()
    copy = __import__("copy").deepcopy(problem)
    copy.phases[0].steps = 10
    copy.phases[0].duration = 2.0
    assert problem.phases[0].steps == 100 and problem.phases[0].duration == 1.0
    assert copy.system is not None
    assert copy.dynamics(0).stiffness == problem.dynamics(0).stiffness == 1.0


def test_solution_arrays_and_warm_start():
    problem = mp.make_linear_switching_problem()
    solver = mp.HybridIlqr(mp.make_integrator("rk4"))
    summary, solution = solver.solve(problem)
    trajectory = solution.trajectory
    assert [p.x.shape for p in trajectory.phases] == [(101, 2)] * 3
    assert [p.u.shape for p in trajectory.phases] == [(100, 1)] * 3
    assert [g.shape for g in solution.gains] == [(100, 1, 2)] * 3
    assert np.isclose(trajectory.cost.total(), solution.cost())
    assert np.isclose(sum(p.step_cost.sum() for p in trajectory.phases), trajectory.cost.running)
    assert np.array_equal(trajectory.final_state, trajectory.phases[2].x[-1])
    # The feedback law at the optimal state is the optimal control; off it, the gains act.
    policy = solution.make_policy(problem)
    x = trajectory.phases[1].x[10]
    assert np.allclose(policy.control_at_step(1, 10, x), trajectory.phases[1].u[10])
    dx = np.array([0.01, -0.02])
    assert np.allclose(policy.control_at_step(1, 10, x + dx), trajectory.phases[1].u[10] + solution.gains[1][10] @ dx)
    assert policy.phase_count == 3 and policy.steps(1) == 100 and policy.mode(2) == 2
    assert [g.shape for g in policy.gains()] == [(100, 1, 2)] * 3
    # A warm start from the solution converges at once to the same J.
    again, warm = solver.solve(problem, trajectory.controls())
    assert len(again.iterations) <= 2 and np.isclose(warm.cost(), solution.cost(), rtol=1e-12)
    assert summary.brief_report().startswith("iLQR: CONVERGENCE")
    assert isinstance(summary.iterations[0], mp.IlqrIteration)
    with pytest.raises(ValueError):
        solver.solve(problem, [np.zeros((3, 1))])  # wrong number of phases and steps
    # The exact duration gradient at the solution, as the time optimizer computes it.
    gradient = mp.compute_duration_gradient(problem, solution.linearization)
    assert gradient.duration.shape == (3,) and np.all(np.isfinite(gradient.duration))


def test_step_returns_the_derivatives_of_the_euler_map():
    dynamics = mp.LinearOscillator(5.0)
    x, u, h = np.array([0.2, 0.1]), np.array([1.0]), 0.01
    f, fx, fu = dynamics.evaluate(x, u)
    r = mp.step(mp.make_integrator("euler"), dynamics, None, x, u, h)
    assert r.ok and np.allclose(r.x_next, x + h * f) and np.allclose(r.A, np.eye(2) + h * fx)
    assert np.allclose(r.B, h * fu) and np.allclose(r.F_h, f) and r.cost == 0.0
    with pytest.raises(ValueError, match="step length h"):
        mp.step(mp.make_integrator("euler"), dynamics, None, x, u, 0.0)


def test_brachiation_and_hopper_problems_build():
    problem = mp.make_brachiation_problem()
    assert problem.phase_count == 4 and problem.dynamics(0).state_size == 8
    assert [p.mode for p in problem.phases] == [0, 1, 0, 1]
    guess = mp.brachiation_guess_controls(problem.phases[0], 0, problem.initial_state)
    assert guess.shape == (problem.phases[0].steps, 2)
    assert mp.make_brachiation_system().transition_count == 2
    hopper = mp.make_hopper_problem()
    assert hopper.phase_count == 2 and isinstance(hopper.dynamics(0), mp.HopperFlight)
    assert isinstance(hopper.dynamics(1), mp.HopperStance)
    system = mp.make_hopper_system()
    assert system.transitions[mp.HOPPER_LIFTOFF].completes_cycle
    assert system.transitions[mp.HOPPER_TOUCHDOWN].direction == mp.CrossingDirection.FALLING


def test_hopper_event_simulation():
    params = mp.HopperParameters()
    initial = mp.compute_passive_initial_condition(params)
    simulator = mp.make_hopper_simulator(params)
    nominal = initial.nominal_control()
    result = simulator.simulate(
        mp.HOPPER_FLIGHT,
        initial.state,
        lambda mode, t, x: nominal,
        fall=mp.make_hopper_fall_predicate(),
        disturbance=None,
        t0=0.0,
    )
    assert result.termination == mp.SimulationTermination.TIME_LIMIT, result.brief_report()
    assert result.completed_cycles >= 10
    kinds = [e.transition for e in result.events[:4]]
    assert kinds == [mp.HOPPER_TOUCHDOWN, mp.HOPPER_LIFTOFF] * 2
    # The first touchdown at the passive flight time the initial condition was built for.
    assert abs(result.events[0].time - initial.flight_time) < 1e-6
    assert result.states.shape[1] == 10 and result.states.shape[0] == len(result.times)


def test_event_simulation_of_a_python_model():
    g, h0 = 9.81, 1.0
    ball = mp.PythonDynamics(lambda x, u: np.array([x[1], -g]), 2, 1)
    bounce = mp.Transition(
        name="bounce",
        from_mode=0,
        to_mode=0,
        guard=mp.PythonGuard(lambda x: x[0], 2),
        direction=mp.CrossingDirection.FALLING,
        jump=mp.AffineJump(np.diag([1.0, -0.8]), np.zeros(2)),
        completes_cycle=True,
    )
    system = mp.HybridSystem(modes=[mp.Mode(name="flight", dynamics=ball)], transitions=[bounce])
    simulator = mp.EventSimulator(system, mp.EventSimulatorOptions(max_time=1.0, control_interval=0.01))
    result = simulator.simulate(0, np.array([h0, 0.0]), lambda mode, t, x: np.zeros(1))
    assert result.completed_cycles == 1
    assert abs(result.events[0].time - np.sqrt(2 * h0 / g)) < 1e-8
    assert np.isclose(result.events[0].state_after[1], -0.8 * result.events[0].state_before[1])


def test_cmake_install_puts_an_importable_module_under_the_prefix(tmp_path):
    cmake = os.environ.get("MULTIPHASE_CMAKE", "cmake")
    subprocess.run(
        [cmake, "--install", str(build_dir()), "--prefix", str(tmp_path), "--component", "python"],
        check=True,
        capture_output=True,
    )
    installed = list(tmp_path.glob("lib/python3*/*-packages/multiphase*.so"))
    assert len(installed) == 1, list(tmp_path.rglob("*"))
    env = dict(os.environ, PYTHONPATH=str(installed[0].parent))
    # From the prefix, not from the current directory (ctest runs in build/python).
    out = subprocess.run(
        [sys.executable, "-c", "import multiphase; print(multiphase.__file__)"],
        env=env,
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=True,
    )
    assert pathlib.Path(out.stdout.strip()) == installed[0]
