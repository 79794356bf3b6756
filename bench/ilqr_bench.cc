// Time per iLQR iteration (linearization + backward pass + line search) against the number of
// steps N, on the linear switching problem and on an 8-state, 2-input nonlinear problem, for
// euler and cvodes_bdf, with one and two linearization threads. Reported per iteration (manual
// time) and per step (counter per_step_us): linear growth in N means a constant per_step_us.
#include <benchmark/benchmark.h>

#include "hybrid/ilqr.h"
#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "models/test_models.h"

namespace multiphase {
namespace {

HybridProblem LinearProblem(int steps) {
  LinearSwitchingParameters p;
  p.step = 3.0 / steps;
  return MakeLinearSwitchingProblem(p);
}

// Two phases of coupled pendula (different couplings), an identity jump, a via point and a
// terminal target: the brachiation model's size.
HybridProblem PendulaProblem(int steps) {
  auto system = std::make_shared<HybridSystem>();
  for (double coupling : {4.0, 2.0}) {
    system->AddMode("coupling " + std::to_string(coupling),
                    std::make_shared<CoupledPendula>(CoupledPendulaModel{9.81, coupling, 0.05}));
  }
  Transition identity;
  identity.to_mode = 1;
  system->AddTransition(identity);
  HybridProblem problem;
  problem.system = system;
  problem.initial_state = Vector::Zero(8);
  const auto cost =
      std::make_shared<QuadraticRunningCost>(0.1 * Matrix::Identity(8, 8), Vector::Zero(8),
                                             0.01 * Matrix::Identity(2, 2), Vector::Zero(2));
  for (int mode : {0, 1}) {
    Phase phase;
    phase.mode = mode;
    phase.running_cost = cost;
    phase.steps = steps / 2;
    phase.duration = 1.0;
    problem.phases.push_back(phase);
  }
  Switch s;
  s.via_cost =
      std::make_shared<QuadraticPointCost>(10.0 * Matrix::Identity(8, 8), Vector::Constant(8, 0.3));
  problem.switches.push_back(s);
  problem.terminal_cost = std::make_shared<QuadraticPointCost>(10.0 * Matrix::Identity(8, 8),
                                                               Vector::Constant(8, -0.2));
  return problem;
}

void BM_IlqrIteration(benchmark::State& state, const std::string& integrator_name, bool nonlinear) {
  const int steps = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const HybridProblem problem = nonlinear ? PendulaProblem(steps) : LinearProblem(steps);
  auto integrator = MakeIntegrator(integrator_name);
  IlqrOptions options;
  options.num_threads = threads;
  options.max_iterations = 3;
  HybridIlqr solver(*integrator, options);
  double per_iteration = 0.0;
  for (auto _ : state) {
    IlqrSolution solution;
    const IlqrSummary summary = solver.Solve(problem, nullptr, &solution);
    double total = 0.0;
    int counted = 0;
    for (const IlqrIteration& it : summary.iterations) {
      if (it.line_search_trials == 0) continue;  // the last one only refreshes the gains
      total += it.linearization_time + it.backward_time + it.forward_time;
      ++counted;
    }
    per_iteration = counted ? total / counted : 0.0;
    state.SetIterationTime(per_iteration);
  }
  state.counters["per_step_us"] = 1e6 * per_iteration / problem.total_steps();
}

void RegisterAll() {
  for (const bool nonlinear : {false, true}) {
    for (const std::string name : {"euler", "cvodes_bdf"}) {
      const std::string label =
          std::string("IlqrIteration/") + (nonlinear ? "pendula8x2" : "linear2x1") + "/" + name;
      auto* b = benchmark::RegisterBenchmark(label.c_str(), BM_IlqrIteration, name, nonlinear);
      const int max_steps = name == "euler" ? 100000 : 10000;
      for (int n = 100; n <= max_steps; n *= 10)
        for (int threads : {1, 2}) b->Args({n, threads});
      b->ArgNames({"N", "threads"})->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(1);
    }
  }
}

const int kRegistered = (RegisterAll(), 0);

}  // namespace
}  // namespace multiphase
