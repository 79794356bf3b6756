"""Results that keep their problem: make_policy() without one, time arrays, pickle, save and
load; and the names made consistent (the deprecated ones still work, warning)."""
import copy
import pickle
import warnings

import numpy as np
import pytest

import multiphase as mp


def cart_problem():
    """The README's cart bouncing off a wall, its model as matrices (so that it pickles)."""
    system = mp.HybridSystem()
    system.add_mode(
        "cart", mp.LinearDynamics(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]), np.zeros(2))
    )
    system.add_transition(
        mp.Transition(
            name="bounce",
            guard=mp.AffineGuard(np.array([1.0, 0.0]), -1.0),
            direction=mp.CrossingDirection.RISING,
            jump=mp.AffineJump(np.diag([1.0, -0.8]), np.zeros(2)),
        )
    )
    effort = mp.QuadraticRunningCost(np.zeros((2, 2)), np.zeros(2), 0.01 * np.eye(1), np.zeros(1))
    return mp.HybridProblem(
        system=system,
        initial_state=np.zeros(2),
        initial_time=0.5,
        phases=[
            mp.Phase(
                mode=0,
                running_cost=effort,
                steps=20,
                duration=1.0,
                time_cost_weight=0.5,
                control_lower=np.array([-5.0]),
                control_upper=np.array([5.0]),
            ),
            mp.Phase(mode=0, running_cost=effort, steps=30, duration=1.5, time_cost_weight=0.5),
        ],
        switches=[mp.Switch(via_cost=mp.QuadraticPointCost(np.diag([1e3, 0.0]), np.array([1.0, 0.0])))],
        terminal_cost=mp.QuadraticPointCost(1e3 * np.eye(2), np.zeros(2)),
    )


@pytest.fixture(scope="module")
def timed():
    problem = cart_problem()
    summary, solution = mp.TemporalOptimizer(mp.make_integrator("rk4")).solve(problem)
    assert summary.is_solution_usable(), summary.brief_report()
    return problem, summary, solution


def same_policy(a, b, problem):
    for j in range(problem.phase_count):
        assert a.duration(j) == b.duration(j)
        assert np.array_equal(a.feedforward(j), b.feedforward(j))
        assert np.array_equal(a.reference(j), b.reference(j))
    for ga, gb in zip(a.gains(), b.gains()):
        assert np.array_equal(ga, gb)


def test_a_solution_makes_its_policy_without_the_problem(timed):
    problem, _, solution = timed
    inner = solution.solution
    # The inner solution keeps the problem at the optimized durations, not the one given.
    assert np.array_equal(inner.problem.durations(), solution.problem.durations())
    assert not np.array_equal(inner.problem.durations(), problem.durations())
    options = mp.PolicyOptions(indexing=mp.PolicyIndexing.TIME_SINCE_EVENT)
    same_policy(inner.make_policy(options), inner.make_policy(solution.problem, options), solution.problem)
    same_policy(solution.make_policy(), inner.make_policy(solution.problem), solution.problem)
    assert inner.make_policy(options=options).options.indexing == options.indexing
    # The README's replay, without handing the problem back.
    T = solution.problem.switch_times()
    run = mp.EventSimulator(solution.problem.system, mp.EventSimulatorOptions(max_time=T[-1])).simulate(
        problem.initial_state, inner.make_policy(options), t0=problem.initial_time
    )
    assert run.events[0].time == pytest.approx(T[0], abs=1e-3)


def test_time_arrays(timed):
    _, _, solution = timed
    inner, problem = solution.solution, solution.problem
    T = problem.switch_times()
    x0 = inner.state_times(0)
    assert x0.shape == (21,) and x0[0] == problem.initial_time and x0[-1] == T[0]
    assert np.allclose(np.diff(x0), problem.phases[0].step_length)
    u1 = inner.control_times(1)
    assert u1.shape == (30,) and u1[0] == T[0]
    assert u1[-1] == pytest.approx(T[1] - problem.phases[1].step_length)
    states, times = inner.trajectory.stacked_states(), inner.state_times()
    assert states.shape == (21 + 31, 2) and times.shape == (52,)
    assert np.array_equal(states[21], inner.trajectory.phases[1].x[0])
    assert times[20] == times[21] == T[0]  # the switch: pre- and post-jump states
    assert np.array_equal(inner.control_times(), inner.trajectory.control_times(problem))
    assert inner.trajectory.stacked_controls().shape == (50, 1)
    with pytest.raises(ValueError, match="phase = 2: expected in"):
        inner.state_times(2)
    other = copy.copy(problem)
    other.phases[0].steps = 10
    with pytest.raises(ValueError, match="trajectory phase 0 states has size 21: expected 11"):
        inner.trajectory.state_times(other)


def round_trips(obj, tmp_path, like=None):
    """obj through pickle, .npz and .json."""
    out = [pickle.loads(pickle.dumps(obj))]
    for suffix in (".npz", ".json"):
        path = tmp_path / ("saved" + suffix)
        obj.save(path)
        out.append(type(obj).load(path, like) if like is not None else type(obj).load(path))
    return out


def test_solutions_round_trip(timed, tmp_path):
    problem, summary, solution = timed
    inner = solution.solution
    for back in round_trips(inner, tmp_path, like=problem):
        assert back.cost() == inner.cost()
        for a, b in zip(back.trajectory.phases, inner.trajectory.phases):
            assert np.array_equal(a.x, b.x) and np.array_equal(a.u, b.u)
            assert np.array_equal(a.step_cost, b.step_cost)
        assert back.trajectory.cost.switch_via == inner.trajectory.cost.switch_via
        for a, b in zip(back.gains, inner.gains):
            assert np.array_equal(a, b)
        for a, b in zip(back.update_feedforward, inner.update_feedforward):
            assert np.array_equal(a, b)
        # The problem comes back: whole from pickle (every part here pickles), its numbers on
        # `like` from a file; the policy is the same.
        assert np.array_equal(back.problem.durations(), inner.problem.durations())
        assert back.problem.initial_time == 0.5
        same_policy(back.make_policy(), inner.make_policy(), inner.problem)
        assert back.linearization is None  # derivatives are not kept
    for back in round_trips(solution, tmp_path, like=problem):
        assert back.solution.cost() == solution.solution.cost()
        assert np.array_equal(back.problem.durations(), solution.problem.durations())
        assert np.array_equal(back.gradient.duration, solution.gradient.duration)
        assert back.inner_summary.final_cost == solution.inner_summary.final_cost
        same_policy(back.make_policy(), solution.make_policy(), solution.problem)
    # Without `like` a file gives the numbers but no problem to make a policy with.
    inner.save(tmp_path / "alone.npz")
    alone = mp.IlqrSolution.load(tmp_path / "alone.npz")
    assert alone.problem is None and alone.cost() == inner.cost()
    with pytest.raises(ValueError, match="the solution has no problem"):
        alone.make_policy()
    same_policy(alone.make_policy(solution.problem), inner.make_policy(), inner.problem)


def test_summaries_and_simulations_round_trip(timed, tmp_path):
    _, summary, solution = timed
    for back in round_trips(summary, tmp_path):
        assert back.brief_report() == summary.brief_report()
        assert back.termination == summary.termination and back.method == summary.method
        assert [i.cost for i in back.iterations] == [i.cost for i in summary.iterations]
        assert np.array_equal(back.final_durations, summary.final_durations)
    for back in round_trips(solution.inner_summary, tmp_path):
        assert back.brief_report() == solution.inner_summary.brief_report()
        assert len(back.iterations) == len(solution.inner_summary.iterations)
    T = solution.problem.switch_times()
    run = mp.EventSimulator(solution.problem.system, mp.EventSimulatorOptions(max_time=T[-1])).simulate(
        np.zeros(2), solution.make_policy()
    )
    for back in round_trips(run, tmp_path):
        assert back.brief_report() == run.brief_report()
        assert np.array_equal(back.times, run.times) and np.array_equal(back.states, run.states)
        assert back.modes == run.modes and back.termination == run.termination
        assert [e.time for e in back.events] == [e.time for e in run.events]
        assert np.array_equal(back.events[0].state_after, run.events[0].state_after)


def test_problems_round_trip(tmp_path):
    problem = cart_problem()
    whole = pickle.loads(pickle.dumps(problem))  # every part of this one pickles
    solver = mp.HybridIlqr(mp.make_integrator("rk4"))
    assert solver.solve(whole)[1].cost() == solver.solve(problem)[1].cost()
    problem.save(tmp_path / "problem.json")
    numbers = mp.HybridProblem.load(tmp_path / "problem.json")
    assert numbers.system is None and numbers.phases[0].steps == 20
    assert np.array_equal(numbers.phases[0].control_upper, [5.0])
    changed = copy.copy(problem)
    changed.set_durations(np.array([0.7, 1.1]))
    changed.save(tmp_path / "changed.npz")
    back = mp.HybridProblem.load(tmp_path / "changed.npz", like=problem)
    assert np.array_equal(back.durations(), [0.7, 1.1]) and back.system is not None
    assert solver.solve(back)[1].cost() == solver.solve(changed)[1].cost()
    with pytest.raises(ValueError, match="the saved problem has 2 phases and 1 switches"):
        mp.HybridProblem.load(tmp_path / "changed.npz", like=mp.make_linear_switching_problem())
    with pytest.raises(ValueError, match="holds a HybridProblem: expected IlqrSolution"):
        mp.IlqrSolution.load(tmp_path / "changed.npz")
    with pytest.raises(ValueError, match="expected a name ending in .npz or .json"):
        problem.save(tmp_path / "problem.txt")


def test_parts_without_pickle_support_are_named():
    """A C++ model without pickle support (models/, an extension module of one's own) cannot be
    pickled, nor a problem holding it; a solution on it pickles without its problem."""
    problem = mp.make_linear_switching_problem()
    with pytest.raises(TypeError, match="LinearOscillator"):
        pickle.dumps(problem)
    _, solution = mp.HybridIlqr(mp.make_integrator("euler")).solve(problem)
    back = pickle.loads(pickle.dumps(solution))
    assert back.problem is None and back.cost() == solution.cost()
    same_policy(back.make_policy(problem), solution.make_policy(), problem)


def module_level_f(x, u):
    return np.array([x[1], u[0]])


def test_python_parts_pickle_by_reference():
    d = pickle.loads(pickle.dumps(mp.PythonDynamics(module_level_f, 2, 1)))
    assert np.allclose(d.evaluate(np.array([1.0, 2.0]), np.array([3.0]))[0], [2.0, 3.0])
    with pytest.raises(Exception, match="lambda|local"):
        pickle.dumps(mp.PythonDynamics(lambda x, u: x, 2, 1))


def test_old_names_warn_and_keep_their_results():
    problem = mp.make_linear_switching_problem(mp.LinearSwitchingParameters(step=0.05))
    optimizer = mp.TemporalOptimizer(mp.make_integrator("euler"))
    summaries, individual = mp.solve_individually_timed(problem, optimizer)
    assert len(summaries) == 3 and isinstance(summaries[0], mp.TemporalSummary)
    with pytest.warns(DeprecationWarning, match="solve_individually_timed"):
        old, old_summaries = mp.solve_individually_with_time_optimization(problem, optimizer)
    assert old.cost() == individual.cost() and len(old_summaries) == 3
    _, solution = mp.HybridIlqr(mp.make_integrator("euler")).solve(problem)
    with pytest.warns(DeprecationWarning, match="update_feedforward"):
        old = solution.feedforward
    for a, b in zip(old, solution.update_feedforward):
        assert np.array_equal(a, b)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        solution.update_feedforward  # the new name does not warn
