#include "hybrid/derivative_check.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "hybrid/ilqr.h"
#include "hybrid/rollout.h"
#include "integrators/integrator_factory.h"
#include "tests/hybrid/hybrid_test_problems.h"

namespace multiphase {
namespace {

using testing::PendulumSwingProblem;
using testing::WithJump;

// A model whose fx(1, 0) is off by `error`, as a hand-written Jacobian with a slip would be.
class WrongFx : public Dynamics {
 public:
  WrongFx(std::shared_ptr<const Dynamics> inner, double error)
      : inner_(std::move(inner)), error_(error) {}
  int state_size() const override { return inner_->state_size(); }
  int control_size() const override { return inner_->control_size(); }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override {
    inner_->Evaluate(x, u, f, fx, fu);
    if (fx) (*fx)(1, 0) += error_;
  }

 private:
  std::shared_ptr<const Dynamics> inner_;
  double error_;
};

// A jump whose Jacobian entry (1, 1) is off by 0.1.
class WrongJumpJacobian : public JumpMap {
 public:
  explicit WrongJumpJacobian(std::shared_ptr<const JumpMap> inner) : inner_(std::move(inner)) {}
  int input_size() const override { return inner_->input_size(); }
  int output_size() const override { return inner_->output_size(); }
  void Evaluate(const ConstVectorRef& x, Vector* x_plus, Matrix* jacobian) const override {
    inner_->Evaluate(x, x_plus, jacobian);
    if (jacobian) (*jacobian)(1, 1) += 0.1;
  }

 private:
  std::shared_ptr<const JumpMap> inner_;
};

// A point cost whose gradient has the wrong sign in its entry 0.
class WrongGradient : public PointCost {
 public:
  explicit WrongGradient(std::shared_ptr<const PointCost> inner) : inner_(std::move(inner)) {}
  int state_size() const override { return inner_->state_size(); }
  void Evaluate(const ConstVectorRef& x, double* value, Vector* gradient,
                Matrix* hessian) const override {
    inner_->Evaluate(x, value, gradient, hessian);
    if (gradient) (*gradient)[0] = -(*gradient)[0];
  }

 private:
  std::shared_ptr<const PointCost> inner_;
};

HybridProblem WithWrongFx(HybridProblem problem, int phase, double error) {
  auto system = std::make_shared<HybridSystem>(*problem.system);
  Mode& mode = system->modes[problem.phases[phase].mode];
  mode.dynamics = std::make_shared<WrongFx>(mode.dynamics, error);
  problem.system = system;
  return problem;
}

// Nonzero controls, so that every state of the rollout moves and every entry is exercised.
Trajectory RolloutOf(const HybridProblem& problem) {
  auto rk4 = MakeIntegrator("rk4");
  TrajectoryEvaluator evaluator(*rk4, 1);
  Controls controls = NominalControls(problem);
  for (auto& phase : controls)
    for (size_t k = 0; k < phase.size(); ++k) phase[k].setConstant(std::sin(0.1 * k) + 0.5);
  Trajectory trajectory;
  std::string error;
  EXPECT_TRUE(evaluator.Rollout(problem, controls, &trajectory, &error)) << error;
  return trajectory;
}

TEST(CheckDerivatives, ExactDerivativesAgree) {
  const HybridProblem problem = PendulumSwingProblem(20);
  const auto mismatch = CheckDerivatives(problem, RolloutOf(problem), 1e-6);
  EXPECT_FALSE(mismatch.has_value()) << mismatch->Message();
}

TEST(CheckDerivatives, NamesTheFirstWrongJacobianEntry) {
  HybridProblem problem = WithWrongFx(PendulumSwingProblem(20), 1, 1e-3);
  problem.phases[1].name = "stance";
  const auto mismatch = CheckDerivatives(problem, RolloutOf(problem), 1e-6);
  ASSERT_TRUE(mismatch.has_value());
  EXPECT_EQ(mismatch->where, "phase 1 ('stance'), step 0");
  EXPECT_EQ(mismatch->part, "dynamics fx");
  EXPECT_EQ(mismatch->row, 1);
  EXPECT_EQ(mismatch->column, 0);
  EXPECT_NEAR(mismatch->given - mismatch->central_difference, 1e-3, 1e-8);
  EXPECT_EQ(mismatch->tolerance, 1e-6);
  const std::string message = mismatch->Message();
  EXPECT_NE(message.find("phase 1 ('stance'), step 0: dynamics fx(1, 0) = "), std::string::npos)
      << message;
  EXPECT_NE(message.find("tolerance 1e-06"), std::string::npos) << message;
  // Below the tolerance the same error passes: the test is relative to max(1, |values|).
  EXPECT_FALSE(CheckDerivatives(problem, RolloutOf(problem), 2e-3).has_value());
}

TEST(CheckDerivatives, NamesAWrongJumpJacobianAndAWrongGradient) {
  const HybridProblem base = PendulumSwingProblem(20);
  const HybridProblem jump =
      WithJump(base, 0, std::make_shared<WrongJumpJacobian>(base.system->transitions[0].jump));
  const auto bad_jump = CheckDerivatives(jump, RolloutOf(jump), 1e-6);
  ASSERT_TRUE(bad_jump.has_value());
  EXPECT_EQ(bad_jump->part, "jump Jacobian");
  EXPECT_EQ(bad_jump->where, "switch 0 (transition 'impact', at the end of phase 0)");
  EXPECT_EQ(bad_jump->row, 1);
  EXPECT_EQ(bad_jump->column, 1);

  HybridProblem terminal = base;
  terminal.terminal_cost = std::make_shared<WrongGradient>(base.terminal_cost);
  const auto bad_gradient = CheckDerivatives(terminal, RolloutOf(terminal), 1e-6);
  ASSERT_TRUE(bad_gradient.has_value());
  EXPECT_EQ(bad_gradient->part, "terminal cost gradient");
  EXPECT_EQ(bad_gradient->row, -1);
  EXPECT_EQ(bad_gradient->column, 0);
  EXPECT_NE(bad_gradient->Message().find("terminal cost gradient[0] = "), std::string::npos);

  EXPECT_THROW(CheckDerivatives(base, RolloutOf(base), 0.0), std::invalid_argument);
}

// Without the check a wrong Jacobian goes unnoticed: the solve ends usable at a point that is
// not optimal. With it, the solve fails at once and names the entry.
TEST(CheckDerivatives, IlqrOptionFailsTheSolveNamingTheEntry) {
  const HybridProblem problem = WithWrongFx(PendulumSwingProblem(20), 0, 5.0);
  auto rk4 = MakeIntegrator("rk4");
  IlqrOptions options;
  options.num_threads = 1;
  HybridIlqr unchecked(*rk4, options);
  IlqrSolution solution;
  EXPECT_TRUE(unchecked.Solve(problem, nullptr, &solution).IsSolutionUsable());

  options.check_derivatives = true;
  std::string log;
  options.log_to_stderr = true;
  options.log_sink = [&log](const std::string& line) { log += line + "\n"; };
  HybridIlqr checked(*rk4, options);
  const IlqrSummary summary = checked.Solve(problem, nullptr, &solution);
  EXPECT_EQ(summary.termination, IlqrTermination::kFailure);
  EXPECT_TRUE(summary.iterations.empty());
  EXPECT_EQ(summary.message.rfind("derivative check at the first iterate: phase 0, step 0: "
                                  "dynamics fx(1, 0) = ",
                                  0),
            0u)
      << summary.message;
  EXPECT_NE(log.find("derivative check"), std::string::npos) << log;  // the sink got the report
  ASSERT_EQ(solution.trajectory.phases.size(), 2u);  // the first iterate, for a look

  // On exact derivatives the check passes and the solve is the one without it.
  HybridIlqr exact(*rk4, options);
  const HybridProblem good = PendulumSwingProblem(20);
  const IlqrSummary passed = exact.Solve(good, nullptr, &solution);
  EXPECT_EQ(passed.termination, IlqrTermination::kConvergence) << passed.BriefReport();
  EXPECT_NE(log.find("every derivative agrees"), std::string::npos) << log;

  options.derivative_check_tolerance = 0.0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "derivative_check_tolerance = 0: must be > 0");
}

}  // namespace
}  // namespace multiphase
