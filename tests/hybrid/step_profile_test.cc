#include "hybrid/step_profile.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "hybrid/rollout.h"
#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"

namespace multiphase {
namespace {

struct Case {
  HybridProblem problem;
  Trajectory trajectory;
};

Case Table1() {
  LinearSwitchingParameters p;
  p.step = 0.1;  // 10, 10, 10 steps
  Case c{MakeLinearSwitchingProblem(p), {}};
  Controls u = NominalControls(c.problem);
  for (auto& phase : u)
    for (auto& step : phase) step.setConstant(0.5);  // moving, so CVODES takes several steps
  std::string error;
  EXPECT_TRUE(
      TrajectoryEvaluator(*MakeIntegrator("rk4"), 1).Rollout(c.problem, u, &c.trajectory, &error))
      << error;
  return c;
}

TEST(ProfileSteps, CountsEveryControlStepAndCvodesInternalSteps) {
  const Case c = Table1();
  auto rk4 = MakeIntegrator("rk4");
  const StepProfile explicit_steps =
      ProfileSteps(c.problem, c.trajectory, *rk4, StepOutput::kDerivatives, 2);
  EXPECT_EQ(explicit_steps.steps, 30);
  EXPECT_GT(explicit_steps.seconds_per_step, 0);
  EXPECT_EQ(explicit_steps.internal_steps, 0);

  auto bdf = MakeIntegrator("cvodes_bdf");
  const StepProfile adaptive =
      ProfileSteps(c.problem, c.trajectory, *bdf, StepOutput::kDerivatives, 1);
  EXPECT_EQ(adaptive.steps, 30);
  EXPECT_GT(adaptive.internal_steps, 1);
  EXPECT_GT(adaptive.rhs_evals, adaptive.internal_steps);  // at least one evaluation a step
  EXPECT_GT(adaptive.sensitivity_rhs_evals, 0);
  const StepProfile values = ProfileSteps(c.problem, c.trajectory, *bdf, StepOutput::kValue, 1);
  EXPECT_EQ(values.sensitivity_rhs_evals, 0);
}

TEST(ProfileSteps, RejectsATrajectoryOfAnotherProblemAndBadPasses) {
  Case c = Table1();
  auto rk4 = MakeIntegrator("rk4");
  EXPECT_THROW(ProfileSteps(c.problem, c.trajectory, *rk4, StepOutput::kValue, 0),
               std::invalid_argument);
  c.trajectory.phases[1].u.pop_back();
  try {
    ProfileSteps(c.problem, c.trajectory, *rk4, StepOutput::kValue);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("phase 1 has 9 controls"), std::string::npos) << e.what();
  }
  c.trajectory.phases.pop_back();
  EXPECT_THROW(ProfileSteps(c.problem, c.trajectory, *rk4, StepOutput::kValue),
               std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
