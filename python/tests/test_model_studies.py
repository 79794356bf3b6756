"""What a per-sample uncertainty study calls from Python: a hopper with changed masses, inertias
and weights through the one-cycle optimizations, the feedback designs and the event-based runs
(models/hopper_analysis.h); a brachiation problem with changed weights through the individual and
the complete optimization. Coarse steps and short runs: the plumbing, not the paper's numbers."""
import numpy as np
import pytest

import multiphase as mp

DESIGNS = [mp.HopperFeedback.ONE_CYCLE, mp.HopperFeedback.PERIODIC, mp.HopperFeedback.PERIODIC_BRYSON]


@pytest.fixture(scope="module")
def hopper():
    params = mp.HopperParameters(m_b=16.0, m_l=1.4, I_b=0.62, I_l=0.21, r0=0.76)
    task = mp.HopperTaskParameters(dt=5e-3, Q_T1_1=2e4, R=np.array([2e-3, 1e-5, 1e-7, 1e-9]))
    task.Q_Tf = 1.5 * task.Q_Tf  # a whole vector: its entries are a read-only view
    with pytest.raises(ValueError, match="read-only"):
        task.Q_Tf[1] = 0.0
    initial = mp.compute_passive_initial_condition(params, task)
    problem = mp.make_hopper_problem(params, task, initial)
    integrator = mp.make_integrator("rk4")
    solver = mp.HybridIlqr(integrator)
    optimizer = mp.TemporalOptimizer(integrator, max_iterations=3)
    summary, fixed = solver.solve(problem)
    assert summary.is_solution_usable(), summary.brief_report()
    complete_summary, complete = optimizer.solve(problem, fixed.trajectory.controls())
    assert complete_summary.is_solution_usable(), complete_summary.brief_report()
    individual = mp.solve_individually(problem, solver)
    assert individual.is_solution_usable(), individual.message
    summaries, timed = mp.solve_individually_timed(problem, optimizer, individual.combined.trajectory.controls())
    assert timed.is_solution_usable(), timed.message
    assert len(summaries) == 2
    cycles = {
        "complete_timeopt": mp.NominalCycle.of(complete.problem, complete.solution),
        "ind_timeopt": mp.NominalCycle.of(timed.problem, timed.combined),
    }
    return dict(
        params=params, task=task, initial=initial, problem=problem, integrator=integrator, cycles=cycles, fixed=fixed
    )


def test_a_hopper_with_other_parameters_is_optimized(hopper):
    problem, params = hopper["problem"], hopper["params"]
    assert problem.dynamics(0).state_size == 10
    # The parameters reached the problem: the touchdown jump and the running cost use them.
    default = mp.make_hopper_problem(mp.HopperParameters(), mp.HopperTaskParameters(dt=5e-3))
    assert not np.allclose(problem.initial_state, default.initial_state)
    assert abs(problem.initial_state[1] - params.r0 * np.cos(hopper["task"].th0)) < 1e-12
    for name, cycle in hopper["cycles"].items():
        T = cycle.problem.switch_times()
        assert T.shape == (2,) and 0 < T[0] < T[1], name
        assert cycle.trajectory.cost.total() > 0
        assert [g.shape[1:] for g in cycle.gains] == [(4, 10)] * 2


def test_hopper_controllers_run_on_the_event_based_dynamics(hopper):
    cycles, task = hopper["cycles"], hopper["task"]
    names = [mp.hopper_feedback_name(d) for d in DESIGNS]
    controllers = {
        mp.hopper_feedback_name(d): {
            c: mp.design_cycle_controller(cycle, mp.hopper_cycle_design(d, task), hopper["integrator"])
            for c, cycle in cycles.items()
        }
        for d in DESIGNS
    }
    one = controllers["one_cycle"]["complete_timeopt"]
    periodic = controllers["periodic"]["complete_timeopt"]
    assert np.isfinite(one.time_based_radius) and np.isnan(periodic.time_based_radius)
    assert periodic.periodic.converged, periodic.periodic.brief_report()
    assert periodic.event_based_radius < 1 and one.max_gain_by_state[0] == 0.0  # x: not fed back
    assert periodic.policy.options.indexing == mp.PolicyIndexing.TIME_SINCE_EVENT
    assert periodic.policy.options.cyclic

    options = mp.HopperRunOptions(
        multicycle_time=3.0,
        push_time=2.5,
        gain_scan_cases=["complete_timeopt"],
        gain_scales=[0.0],
        simulator=mp.EventSimulatorOptions(sample_interval=0.01),
    )
    system = hopper["problem"].system
    batch = mp.make_hopper_runs(hopper["params"], controllers, hopper["initial"].state, options)
    assert len(batch) == 2 * len(names) * len(cycles) + 1
    runs = batch.simulate(system, threads=2)
    assert set(runs) == set(batch.keys)
    for d in names:
        for c in cycles:
            run = runs[mp.RunKey(d, c, mp.HOPPER_MULTICYCLE)]
            push = runs[mp.RunKey(d, c, mp.HOPPER_PUSH, 1.0)]
            metrics = mp.measure_hopper_run(run, hopper["initial"].state)
            assert metrics.hops == run.completed_cycles >= 1
            assert len(metrics.liftoff_deviations) == metrics.hops
            survived = push.termination == mp.SimulationTermination.TIME_LIMIT
            assert survived == (push.final_time >= options.push_time - 1e-9)
    # The periodic design on the complete cycle hops on and survives the pushes.
    best = runs[mp.RunKey("periodic", "complete_timeopt", mp.HOPPER_MULTICYCLE)]
    assert best.termination == mp.SimulationTermination.TIME_LIMIT, best.brief_report()
    assert (
        runs[mp.RunKey("periodic", "complete_timeopt", mp.HOPPER_PUSH)].termination
        == mp.SimulationTermination.TIME_LIMIT
    )
    assert mp.RunKey("one_cycle", "complete_timeopt", mp.HOPPER_MULTICYCLE, 0.0) in runs
    # A run of the same policy by hand gives the batch's result.
    simulator = mp.EventSimulator(system, mp.EventSimulatorOptions(max_time=3.0, sample_interval=0.01))
    alone = simulator.simulate(hopper["initial"].state, periodic.policy, fall=mp.make_hopper_fall_predicate())
    assert np.allclose(alone.final_state, best.final_state, rtol=0, atol=1e-9)
    passive = mp.simulate_passive_hopper(system, hopper["initial"], mp.EventSimulatorOptions(), 3.0)
    assert passive.completed_cycles >= 5


def test_hopper_run_options_are_checked():
    with pytest.raises(ValueError, match="push_time"):
        mp.HopperRunOptions(push_time=0.0)
    with pytest.raises(ValueError, match="already in the batch"):
        batch = mp.PolicyBatch()
        batch.add(mp.RunKey("a", "b", "c"), mp.PolicyRun())
        batch.add(mp.RunKey("a", "b", "c", 1.0), mp.PolicyRun())
    with pytest.raises(ValueError, match="m_l"):
        mp.HopperParameters(m_l=0.0)


def test_brachiation_with_other_weights_is_optimized():
    task = mp.BrachiationTaskParameters(
        bar_distances=[0.45, 0.40],
        durations=[2.0, 0.6],
        step=0.01,
        R1=np.array([2e-4, 1e-4]),
        R2=0.02,
        via_weights=np.array([800.0, 800.0, 1.0, 1.0]),
        time_weight=1.5,
    )
    parameters = mp.BrachiationParameters()
    problem = mp.make_brachiation_problem(parameters, task)
    assert problem.phases[0].time_cost_weight == 1.5 and problem.phase_count == 2
    integrator = mp.make_integrator("rk4")
    solver = mp.HybridIlqr(integrator, max_iterations=20)
    # The individual optimization from the model's first guess for each swing.
    individual = mp.solve_individually(
        problem,
        integrator,
        lambda sub, j: solver.solve(sub, [mp.brachiation_guess_controls(sub.phases[0], j, sub.initial_state)]),
    )
    assert individual.is_solution_usable(), individual.message
    assert len(individual.phase_costs) == 2
    optimizer = mp.TemporalOptimizer(integrator, max_iterations=2, inner=mp.IlqrOptions(max_iterations=20))
    summary, complete = optimizer.solve(problem, individual.combined.trajectory.controls())
    assert summary.is_solution_usable(), summary.brief_report()
    assert complete.solution.cost() < individual.cost()
    assert complete.problem.switch_times().shape == (2,)
