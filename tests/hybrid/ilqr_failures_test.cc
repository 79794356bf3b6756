// The hybrid iLQR's failure paths: a failure is a FAILURE with its cause, never a usable
// result (a trial, a rollout or a derivative that fails, non-finite expected reductions,
// wrongly sized user results, models that throw).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "hybrid/ilqr.h"
#include "integrators/integrator_factory.h"
#include "models/linear_switching.h"
#include "tests/hybrid/hybrid_test_problems.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

using testing::Contains;
using testing::FaultyDynamics;
using testing::WithFaultyDynamics;

IlqrSummary SolveWith(const std::string& integrator, const HybridProblem& problem) {
  auto integ = MakeIntegrator(integrator);
  HybridIlqr solver(*integ);
  IlqrSolution solution;
  return solver.Solve(problem, nullptr, &solution);
}

TEST(HybridIlqrFailures, EveryTrialFailingIsAFailureWithTheLastRolloutsMessage) {
  // The initial rollout and linearization (u = 0) succeed; every trial (u != 0) gives a NaN.
  const IlqrSummary s =
      SolveWith("euler", WithFaultyDynamics(MakeLinearSwitchingProblem(), 0,
                                            FaultyDynamics::Fault::kNanAwayFromZeroControl));
  EXPECT_EQ(s.termination, IlqrTermination::kFailure) << s.BriefReport();
  EXPECT_FALSE(s.IsSolutionUsable());
  EXPECT_TRUE(Contains(s.message,
                       "line search: all 14 trial rollouts failed; last: phase 0 "
                       "step 0: euler: non-finite result"));
  EXPECT_EQ(s.iterations.size(), 1u);
  EXPECT_EQ(s.num_failed_rollouts, 14);
}

// A model that is NaN beyond x1 = 1 while the via point pulls x1 to 2: the iterates approach
// the edge of that region, where every trial rollout fails. The finite iterate reached there,
// far below the first J, is returned as NO_CONVERGENCE with the cause, not as a FAILURE.
TEST(HybridIlqrFailures, AFailureAfterProgressKeepsTheLastAcceptedIterate) {
  auto euler = MakeIntegrator("euler");
  HybridIlqr solver(*euler);
  IlqrSolution solution;
  const HybridProblem problem = WithFaultyDynamics(MakeLinearSwitchingProblem(), 0,
                                                   FaultyDynamics::Fault::kNanBeyondUnitPosition);
  const IlqrSummary s = solver.Solve(problem, nullptr, &solution);
  EXPECT_EQ(s.termination, IlqrTermination::kNoConvergence) << s.BriefReport();
  EXPECT_TRUE(s.failed_after_progress) << s.BriefReport();
  EXPECT_TRUE(s.IsSolutionUsable());
  EXPECT_TRUE(Contains(s.message, "trial rollouts failed; last: phase 0 step"));
  EXPECT_TRUE(Contains(s.message, "after J fell from"));
  EXPECT_LT(s.final_cost, 0.5 * s.initial_cost) << s.BriefReport();
  EXPECT_EQ(solution.cost(), s.final_cost);
  // The returned iterate is the accepted one: finite, inside the region, its cost its own.
  TrajectoryEvaluator evaluator(*euler, 1);
  Trajectory replay;
  std::string error;
  ASSERT_TRUE(evaluator.Rollout(problem, solution.trajectory.controls(), &replay, &error)) << error;
  EXPECT_EQ(replay.cost.total(), s.final_cost);
  const std::vector<Vector>& x = solution.trajectory.phases[0].x;  // the last is phase 1's
  for (size_t k = 0; k + 1 < x.size(); ++k) EXPECT_LE(x[k][0], 1.0) << k;
}

// A point cost whose gradient is finite but so large that the expected reduction overflows.
class HugeGradientCost : public PointCost {
 public:
  int state_size() const override { return 2; }
  void Evaluate(const ConstVectorRef&, double* value, Vector* gradient,
                Matrix* hessian) const override {
    *value = 0.0;
    if (gradient) *gradient = Vector::Constant(2, 1e300);
    if (hessian) hessian->setZero(2, 2);
  }
};

TEST(HybridIlqrFailures, NonFiniteExpectedReductionIsAFailure) {
  HybridProblem problem = MakeLinearSwitchingProblem();
  problem.terminal_cost = std::make_shared<HugeGradientCost>();
  const IlqrSummary s = SolveWith("euler", problem);
  EXPECT_EQ(s.termination, IlqrTermination::kFailure) << s.BriefReport();
  EXPECT_TRUE(Contains(s.message, "backward pass: non-finite expected reduction"));
}

struct AbsoluteValueJump {  // sqrt(x0^2): its derivative at x0 = 0 is 0/0
  template <typename T>
  void operator()(const T* x, T* y) const {
    using std::sqrt;
    y[0] = sqrt(x[0] * x[0]);
    y[1] = x[1];
  }
};

struct NormResidual {  // |x|: its gradient at 0 is 0/0
  template <typename T>
  void operator()(const T* x, T* r) const {
    using std::sqrt;
    r[0] = sqrt(x[0] * x[0] + x[1] * x[1]);
  }
};

TEST(HybridIlqrFailures, NaNDerivativesAnywhereAreAFailureNamingTheTerm) {
  // From x0 = 0 under u = 0 the linear problem stays at x = 0: at every switch and at the end.
  HybridProblem problem = MakeLinearSwitchingProblem();
  problem = testing::WithJump(
      problem, 0, std::make_shared<AutoDiffJump<AbsoluteValueJump, 2>>(AbsoluteValueJump{}));
  IlqrSummary s = SolveWith("euler", problem);
  EXPECT_EQ(s.termination, IlqrTermination::kFailure) << s.BriefReport();
  EXPECT_TRUE(Contains(s.message, "linearization failed: switch 0: jump Jacobian[0,0] = "));

  problem = MakeLinearSwitchingProblem();
  problem.terminal_cost = std::make_shared<WeightedResidualPointCost<NormResidual, 2, 1>>(
      NormResidual{}, Eigen::Matrix<double, 1, 1>(1.0));
  s = SolveWith("euler", problem);
  EXPECT_EQ(s.termination, IlqrTermination::kFailure) << s.BriefReport();
  EXPECT_TRUE(Contains(s.message, "linearization failed: terminal cost gradient[0] = "));
}

// A 2-to-2 jump that returns a 3x3 Jacobian (read past its end by the backward pass).
class OversizedJacobianJump : public JumpMap {
 public:
  int input_size() const override { return 2; }
  int output_size() const override { return 2; }
  void Evaluate(const ConstVectorRef& x, Vector* x_plus, Matrix* jacobian) const override {
    *x_plus = x;
    if (jacobian) jacobian->setIdentity(3, 3);
  }
};

class OversizedGradientCost : public PointCost {
 public:
  int state_size() const override { return 2; }
  void Evaluate(const ConstVectorRef& x, double* value, Vector* gradient,
                Matrix* hessian) const override {
    *value = x.squaredNorm();
    if (gradient) *gradient = Vector::Zero(5);
    if (hessian) hessian->setIdentity(2, 2);
  }
};

// A 2-to-2 jump whose x_plus has 3 entries (it surfaced one step later as "state x has size 3").
class OversizedStateJump : public JumpMap {
 public:
  int input_size() const override { return 2; }
  int output_size() const override { return 2; }
  void Evaluate(const ConstVectorRef& x, Vector* x_plus, Matrix* jacobian) const override {
    *x_plus = Vector::Zero(3);
    x_plus->head(2) = x;
    if (jacobian) jacobian->setIdentity(2, 2);
  }
};

// A running cost whose Hessian block lxx is 3x3 for n = 2.
class OversizedHessianCost : public RunningCost {
 public:
  int state_size() const override { return 2; }
  int control_size() const override { return 1; }
  void Evaluate(const ConstVectorRef&, const ConstVectorRef& u, double* l, Vector* lx, Vector* lu,
                Matrix* lxx, Matrix* lux, Matrix* luu) const override {
    *l = u.squaredNorm();
    if (lx) lx->setZero(2);
    if (lu) *lu = 2.0 * u;
    if (lxx) lxx->setZero(3, 3);
    if (lux) lux->setZero(1, 2);
    if (luu) luu->setConstant(1, 1, 2.0);
  }
};

TEST(HybridIlqrFailures, WronglySizedUserResultsAreAFailureNamingTheInterface) {
  HybridProblem problem = MakeLinearSwitchingProblem();
  problem = testing::WithJump(problem, 0, std::make_shared<OversizedStateJump>());
  IlqrSummary s0 = SolveWith("euler", problem);
  EXPECT_EQ(s0.termination, IlqrTermination::kFailure) << s0.BriefReport();
  EXPECT_TRUE(Contains(s0.message,
                       "initial rollout failed: switch 0 jump: JumpMap::Evaluate: "
                       "x_plus has size 3: expected 2"));

  problem = MakeLinearSwitchingProblem();
  problem.phases[2].running_cost = std::make_shared<OversizedHessianCost>();
  s0 = SolveWith("rk4", problem);
  EXPECT_EQ(s0.termination, IlqrTermination::kFailure) << s0.BriefReport();
  EXPECT_TRUE(Contains(s0.message,
                       "linearization failed: phase 2 step 0: rk4: "
                       "RunningCost::Evaluate: lxx has size 3x3: expected 2x2"));

  problem = MakeLinearSwitchingProblem();
  problem = testing::WithJump(problem, 1, std::make_shared<OversizedJacobianJump>());
  IlqrSummary s = SolveWith("euler", problem);
  EXPECT_EQ(s.termination, IlqrTermination::kFailure) << s.BriefReport();
  EXPECT_TRUE(Contains(s.message,
                       "switch 1 jump: JumpMap::Evaluate: Jacobian has size 3x3: "
                       "expected 2x2"));

  problem = MakeLinearSwitchingProblem();
  problem.terminal_cost = std::make_shared<OversizedGradientCost>();
  s = SolveWith("euler", problem);
  EXPECT_EQ(s.termination, IlqrTermination::kFailure) << s.BriefReport();
  EXPECT_TRUE(Contains(s.message,
                       "terminal cost: PointCost::Evaluate: gradient has size 5: "
                       "expected 2"));

  for (const std::string name : {"euler", "rk4", "cvodes_bdf"}) {
    s = SolveWith(
        name, WithFaultyDynamics(MakeLinearSwitchingProblem(), 1, FaultyDynamics::Fault::kShortF));
    EXPECT_EQ(s.termination, IlqrTermination::kFailure) << name << ": " << s.BriefReport();
    EXPECT_TRUE(Contains(s.message, "phase 1 step 0: " + name));
    EXPECT_TRUE(Contains(s.message, "Dynamics::Evaluate: f has size 1: expected 2"));
    s = SolveWith(
        name, WithFaultyDynamics(MakeLinearSwitchingProblem(), 2, FaultyDynamics::Fault::kLargeFx));
    EXPECT_EQ(s.termination, IlqrTermination::kFailure) << name << ": " << s.BriefReport();
    EXPECT_TRUE(Contains(s.message, "Dynamics::Evaluate: fx has size 3x3: expected 2x2"));
  }
}

TEST(HybridIlqrFailures, AModelThatThrowsIsAFailureWithItsMessageOnEveryIntegrator) {
  for (const std::string name : {"euler", "rk4", "cvodes_bdf", "cvodes_adams"}) {
    IlqrSummary s;
    ASSERT_NO_THROW(s = SolveWith(name, WithFaultyDynamics(MakeLinearSwitchingProblem(), 0,
                                                           FaultyDynamics::Fault::kThrows)))
        << name;
    EXPECT_EQ(s.termination, IlqrTermination::kFailure) << name;
    EXPECT_TRUE(Contains(s.message, "initial rollout failed: phase 0 step 0: " + name)) << name;
    EXPECT_TRUE(Contains(s.message, "model exploded")) << name;
  }
}

}  // namespace
}  // namespace multiphase
