// The exact LQ reference: against the independent Riccati of ilqr_test on Table I's problem
// (Euler's map and the exact flow), and its refusals.
#include "hybrid/lq_reference.h"

#include <gtest/gtest.h>

#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "models/servo_joint.h"
#include "tests/hybrid/hybrid_test_problems.h"

namespace multiphase {
namespace {

TEST(LqReference, ExactFlowOfTableOneIsTheOptimumOfAFineEulerGrid) {
  // The exact zero-order-hold optimum is the limit of the Euler optima as h -> 0 at fixed
  // control steps; here: the exact flow against rk4's map, which differs by O(h^4).
  const HybridProblem problem = MakeLinearSwitchingProblem();
  const LqReference exact = SolveLqExactly(problem);
  auto rk4 = MakeIntegrator("rk4");
  const LqReference discrete = SolveLqExactly(problem, rk4.get());
  EXPECT_NEAR(discrete.cost, exact.cost, 1e-7 * exact.cost);
  ASSERT_EQ(exact.controls.size(), 3u);
  EXPECT_EQ(exact.controls[0].size(), 100u);
}

TEST(LqReference, EulerMapGivesTableOnesCompleteFixedCost) {
  // Table I's fixed-time complete optimum on Euler (the project's 34.18, the paper's 34.4).
  const HybridProblem problem = MakeLinearSwitchingProblem();
  auto euler = MakeIntegrator("euler");
  const LqReference reference = SolveLqExactly(problem, euler.get());
  EXPECT_NEAR(reference.cost, 34.18, 0.01);
}

TEST(LqReference, StiffExactStepIsTheLimitOfFineSubsteps) {
  // alpha h = 100: the block exponential alone would cancel e^{+100} against e^{-100}; rk4 on
  // 256 sub-steps (alpha h / 256 = 0.4) is within O((h/256)^4) of it.
  ServoJointParameters p;
  p.servo_bandwidth = 1e4;
  const HybridProblem problem = MakeServoJointProblem(p);
  const LqReference exact = SolveLqExactly(problem);
  IntegratorOptions fine;
  fine.substeps = 256;
  auto rk4 = MakeIntegrator("rk4", fine);
  const LqReference discrete = SolveLqExactly(problem, rk4.get());
  EXPECT_GT(exact.cost, 0.0);
  EXPECT_NEAR(discrete.cost, exact.cost, 1e-6 * exact.cost);
}

TEST(LqReference, RefusesNonlinearParts) {
  const HybridProblem pendulum = testing::PendulumSwingProblem(10);
  try {
    SolveLqExactly(pendulum);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("phase 0 dynamics"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not LQ"), std::string::npos) << e.what();
  }
}

TEST(LqReference, RefusesControlBounds) {
  HybridProblem problem = MakeServoJointProblem();
  problem.phases[1].control_upper = Vector::Constant(1, 1.0);
  EXPECT_THROW(SolveLqExactly(problem), std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
