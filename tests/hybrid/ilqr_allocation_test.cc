// The iLQR core allocates nothing after its first iteration: the workspace (trajectories,
// linearization, Q-function blocks, gains, box-QP buffers) is sized once per solve. A replaced
// global operator new counts every heap allocation of this test binary; the solver's callback
// reads the count at the end of each iteration.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "hybrid/ilqr.h"
#include "integrators/integrator_factory.h"
#include "models/brachiation.h"
#include "models/linear_switching.h"
#include "tests/counting_allocator.h"
#include "tests/hybrid/hybrid_test_problems.h"

namespace multiphase {
namespace {

// A 3-state, 1-control model: a size without fixed-size paths (the dynamic kernels).
struct Rotor {
  template <typename T>
  void operator()(const T* x, const T* u, T* xdot) const {
    using std::sin;
    xdot[0] = x[1];
    xdot[1] = -sin(x[0]) - 0.2 * x[1] + x[2];
    xdot[2] = -2.0 * x[2] + u[0];
  }
};

HybridProblem RotorProblem() {
  auto system = std::make_shared<HybridSystem>();
  system->AddMode("rotor", std::make_shared<AutoDiffDynamics<Rotor, 3, 1>>(Rotor{}));
  system->AddTransition(Transition{});  // back into the same mode, identity jump
  HybridProblem problem;
  problem.system = system;
  problem.initial_state = Vector::Zero(3);
  const auto cost = std::make_shared<QuadraticRunningCost>(
      0.01 * Matrix::Identity(3, 3), Vector::Zero(3), Matrix::Constant(1, 1, 0.1), Vector::Zero(1));
  for (int j = 0; j < 2; ++j) {
    Phase phase;
    phase.running_cost = cost;
    phase.steps = 60;
    phase.duration = 1.0;
    problem.phases.push_back(phase);
  }
  Switch s;
  s.via_cost = std::make_shared<QuadraticPointCost>(100.0 * Matrix::Identity(3, 3),
                                                    Eigen::Vector3d(1.0, 0.0, 0.0));
  problem.switches.push_back(s);
  problem.terminal_cost = std::make_shared<QuadraticPointCost>(100.0 * Matrix::Identity(3, 3),
                                                               Eigen::Vector3d(-0.5, 0.0, 0.0));
  return problem;
}

// Heap allocations between the end of the first iteration and the end of the last; the
// number of iterations through *iterations.
long AllocationsAfterTheFirstIteration(const HybridProblem& problem, const std::string& name,
                                       int threads, const Controls* initial, int* iterations) {
  auto integrator = MakeIntegrator(name);
  IlqrOptions options;
  options.num_threads = threads;
  options.max_iterations = 12;
  long first = -1, last = -1;
  options.callback = [&](const IlqrIteration& it) {
    const long now = g_allocations.load();
    if (it.iteration == 1) first = now;
    last = now;
    *iterations = it.iteration;
    return CallbackReturn::kContinue;
  };
  HybridIlqr solver(*integrator, options);
  solver.evaluator().set_min_parallel_seconds(0.0);  // the pool however small the problem
  IlqrSolution solution;
  const IlqrSummary summary = solver.Solve(problem, initial, &solution);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  return last - first;
}

struct Case {
  std::string label, integrator;
  int threads;
};

class NoAllocation : public ::testing::TestWithParam<Case> {};

TEST_P(NoAllocation, AfterTheFirstIterationOnUnboundedProblems) {
  int iterations = 0;
  EXPECT_EQ(
      AllocationsAfterTheFirstIteration(testing::PendulumSwingProblem(), GetParam().integrator,
                                        GetParam().threads, nullptr, &iterations),
      0);
  EXPECT_GE(iterations, 3);  // so that the count covers several iterations
  LinearSwitchingParameters table1;
  EXPECT_EQ(
      AllocationsAfterTheFirstIteration(MakeLinearSwitchingProblem(table1), GetParam().integrator,
                                        GetParam().threads, nullptr, &iterations),
      0);
  EXPECT_EQ(AllocationsAfterTheFirstIteration(RotorProblem(), GetParam().integrator,
                                              GetParam().threads, nullptr, &iterations),
            0);
  EXPECT_GE(iterations, 3);
}

TEST_P(NoAllocation, AfterTheFirstIterationWithControlBounds) {
  BrachiationTaskParameters task;
  task.step = 0.01;
  const HybridProblem problem = MakeBrachiationProblem({}, task);
  Controls guess(problem.phase_count());
  for (int j = 0; j < problem.phase_count(); ++j) {
    guess[j] = BrachiationGuessControls(problem.phases[j], j, problem.initial_state);
  }
  int iterations = 0;
  EXPECT_EQ(AllocationsAfterTheFirstIteration(problem, GetParam().integrator, GetParam().threads,
                                              &guess, &iterations),
            0);
  EXPECT_GE(iterations, 3);
}

INSTANTIATE_TEST_SUITE_P(Core, NoAllocation,
                         ::testing::Values(Case{"euler_1", "euler", 1}, Case{"euler_2", "euler", 2},
                                           Case{"rk4_1", "rk4", 1}, Case{"rk4_2", "rk4", 2},
                                           Case{"radau5_1", "radau5", 1},
                                           Case{"radau5_2", "radau5", 2}),
                         [](const auto& test) { return test.param.label; });

}  // namespace
}  // namespace multiphase
