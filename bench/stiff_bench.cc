// radau5 against rk4 on the stiff servo joint (models/servo_joint.h, h = 0.01), side by side:
// at each alpha h, the cheapest configuration of each that reaches the accuracy against the
// exact zero-order-hold optimum J_ref (hybrid/lq_reference.h), then their iLQR solves from zero
// controls timed alternately, each time the minimum over the repetitions, so that the ratio is
// measured in one run on a shared machine. The candidates: rk4 with 1, 2, 4, ... 4096 equal
// sub-steps (past its stability bound it refuses); radau5 with 1, 2, 4, ... equal sub-steps and
// with 2, 4, 8, ... growing by 2 (IntegratorOptions::substep_growth). A candidate's accuracy is
// a property of its discrete map, so each family's first one reaching the level is its
// cheapest; of radau5's two, the faster. Targets (the stiff-problems issue): alpha h = 1000 to
// 1e-6, ratio <= 1/30; alpha h = 100 to 1e-5, <= 1/3; alpha h = 10 to 1e-6, reported.
// Counters: ratio, target, radau5_substeps, radau5_growth, rk4_substeps, the errors and times.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "hybrid/ilqr.h"
#include "hybrid/lq_reference.h"
#include "integrators/integrator_factory.h"
#include "models/servo_joint.h"

namespace multiphase {
namespace {

constexpr double kStep = 0.01;

struct Candidate {
  std::string integrator;
  int substeps = 1;
  double growth = 1.0;
  double error = std::numeric_limits<double>::infinity();
  bool ok = false;
};

std::unique_ptr<Integrator> Make(const Candidate& c) {
  IntegratorOptions o;
  o.substeps = c.substeps;
  o.substep_growth = c.growth;
  return MakeIntegrator(c.integrator, o);
}

// J* of the iLQR solve from zero controls, or NaN if the integrator refused (unstable step).
double Solve(const HybridProblem& problem, const Integrator& integrator) {
  HybridIlqr solver(integrator, IlqrOptions{});
  IlqrSolution solution;
  const IlqrSummary summary = solver.Solve(problem, nullptr, &solution);
  if (!summary.IsSolutionUsable()) return std::numeric_limits<double>::quiet_NaN();
  return solution.cost();
}

double Seconds(const HybridProblem& problem, const Integrator& integrator) {
  const auto start = std::chrono::steady_clock::now();
  benchmark::DoNotOptimize(Solve(problem, integrator));
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The first of the family (ascending sub-steps) whose J* is within level of J_ref.
Candidate FirstReaching(const HybridProblem& problem, double J_ref, double level,
                        std::vector<Candidate> family) {
  for (Candidate& c : family) {
    const double J = Solve(problem, *Make(c));
    if (!std::isfinite(J)) continue;  // refused: past the stability bound
    c.error = std::abs(J - J_ref) / J_ref;
    if (c.error <= level) {
      c.ok = true;
      return c;
    }
  }
  return {};
}

std::vector<Candidate> Family(const std::string& integrator, int first, int last, double growth) {
  std::vector<Candidate> family;
  for (int k = first; k <= last; k *= 2) family.push_back({integrator, k, growth});
  return family;
}

void BM_StiffServo(benchmark::State& state, double alpha_h, double level, double target) {
  ServoJointParameters p;
  p.servo_bandwidth = alpha_h / kStep;
  const HybridProblem problem = MakeServoJointProblem(p);
  const double J_ref = SolveLqExactly(problem).cost;
  const Candidate rk4 = FirstReaching(problem, J_ref, level, Family("rk4", 1, 4096, 1.0));
  const Candidate equal = FirstReaching(problem, J_ref, level, Family("radau5", 1, 1024, 1.0));
  const Candidate growing = FirstReaching(problem, J_ref, level, Family("radau5", 2, 64, 2.0));
  if (!rk4.ok || (!equal.ok && !growing.ok)) {
    state.SkipWithError(rk4.ok ? "radau5 reached the level nowhere" : "rk4 reached it nowhere");
    return;
  }
  // Of radau5's two families, the faster (both are timed once here, then the winner below).
  Candidate radau = equal.ok ? equal : growing;
  if (equal.ok && growing.ok && Seconds(problem, *Make(growing)) < Seconds(problem, *Make(equal))) {
    radau = growing;
  }
  const auto radau_integrator = Make(radau), rk4_integrator = Make(rk4);
  double radau_s = 1e300, rk4_s = 1e300;
  for (auto _ : state) {
    for (int r = 0; r < 3; ++r) {
      radau_s = std::min(radau_s, Seconds(problem, *radau_integrator));
      rk4_s = std::min(rk4_s, Seconds(problem, *rk4_integrator));
    }
    state.SetIterationTime(radau_s);
  }
  state.counters["ratio"] = radau_s / rk4_s;
  state.counters["target"] = target;
  state.counters["radau5_substeps"] = radau.substeps;
  state.counters["radau5_growth"] = radau.growth;
  state.counters["radau5_rel_error"] = radau.error;
  state.counters["rk4_substeps"] = rk4.substeps;
  state.counters["rk4_rel_error"] = rk4.error;
  state.counters["radau5_s"] = radau_s;
  state.counters["rk4_s"] = rk4_s;
}

void RegisterAll() {
  struct Case {
    const char* name;
    double alpha_h, level, target;  // target 0: reported only
  };
  for (const Case& c : {Case{"StiffServo/ah1000/1e-6", 1000, 1e-6, 1.0 / 30},
                        Case{"StiffServo/ah100/1e-5", 100, 1e-5, 1.0 / 3},
                        Case{"StiffServo/ah10/1e-6", 10, 1e-6, 0}}) {
    benchmark::RegisterBenchmark(c.name, BM_StiffServo, c.alpha_h, c.level, c.target)
        ->UseManualTime()
        ->Iterations(1)
        ->Unit(benchmark::kSecond);
  }
}

const int kRegistered = (RegisterAll(), 0);

}  // namespace
}  // namespace multiphase
