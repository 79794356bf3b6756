#include "hybrid/switch_step.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "tests/hybrid/hybrid_test_problems.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

using testing::CentralDifferences;
using testing::Contains;
using testing::MatricesClose;

// A jump that misbehaves as user code may.
class FaultyJump : public JumpMap {
 public:
  enum class Fault { kThrows, kLongState, kNonFinite };
  explicit FaultyJump(Fault fault) : fault_(fault) {}
  int input_size() const override { return 2; }
  int output_size() const override { return 2; }
  void Evaluate(const ConstVectorRef& x, Vector* x_plus, Matrix* jacobian) const override {
    if (fault_ == Fault::kThrows) throw std::runtime_error("jump exploded");
    *x_plus = x;
    if (fault_ == Fault::kLongState) x_plus->conservativeResize(3);
    if (fault_ == Fault::kNonFinite) (*x_plus)[1] = NAN;
    if (jacobian) jacobian->setIdentity(2, 2);
  }

 private:
  Fault fault_;
};

class ThrowingCost : public PointCost {
 public:
  int state_size() const override { return 2; }
  void Evaluate(const ConstVectorRef&, double*, Vector*, Matrix*) const override {
    throw std::runtime_error("cost exploded");
  }
};

TEST(StepThroughSwitch, JumpAndViaCostWithTheirDerivatives) {
  const HybridProblem problem = testing::PendulumSwingProblem(10);
  const Switch& s = problem.switches[0];
  const Vector x_minus = Eigen::Vector2d(0.7, -1.3);
  Vector x_plus, via_gradient;
  Matrix Gamma, via_hessian;
  double via = -1.0;
  std::string error;
  ASSERT_TRUE(StepThroughSwitch(problem, 0, x_minus, &x_plus, &via, &Gamma, &via_gradient,
                                &via_hessian, &error))
      << error;
  Vector expected_plus(2);
  problem.jump(0)->Evaluate(x_minus, &expected_plus, nullptr);
  EXPECT_EQ(x_plus, expected_plus);
  double expected_via;
  s.via_cost->Evaluate(x_minus, &expected_via, nullptr, nullptr);
  EXPECT_EQ(via, expected_via);

  auto jump = [&](const Vector& x) {
    Vector y;
    EXPECT_TRUE(StepThroughSwitch(problem, 0, x, &y, nullptr, nullptr, nullptr, nullptr, &error));
    return y;
  };
  auto cost = [&](const Vector& x) {
    Vector y;
    double v = 0.0;
    EXPECT_TRUE(StepThroughSwitch(problem, 0, x, &y, &v, nullptr, nullptr, nullptr, &error));
    return Vector::Constant(1, v);
  };
  EXPECT_TRUE(MatricesClose(Gamma, CentralDifferences(jump, x_minus, 1e-6), 1e-8));
  EXPECT_TRUE(
      MatricesClose(via_gradient.transpose(), CentralDifferences(cost, x_minus, 1e-6), 1e-7));
  // The via cost is quadratic: (x - target)' Q (x - target) with Q = diag(100, 0).
  EXPECT_TRUE(MatricesClose(via_hessian, Eigen::Vector2d(200.0, 0.0).asDiagonal(), 1e-14));
}

TEST(StepThroughSwitch, WithoutJumpOrViaCostIsTheFreeIdentity) {
  HybridProblem problem = testing::PendulumSwingProblem(10);
  problem.switches[0] = Switch();  // no via cost
  problem = testing::WithJump(problem, 0, nullptr);
  const Vector x_minus = Eigen::Vector2d(0.7, -1.3);
  Vector x_plus, via_gradient = Vector::Ones(5);
  Matrix Gamma, via_hessian = Matrix::Ones(1, 4);
  double via = -1.0;
  std::string error;
  ASSERT_TRUE(StepThroughSwitch(problem, 0, x_minus, &x_plus, &via, &Gamma, &via_gradient,
                                &via_hessian, &error));
  EXPECT_EQ(x_plus, x_minus);
  EXPECT_EQ(via, 0.0);
  EXPECT_EQ(Gamma, Matrix::Identity(2, 2));
  EXPECT_EQ(via_gradient, Vector::Zero(2));
  EXPECT_EQ(via_hessian, Matrix::Zero(2, 2));
}

TEST(StepThroughSwitch, UserCodeFailuresNameTheSwitchAndTheInterface) {
  HybridProblem problem = testing::PendulumSwingProblem(10);
  const Vector x_minus = Eigen::Vector2d(0.7, -1.3);
  Vector x_plus;
  Matrix Gamma;
  std::string error;
  auto step = [&] {
    error.clear();
    return StepThroughSwitch(problem, 0, x_minus, &x_plus, nullptr, &Gamma, nullptr, nullptr,
                             &error);
  };
  problem = testing::WithJump(problem, 0, std::make_shared<FaultyJump>(FaultyJump::Fault::kThrows));
  EXPECT_FALSE(step());
  EXPECT_EQ(error, "switch 0 jump: jump exploded");
  problem =
      testing::WithJump(problem, 0, std::make_shared<FaultyJump>(FaultyJump::Fault::kLongState));
  EXPECT_FALSE(step());
  EXPECT_EQ(error, "switch 0 jump: JumpMap::Evaluate: x_plus has size 3: expected 2");
  problem =
      testing::WithJump(problem, 0, std::make_shared<FaultyJump>(FaultyJump::Fault::kNonFinite));
  EXPECT_FALSE(step());
  EXPECT_TRUE(Contains(error, "switch 0 jump: non-finite state after the jump [0.7, nan]"));

  // The via cost is evaluated (and fails) before the jump, and only when asked for.
  problem.switches[0].via_cost = std::make_shared<ThrowingCost>();
  EXPECT_FALSE(step());  // the jump's NaN: no via cost output was asked for
  EXPECT_TRUE(Contains(error, "switch 0 jump"));
  double via = 0.0;
  EXPECT_FALSE(
      StepThroughSwitch(problem, 0, x_minus, &x_plus, &via, nullptr, nullptr, nullptr, &error));
  EXPECT_EQ(error, "switch 0 via cost: cost exploded");
}

// For an affine jump x+ = G x- + g and a quadratic cost-to-go after it, the cost-to-go before
// the switch, psi(x-) + V+(G x- + g), is quadratic: its exact gradient and Hessian are what
// SwitchCostToGoGradient and SwitchCostToGoHessian return.
TEST(SwitchCostToGo, IsTheCostToGoBeforeTheSwitch) {
  HybridProblem problem = testing::PendulumSwingProblem(10);
  Matrix G(2, 2);
  G << 1.0, 0.3, -0.2, 0.8;
  const Vector g = Eigen::Vector2d(0.1, -0.4);
  problem = testing::WithJump(problem, 0, std::make_shared<AffineJump>(G, g));
  Matrix Vxx_plus(2, 2);
  Vxx_plus << 3.0, 0.5, 0.5, 2.0;
  const Vector Vx_at = Eigen::Vector2d(-0.6, 0.9);  // V+ = 0.5 d' Vxx d + Vx' d, d = x+ - at
  const Vector x_minus = Eigen::Vector2d(0.7, -1.3);
  std::string error;
  auto total = [&](const Vector& x) {
    Vector x_plus;
    double via = 0.0;
    EXPECT_TRUE(StepThroughSwitch(problem, 0, x, &x_plus, &via, nullptr, nullptr, nullptr, &error));
    const Vector d = x_plus - Vx_at;
    return Vector::Constant(1, via + 0.5 * d.dot(Vxx_plus * d) + Vx_at.dot(d));
  };
  Linearization lin;
  lin.jump_jacobians.resize(1);
  lin.via_gradients.resize(1);
  lin.via_hessians.resize(1);
  Vector x_plus;
  ASSERT_TRUE(StepThroughSwitch(problem, 0, x_minus, &x_plus, nullptr, &lin.jump_jacobians[0],
                                &lin.via_gradients[0], &lin.via_hessians[0], &error));
  const Vector Vx_plus = Vxx_plus * (x_plus - Vx_at) + Vx_at;  // dV+/dx+ at x+
  Vector Vx_minus;
  Matrix Vxx_minus, scratch;
  SwitchCostToGoGradient(lin, 0, Vx_plus, &Vx_minus);
  SwitchCostToGoHessian(lin, 0, Vxx_plus, &Vxx_minus, &scratch);
  EXPECT_TRUE(MatricesClose(Vx_minus.transpose(), CentralDifferences(total, x_minus, 1e-5), 1e-8));
  auto gradient = [&](const Vector& x) {
    return CentralDifferences(total, x, 1e-4).transpose().eval();
  };
  EXPECT_TRUE(MatricesClose(Vxx_minus, CentralDifferences(gradient, x_minus, 1e-3), 1e-5));

  // A deviation before the switch moves x+ by G dx.
  Matrix dx_plus;
  SwitchTangent(lin, 0, Matrix::Identity(2, 2), &dx_plus);
  EXPECT_EQ(dx_plus, G);
}

}  // namespace
}  // namespace multiphase
