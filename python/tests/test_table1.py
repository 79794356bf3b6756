"""Table I from Python against the C++ study's own result file (studies/table1_linear.cc in its
quick mode: step 0.05 s, one linearization thread, 40 iterations of the paper's descent, 10 of
L-BFGS). The same C++ code runs on both sides, so the numbers agree to rounding or better."""
import numpy as np
import pytest

import multiphase as mp

STEP = 0.05  # the study's --quick step
GD, LBFGS = mp.TemporalMethod.GRADIENT_DESCENT, mp.TemporalMethod.LBFGS
QUICK_ITERATIONS = {GD: 40, LBFGS: 10}  # the study's --quick caps of the outer iterations


def close(a, b, rel):
    return np.all(np.abs(np.asarray(a) - np.asarray(b)) <= rel * np.abs(np.asarray(b)))


@pytest.fixture(scope="module")
def problem():
    return mp.make_linear_switching_problem(mp.LinearSwitchingParameters(step=STEP))


def inner():
    ilqr = mp.LinearSwitchingSolverSettings().ilqr  # the model's, as the study's
    ilqr.num_threads = 1  # the study's quick runs: --threads 1
    return ilqr


def time_optimization(method):
    """The model's settings of the study's descent or L-BFGS, capped as the study's --quick."""
    o = mp.LinearSwitchingSolverSettings(ilqr=inner()).time_optimization(method)
    o.max_iterations = min(o.max_iterations, QUICK_ITERATIONS[method])
    return o


@pytest.mark.parametrize("integrator", ["euler", "cvodes_bdf"])
def test_complete_fixed_time_equals_the_study(problem, table1_result, integrator):
    solver = mp.HybridIlqr(mp.make_integrator(integrator), inner())
    summary, solution = solver.solve(problem)
    assert summary.termination == mp.IlqrTermination.CONVERGENCE, summary.brief_report()
    expected = table1_result["table1.complete_fixed.J"][integrator]
    assert abs(solution.cost() - expected) <= 1e-12 * abs(expected)
    assert len(summary.iterations) == table1_result["table1.complete_fixed.iterations"][integrator]


@pytest.mark.parametrize("integrator", ["euler", "cvodes_bdf"])
def test_individual_fixed_time_equals_the_study(problem, table1_result, integrator):
    solver = mp.HybridIlqr(mp.make_integrator(integrator), inner())
    individual = mp.solve_individually(problem, solver)
    assert individual.is_solution_usable(), individual.message
    expected = table1_result["table1.ind_fixed.J"][integrator]
    assert abs(individual.cost() - expected) <= 1e-12 * abs(expected)
    assert close(individual.phase_costs, table1_result["table1.ind_fixed.phase_costs"][integrator], 1e-12)


@pytest.mark.parametrize("integrator", ["euler", "cvodes_bdf"])
@pytest.mark.parametrize("method,suffix", [(GD, ""), (LBFGS, "_lbfgs")])
def test_time_optimization_reaches_the_study_switch_times(problem, table1_result, integrator, method, suffix):
    optimizer = mp.TemporalOptimizer(mp.make_integrator(integrator), time_optimization(method))
    summary, solution = optimizer.solve(problem)
    assert summary.is_solution_usable(), summary.brief_report()
    row = "table1.complete_timeopt" + suffix
    assert close(solution.problem.switch_times(), table1_result[row + ".T"][integrator], 1e-10)
    assert close(solution.solution.cost(), table1_result[row + ".J"][integrator], 1e-10)
    assert len(summary.iterations) - 1 == table1_result[row + ".outer_iterations"][integrator]

    summaries, individual = mp.solve_individually_timed(problem, optimizer)
    assert individual.is_solution_usable(), individual.message
    assert len(summaries) == problem.phase_count
    row = "table1.ind_timeopt" + suffix
    assert close(individual.problem.switch_times(), table1_result[row + ".T"][integrator], 1e-10)
    assert close(individual.cost(), table1_result[row + ".J"][integrator], 1e-10)


def test_converged_time_optimization_reaches_the_study_stationary_point(table1_result):
    # The study's row (4) analysis: L-BFGS with its Newton endgame run to convergence on rk4, at
    # each step count of its quick scan.
    scan = table1_result["table1.stationary_point.vs_steps"]["rk4"]
    assert len(scan) >= 2
    optimizer = mp.TemporalOptimizer(mp.make_integrator("rk4"), inner=inner())
    for row in scan:
        n = row["steps_per_phase"]
        problem = mp.make_linear_switching_problem(mp.LinearSwitchingParameters(step=1.0 / n))
        summary, solution = optimizer.solve(problem)
        assert summary.termination == mp.TemporalTermination.CONVERGENCE, summary.brief_report()
        assert row["termination"].startswith("CONVERGENCE")
        assert close(solution.problem.switch_times(), row["T"], 1e-9)
        assert close(solution.solution.cost(), row["J"], 1e-10)
        curvature = mp.analyze_curvature(optimizer, solution)
        assert curvature.classification == row["curvature"]
        assert close(curvature.eigenvalues, row["eigenvalues"], 1e-6)


@pytest.mark.parametrize("integrator", ["euler", "cvodes_bdf"])
def test_the_four_ways_of_compare_methods_give_the_study_rows(problem, table1_result, integrator):
    # Rows (1)-(4) as the study runs them: compare_methods with the paper's descent, every timed
    # way from the nominal controls, against the numbers of the study's quick run.
    ways = mp.compare_methods(
        problem,
        mp.make_integrator(integrator),
        inner(),
        time_optimization(GD),
        mp.MethodComparisonOptions(
            complete_timed_start=mp.TimedStart.NOMINAL,
            individual_timed_start=mp.TimedStart.NOMINAL,
            analyze_complete_curvature=True,
        ),
    )
    assert ways.is_solution_usable(), ways.message
    study = {
        row: table1_result[row + ".J"][integrator]
        for row in ("table1.complete_fixed", "table1.ind_fixed", "table1.complete_timeopt", "table1.ind_timeopt")
    }
    assert close(ways.complete_fixed.solution.cost(), study["table1.complete_fixed"], 1e-12)
    assert close(ways.individual_fixed.solution.cost(), study["table1.ind_fixed"], 1e-12)
    assert close(ways.complete_timed.solution.solution.cost(), study["table1.complete_timeopt"], 1e-12)
    assert close(ways.individual_timed.solution.cost(), study["table1.ind_timeopt"], 1e-12)
    assert close(
        ways.complete_timed.solution.problem.switch_times(),
        table1_result["table1.complete_timeopt.T"][integrator],
        1e-12,
    )
    assert close(
        ways.individual_timed.solution.problem.switch_times(), table1_result["table1.ind_timeopt.T"][integrator], 1e-12
    )
    assert (
        ways.complete_timed.curvature.classification == table1_result["table1.complete_timeopt.curvature"][integrator]
    )
    assert len(ways.individual_timed.phase_summaries) == problem.phase_count
