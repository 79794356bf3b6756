"""What a new user found silently wrong (issue 25, item 6), each now an error that names it: a
policy built on the wrong problem, a negative time weight, and a model failure in the event
simulator."""
import numpy as np
import pytest

import multiphase as mp


def test_a_negative_time_weight_is_rejected_naming_the_phase():
    problem = mp.make_linear_switching_problem()
    problem.phases[1].time_cost_weight = -1.0
    with pytest.raises(ValueError, match=r"phase 1 \(mode 2\) time_cost_weight = -1: must be >= 0"):
        problem.validate()
    with pytest.raises(ValueError, match="time_cost_weight = -1"):
        mp.TemporalOptimizer(mp.make_integrator("euler")).solve(problem)


def test_a_policy_of_a_time_optimization_needs_the_solved_problem():
    problem = mp.make_linear_switching_problem()
    for phase in problem.phases:
        phase.time_cost_weight = 1.0
    options = mp.TemporalOptions(max_iterations=5)
    summary, solution = mp.TemporalOptimizer(mp.make_integrator("euler"), options).solve(problem)
    assert summary.is_solution_usable(), summary.brief_report()
    tau = solution.problem.durations()
    assert not np.allclose(tau, problem.durations())
    assert np.array_equal([p.duration for p in solution.solution.trajectory.phases], tau)
    # The input problem has the same step counts, but not the durations the controls are for.
    with pytest.raises(
        ValueError, match=r"policy phase 0: the problem's duration 1 differs from " r"the reference trajectory's"
    ):
        solution.solution.make_policy(problem)
    with pytest.raises(ValueError, match="differs from the reference trajectory's"):
        mp.Policy(problem, solution.solution.trajectory, solution.solution.gains)
    policy = solution.solution.make_policy(solution.problem)
    assert policy.duration(0) == tau[0]


def singular_system(kind):
    """y' = v, v' = -9.81, from a Python model that is NaN (or raises) below y = 0.5."""

    def f(x, u):
        if x[0] < 0.5:
            if kind == "raises":
                raise ZeroDivisionError("undefined below 0.5")
            return np.array([x[1], np.nan])
        return np.array([x[1], -9.81])

    model = mp.PythonDynamics(f, 2, 1)
    return mp.HybridSystem(modes=[mp.Mode(name="singular", dynamics=model)])


@pytest.mark.parametrize("kind", ["nan", "raises"])
def test_the_event_simulator_names_a_model_failure_at_once(kind):
    simulator = mp.EventSimulator(singular_system(kind), mp.EventSimulatorOptions(max_time=2.0))
    run = simulator.simulate(0, np.array([1.0, 0.0]), lambda mode, t, x: np.zeros(1))
    assert run.termination == mp.SimulationTermination.NUMERICAL_FAILURE, run.brief_report()
    assert "CV_TOO_MUCH_WORK" not in run.message
    expected = (
        "ZeroDivisionError: undefined below 0.5"
        if kind == "raises"
        else "mode 0 (singular): non-finite right-hand side"
    )
    assert expected in run.message, run.message
    # About 7 CVODES steps per control sample, as the run needs (it ran into 26,000 before).
    assert run.internal_steps < 10 * run.control_samples, run.brief_report()
    assert abs(run.final_time - np.sqrt(2 * 0.5 / 9.81)) < 0.05
