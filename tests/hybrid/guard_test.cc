// Guards: the affine guard's value and gradient, the automatic-differentiation guard's gradient
// against central differences, and the checks of EvaluateGuard on misbehaving user guards.
#include "hybrid/guard.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "tests/test_support.h"

namespace multiphase {
namespace {

// The foot height of a leg of length 0.75 at angle x[1] below a hip at height x[0].
struct FootHeight {
  template <typename T>
  T operator()(const T* x) const {
    using std::cos;
    return x[0] - 0.75 * cos(x[1]) + x[0] * x[2];
  }
};

TEST(AffineGuard, ValueAndGradient) {
  const AffineGuard wall(Eigen::Vector2d(1.0, 0.0), -1.0);  // x = 1
  EXPECT_EQ(wall.state_size(), 2);
  Vector gradient;
  EXPECT_DOUBLE_EQ(wall.Evaluate(Eigen::Vector2d(0.25, 3.0), &gradient), -0.75);
  EXPECT_EQ(gradient, Eigen::Vector2d(1.0, 0.0));
  EXPECT_DOUBLE_EQ(wall.Evaluate(Eigen::Vector2d(1.5, 3.0), nullptr), 0.5);
}

TEST(AffineGuard, RejectsBadCoefficients) {
  EXPECT_THROW(AffineGuard(Vector(), 0.0), std::invalid_argument);
  EXPECT_THROW(AffineGuard(Eigen::Vector2d(NAN, 0.0), 0.0), std::invalid_argument);
  EXPECT_THROW(AffineGuard(Eigen::Vector2d(1.0, 0.0), INFINITY), std::invalid_argument);
}

TEST(AutoDiffGuard, GradientMatchesCentralDifferences) {
  const AutoDiffGuard<FootHeight, 3> guard(FootHeight{});
  EXPECT_EQ(guard.state_size(), 3);
  const Vector x = Eigen::Vector3d(0.8, -0.1, 0.3);
  Vector gradient;
  const double g = guard.Evaluate(x, &gradient);
  EXPECT_DOUBLE_EQ(g, FootHeight{}(x.data()));
  EXPECT_DOUBLE_EQ(guard.Evaluate(x, nullptr), g);
  const Matrix fd = testing::CentralDifferences(
      [&](const Vector& z) { return Vector::Constant(1, guard.Evaluate(z, nullptr)); }, x, 1e-6);
  EXPECT_TRUE(testing::MatricesClose(gradient.transpose(), fd, 1e-8));
  // The exact value: d/dx1 (-0.75 cos x1) = 0.75 sin x1.
  EXPECT_DOUBLE_EQ(gradient[1], 0.75 * std::sin(x[1]));
}

// Misbehaving guards, as user code may be.
class BadGuard : public Guard {
 public:
  enum class Fault { kNanValue, kShortGradient, kNanGradient };
  explicit BadGuard(Fault fault) : fault_(fault) {}
  int state_size() const override { return 2; }
  double Evaluate(const ConstVectorRef& x, Vector* gradient) const override {
    if (gradient) *gradient = Eigen::Vector2d(1.0, 0.0);
    if (fault_ == Fault::kShortGradient && gradient) gradient->resize(1);
    if (fault_ == Fault::kNanGradient && gradient) (*gradient)[1] = NAN;
    return fault_ == Fault::kNanValue ? std::numeric_limits<double>::quiet_NaN() : x[0];
  }

 private:
  Fault fault_;
};

TEST(EvaluateGuard, ChecksSizesAndFiniteness) {
  const AffineGuard wall(Eigen::Vector2d(1.0, 0.0), -1.0);
  Vector gradient;
  EXPECT_DOUBLE_EQ(EvaluateGuard("wall", wall, Eigen::Vector2d(2.0, 0.0), &gradient), 1.0);
  try {
    EvaluateGuard("transition 0 (wall) guard", wall, Vector::Zero(3), nullptr);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(testing::Contains(e.what(), "transition 0 (wall) guard state has size 3"));
  }
  const Vector x = Eigen::Vector2d(0.5, 0.0);
  EXPECT_THROW(EvaluateGuard("g", BadGuard(BadGuard::Fault::kNanValue), x, nullptr),
               std::invalid_argument);
  EXPECT_THROW(EvaluateGuard("g", BadGuard(BadGuard::Fault::kShortGradient), x, &gradient),
               std::invalid_argument);
  EXPECT_THROW(EvaluateGuard("g", BadGuard(BadGuard::Fault::kNanGradient), x, &gradient),
               std::invalid_argument);
  // Without a gradient asked for, only the value is checked.
  EXPECT_DOUBLE_EQ(EvaluateGuard("g", BadGuard(BadGuard::Fault::kNanGradient), x, nullptr), 0.5);
}

}  // namespace
}  // namespace multiphase
