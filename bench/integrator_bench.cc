// One step of each integrator on an 8-state, 2-input nonlinear model (the brachiation size),
// with and without all sensitivities (A, B, dF/dh, running cost and its gradient); and on
// Table I's 2-state, 1-control oscillator. The rows ".../odeint_reference/..." time the
// derivative step the closed forms replaced (Boost.Odeint on the augmented sensitivity system,
// kept as the tests' reference), so that the speed-up is a ratio measured in one run. The
// implicit steps (implicit_euler, radau5) on both sizes, for their cost against rk4's.
#include <benchmark/benchmark.h>

#include <functional>
#include <memory>
#include <string>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "models/test_models.h"
#include "tests/integrators/odeint_reference.h"

namespace multiphase {
namespace {

struct TensionLikeResidual {  // Nonlinear in x and u, like R2 F^2 + u' R1 u.
  template <typename T>
  void operator()(const T* x, const T* u, T* r) const {
    using std::cos;
    r[0] = cos(x[1] - x[0]) * (1.0 + u[1]);
    r[1] = u[0];
    r[2] = u[1];
  }
};

// A step function: integrator->Step, or the Odeint reference.
using StepFunction = std::function<void(const Dynamics&, const RunningCost*, const Vector&,
                                        const Vector&, double, StepResult*)>;

StepFunction IntegratorStep(const std::string& name, StepOutput output) {
  std::shared_ptr<Integrator> integrator = MakeIntegrator(name);
  return [integrator, output](const Dynamics& dynamics, const RunningCost* cost, const Vector& x,
                              const Vector& u, double h, StepResult* r) {
    integrator->Step(dynamics, cost, x, u, h, output, r);
  };
}

StepFunction OdeintReferenceStep(const std::string& stepper) {
  return [stepper](const Dynamics& dynamics, const RunningCost* cost, const Vector& x,
                   const Vector& u, double h, StepResult* r) {
    testing::OdeintReferenceStep(stepper, dynamics, cost, x, u, h, StepOutput::kDerivatives, r);
    r->ok = true;
  };
}

void BM_Step(benchmark::State& state, const StepFunction& step) {
  const CoupledPendula dynamics(CoupledPendulaModel{});
  const WeightedResidualCost<TensionLikeResidual, 8, 2, 3> cost({},
                                                                Eigen::Vector3d(0.01, 1e-4, 1e-4));
  Vector x(8);
  x << 0.3, -0.2, 0.5, 0.1, 0.4, -0.6, 0.2, 0.9;
  const Vector u = Eigen::Vector2d(0.5, -1.0);
  StepResult r;
  for (auto _ : state) {
    step(dynamics, &cost, x, u, 1e-3, &r);
    benchmark::DoNotOptimize(r.x_next.data());
  }
  if (!r.ok) state.SkipWithError(r.message.c_str());
}

// The same on Table I's size (2 states, 1 control): the linear oscillator of the first mode with
// its quadratic running cost.
void BM_StepTable1(benchmark::State& state, const StepFunction& step) {
  const HybridProblem problem = MakeLinearSwitchingProblem();
  const Phase& phase = problem.phases[0];
  const Vector x = Eigen::Vector2d(0.3, -0.2);
  const Vector u = Vector::Constant(1, 0.7);
  StepResult r;
  for (auto _ : state) {
    step(problem.dynamics(0), phase.running_cost.get(), x, u, 1e-2, &r);
    benchmark::DoNotOptimize(r.x_next.data());
  }
  if (!r.ok) state.SkipWithError(r.message.c_str());
}

void RegisterAll() {
  for (const std::string name :
       {"euler", "rk4", "implicit_euler", "radau5", "cvodes_bdf", "cvodes_adams"}) {
    benchmark::RegisterBenchmark(("Step/" + name + "/value").c_str(), BM_Step,
                                 IntegratorStep(name, StepOutput::kValue));
    benchmark::RegisterBenchmark(("Step/" + name + "/derivatives").c_str(), BM_Step,
                                 IntegratorStep(name, StepOutput::kDerivatives));
  }
  for (const std::string name : {"euler", "rk4"}) {
    benchmark::RegisterBenchmark(("Step/" + name + "/odeint_reference/derivatives").c_str(),
                                 BM_Step, OdeintReferenceStep(name));
    benchmark::RegisterBenchmark(("StepTable1/" + name + "/value").c_str(), BM_StepTable1,
                                 IntegratorStep(name, StepOutput::kValue));
    benchmark::RegisterBenchmark(("StepTable1/" + name + "/derivatives").c_str(), BM_StepTable1,
                                 IntegratorStep(name, StepOutput::kDerivatives));
    benchmark::RegisterBenchmark(("StepTable1/" + name + "/odeint_reference/derivatives").c_str(),
                                 BM_StepTable1, OdeintReferenceStep(name));
  }
  for (const std::string name : {"implicit_euler", "radau5"}) {
    benchmark::RegisterBenchmark(("StepTable1/" + name + "/value").c_str(), BM_StepTable1,
                                 IntegratorStep(name, StepOutput::kValue));
    benchmark::RegisterBenchmark(("StepTable1/" + name + "/derivatives").c_str(), BM_StepTable1,
                                 IntegratorStep(name, StepOutput::kDerivatives));
  }
}

const int kRegistered = (RegisterAll(), 0);

}  // namespace
}  // namespace multiphase
