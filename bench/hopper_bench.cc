// The hopper's feedback machinery: the periodic event-based gains of one cycle (490 steps,
// 10 states, 4 controls) from a given linearization, and the event simulator's cost per
// simulated second of hopping under the time-indexed law (touchdown and lift-off located by
// CVODES root finding, the law sampled every 1 ms).
#include <benchmark/benchmark.h>

#include "hybrid/periodic_gains.h"
#include "hybrid/rollout.h"
#include "integrators/integrator_factory.h"
#include "models/hopper.h"

namespace multiphase {
namespace {

struct PassiveCycle {
  HopperParameters params;
  HopperInitialCondition initial;
  HybridProblem problem;
  Trajectory trajectory;
  Linearization linearization;
};

const PassiveCycle& Cycle() {
  static const PassiveCycle cycle = [] {
    PassiveCycle c;
    c.initial = ComputePassiveInitialCondition(c.params, {});
    c.problem = MakeHopperProblem(c.params, {}, c.initial);
    auto rk4 = MakeIntegrator("rk4");
    TrajectoryEvaluator evaluator(*rk4, 1);
    std::string error;
    if (!evaluator.Rollout(c.problem, NominalControls(c.problem), &c.trajectory, &error) ||
        !evaluator.Linearize(c.problem, c.trajectory, &c.linearization, &error))
      throw std::runtime_error(error);
    return c;
  }();
  return cycle;
}

void BM_PeriodicGains(benchmark::State& state) {
  const PassiveCycle& c = Cycle();
  const CycleEvents events = MakeCycleEvents(c.problem, c.trajectory, kHopperLiftoff);
  PeriodicGainSummary summary;
  for (auto _ : state) {
    Policy policy;
    summary = ComputePeriodicGains(c.problem, c.trajectory, c.linearization, events, {}, &policy);
    benchmark::DoNotOptimize(policy);
  }
  state.counters["cycles"] = summary.cycles;
  state.counters["per_step_per_cycle"] = benchmark::Counter(
      c.problem.total_steps() * summary.cycles,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PeriodicGains)->Unit(benchmark::kMillisecond);

void BM_EventSimulationPerSecond(benchmark::State& state) {
  const PassiveCycle& c = Cycle();
  EventSimulatorOptions options;  // the study's: Adams, rtol 1e-10, atol 1e-12, 1 ms samples
  options.max_time = 10.0;
  options.sample_interval = 0.01;
  const EventSimulator simulator = MakeHopperSimulator(c.params, options);
  const Vector u = c.initial.nominal_control();
  const Vector x0 = c.initial.state;
  // A linear law on the state, so that every sample does the work a feedback law does.
  const Matrix L = Matrix::Constant(hopper::kControls, hopper::kStates, 1e-9);
  double simulated = 0.0;
  for (auto _ : state) {
    const SimulationResult r = simulator.Simulate(
        kHopperFlight, x0, [&](int, double, const Vector& x) { return Vector(u + L * (x - x0)); });
    simulated = r.final_time;
    benchmark::DoNotOptimize(r.final_state);
  }
  state.counters["simulated_s"] = simulated;
  state.counters["wall_per_simulated_s"] = benchmark::Counter(
      simulated, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EventSimulationPerSecond)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace multiphase
