// Every validation error of HybridProblem, with its message.
#include "hybrid/problem.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hybrid/point_costs.h"
#include "models/linear_switching.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

// The problem's system, copied so that a test may change it.
HybridSystem& EditSystem(HybridProblem* problem) {
  auto copy = std::make_shared<HybridSystem>(*problem->system);
  problem->system = copy;
  return *copy;
}

void ExpectInvalid(const HybridProblem& problem, const std::string& message) {
  try {
    problem.Validate();
    FAIL() << "expected std::invalid_argument: " << message;
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(HybridProblem, TheLinearProblemIsValid) {
  const HybridProblem problem = MakeLinearSwitchingProblem();
  EXPECT_NO_THROW(problem.Validate());
  EXPECT_EQ(problem.total_steps(), 300);
  EXPECT_TRUE(problem.switch_times().isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(HybridProblem, RejectsEachKindOfBadInput) {
  const HybridProblem good = MakeLinearSwitchingProblem();
  HybridProblem p = good;
  p.phases.clear();
  p.switches.clear();
  ExpectInvalid(p, "problem has no phases: expected at least 1");
  p = good;
  p.switches.pop_back();
  ExpectInvalid(p, "problem has 1 switches for 3 phases: expected 2");
  p = good;
  p.system = nullptr;
  ExpectInvalid(p, "problem has no system");
  p = good;
  EditSystem(&p).modes[1].dynamics = nullptr;
  ExpectInvalid(p, "mode 1 (mode 2) has no dynamics");
  p = good;
  p.phases[1].time_cost_weight = -1.0;  // J would be unbounded below in tau_1
  ExpectInvalid(p, "phase 1 (mode 2) time_cost_weight = -1: must be >= 0 and finite");
  p = good;
  p.phases[1].mode = 3;
  ExpectInvalid(p, "phase 1 (mode 2) mode = 3: expected in [0, 2]");
  p = good;
  p.switches[1].transition = 2;
  ExpectInvalid(p, "switch 1 transition = 2: expected in [0, 1]");
  p = good;
  p.switches[1].transition = 0;
  ExpectInvalid(p,
                "switch 1: transition 0 (switch 1) leads from mode 0 (mode 1) to mode 1 (mode "
                "2): expected from mode 1 (mode 2) to mode 2 (mode 3)");
  p = good;
  p.switches[1].transition = -1;  // the one transition from mode 2 to mode 3
  EXPECT_NO_THROW(p.Validate());
  EXPECT_EQ(p.transition_index(1), 1);
  p.phases[2].mode = 0;
  ExpectInvalid(p,
                "hybrid system has no transition from mode 1 (mode 2) to mode 0 (mode 1): "
                "expected one");
  p = good;
  p.switches[1].transition = -1;
  EditSystem(&p).transitions.push_back(good.system->transitions[1]);
  ExpectInvalid(p,
                "hybrid system has several transitions from mode 1 (mode 2) to mode 2 (mode 3) "
                "(1 and 2): expected one");
  p = good;
  p.phases[2].steps = 0;
  ExpectInvalid(p, "phase 2 (mode 3) steps = 0: must be > 0");
  p = good;
  p.phases[2].duration = -0.1;
  ExpectInvalid(p, "phase 2 (mode 3) duration = -0.1: durations must be > 0");
  p = good;
  p.phases[0].duration = std::nan("");
  ExpectInvalid(p, "phase 0 (mode 1) duration = nan: durations must be > 0");
  p = good;
  p.initial_state = Vector::Zero(3);
  ExpectInvalid(p, "initial_state has size 3: expected 2");
  p = good;
  p.initial_state[1] = INFINITY;
  ExpectInvalid(p, "initial_state[1] = inf: must be finite");
  p = good;
  p.phases[0].control_lower = Vector::Constant(1, 2.0);
  p.phases[0].control_upper = Vector::Constant(1, 1.0);
  ExpectInvalid(p, "phase 0 (mode 1) control bound 0: lower 2 is above upper 1");
  p = good;
  p.phases[0].control_lower = Vector::Constant(1, INFINITY);
  p.phases[0].control_upper = Vector::Constant(1, INFINITY);
  ExpectInvalid(p,
                "phase 0 (mode 1) control bound 0: lower inf, upper inf: expected lower < "
                "+inf and upper > -inf");
  p = good;
  p.phases[0].control_upper = Vector::Constant(1, -INFINITY);
  ExpectInvalid(p,
                "phase 0 (mode 1) control bound 0: lower -inf, upper -inf: expected lower < "
                "+inf and upper > -inf");
  p = good;
  p.phases[1].control_upper = Vector::Ones(2);
  ExpectInvalid(p, "phase 1 (mode 2) control_upper has size 2: expected 1");
  p = good;
  p.phases[1].control_lower = Vector::Constant(1, std::nan(""));
  ExpectInvalid(p, "phase 1 (mode 2) control bound 0 is NaN");
  p = good;
  p.phases[0].nominal_control = Vector::Zero(2);
  ExpectInvalid(p, "phase 0 (mode 1) nominal_control has size 2: expected 1");
  p = good;
  EditSystem(&p).transitions[0].jump = std::make_shared<AffineJump>(AffineJump::Identity(3));
  ExpectInvalid(p, "transition 0 (switch 1) jump input size has size 3: expected 2");
  p = good;
  p.switches[1].via_cost =
      std::make_shared<QuadraticPointCost>(Matrix::Identity(3, 3), Vector::Zero(3));
  ExpectInvalid(p, "switch 1 via cost state size has size 3: expected 2");
  p = good;
  p.terminal_cost = std::make_shared<QuadraticPointCost>(Matrix::Identity(1, 1), Vector::Zero(1));
  ExpectInvalid(p, "terminal cost state size has size 1: expected 2");
  p = good;
  p.phases[2].running_cost = std::make_shared<QuadraticRunningCost>(
      Matrix::Identity(2, 2), Vector::Zero(2), Matrix::Identity(2, 2), Vector::Zero(2));
  ExpectInvalid(p, "phase 2 (mode 3) running cost control size has size 2: expected 1");
  p = good;
  p.phases[0].time_cost_weight = std::nan("");
  ExpectInvalid(p, "phase 0 (mode 1) time_cost_weight = nan: must be >= 0 and finite");
}

TEST(HybridProblem, SetDurationsChecksItsInput) {
  HybridProblem p = MakeLinearSwitchingProblem();
  p.set_durations(Eigen::Vector3d(0.5, 1.5, 2.0));
  EXPECT_TRUE(p.switch_times().isApprox(Eigen::Vector3d(0.5, 2.0, 4.0)));
  EXPECT_DOUBLE_EQ(p.phases[1].step_length(), 0.015);
  EXPECT_THROW(p.set_durations(Eigen::Vector2d(1, 1)), std::invalid_argument);
  EXPECT_THROW(p.set_durations(Eigen::Vector3d(1, 0, 1)), std::invalid_argument);
  EXPECT_DOUBLE_EQ(p.phases[1].duration, 1.5);  // unchanged by a rejected call
}

TEST(PointCosts, RejectBadWeights) {
  Matrix asymmetric(2, 2);
  asymmetric << 1, 2, 0, 1;
  EXPECT_THROW(QuadraticPointCost(asymmetric, Vector::Zero(2)), std::invalid_argument);
  EXPECT_THROW(QuadraticPointCost(Matrix::Identity(2, 2), Vector::Zero(3)), std::invalid_argument);
  EXPECT_THROW(AffineJump(Matrix::Identity(2, 2), Vector::Zero(3)), std::invalid_argument);
  // Documented as positive semidefinite: Q = -1000 I ran to J = -1.4e10.
  try {
    QuadraticPointCost(-1000.0 * Matrix::Identity(2, 2), Vector::Zero(2));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "point cost Q is not positive semidefinite: smallest eigenvalue -1000");
  }
  Matrix indefinite(2, 2);
  indefinite << 1, 2, 2, 1;  // eigenvalues 3 and -1
  EXPECT_THROW(QuadraticPointCost(indefinite, Vector::Zero(2)), std::invalid_argument);
  EXPECT_THROW(QuadraticRunningCost(Matrix::Identity(2, 2), Vector::Zero(2),
                                    -Matrix::Identity(1, 1), Vector::Zero(1)),
               std::invalid_argument);
  EXPECT_NO_THROW(QuadraticPointCost(Matrix::Zero(2, 2), Vector::Zero(2)));  // semidefinite
}

// The tangents against Evaluate: l to the bit, l_dot = D' grad, l_ddot = D' H D for
// D = [X; U] (row-major directions), with a full Q and a diagonal R.
TEST(PointCosts, QuadraticRunningCostTangentsMatchEvaluate) {
  Matrix Q(3, 3);
  Q << 2.0, 0.5, 0.0, 0.5, 1.0, -0.2, 0.0, -0.2, 3.0;
  const QuadraticRunningCost cost(Q, Eigen::Vector3d(0.1, -0.2, 0.3), Matrix::Identity(2, 2) * 0.7,
                                  Eigen::Vector2d(1.0, -1.0));
  const Vector x = Eigen::Vector3d(0.4, 0.9, -1.1), u = Eigen::Vector2d(0.3, 0.8);
  const int p = 4;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> X(3, p), U(2, p);
  X << 1, 0, 0.5, -1, 0, 2, 0.1, 0, 0.3, 0, -0.7, 1;
  U << 0, 1, 0, 0.2, -1, 0, 0.4, 0;
  double l = 0, l_ref = 0;
  Vector l_dot(p);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> l_ddot(p, p);
  ASSERT_TRUE(cost.EvaluateTangents(x, u, p, X.data(), U.data(), &l, l_dot.data(), l_ddot.data()));
  Vector lx(3), lu(2);
  Matrix lxx(3, 3), lux(2, 3), luu(2, 2);
  cost.Evaluate(x, u, &l_ref, &lx, &lu, &lxx, &lux, &luu);
  EXPECT_EQ(l, l_ref);
  Matrix D(5, p);
  D << X, U;
  Matrix H(5, 5);
  H << lxx, lux.transpose(), lux, luu;
  Vector g(5);
  g << lx, lu;
  EXPECT_TRUE(testing::MatricesClose(l_dot, D.transpose() * g, 1e-14));
  EXPECT_TRUE(testing::MatricesClose(Matrix(l_ddot), D.transpose() * H * D, 1e-14));
}

TEST(LinearSwitchingParameters, RejectBadValues) {
  LinearSwitchingParameters p;
  p.durations[1] = 0;
  EXPECT_THROW(MakeLinearSwitchingProblem(p), std::invalid_argument);
  p = {};
  p.step = -1;
  EXPECT_THROW(MakeLinearSwitchingProblem(p), std::invalid_argument);
  p = {};
  p.stiffness[2] = -5;
  EXPECT_THROW(MakeLinearSwitchingProblem(p), std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
