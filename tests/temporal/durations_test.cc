#include "temporal/durations.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace multiphase {
namespace {

void CheckRoundTripAndJacobian(const DurationParametrization& p, const Vector& tau) {
  const Vector z = p.Parameters(tau);
  EXPECT_EQ(z.size(), p.parameter_count());
  EXPECT_TRUE(testing::MatricesClose(p.Durations(z), tau, 1e-12));
  const Matrix numeric = testing::CentralDifferences([&](const Vector& v) { return p.Durations(v); }, z, 1e-6);
  EXPECT_TRUE(testing::MatricesClose(p.Jacobian(z), numeric, 1e-8));
}

TEST(DurationParametrization, FreeFinalTime) {
  const Vector tau = Eigen::Vector3d(1.0, 0.5, 2.0);
  CheckRoundTripAndJacobian(DurationParametrization(FinalTime::kFree, tau), tau);
  const DurationParametrization bounded(FinalTime::kFree, tau, Eigen::Vector3d(0.2, 0.1, 0.0),
                                        Eigen::Vector3d(1.5, INFINITY, 3.0));
  CheckRoundTripAndJacobian(bounded, tau);
  // Any parameters map inside the bounds.
  for (double s : {-50.0, 50.0}) {
    const Vector t = bounded.Durations(Vector::Constant(3, s));
    EXPECT_GE(t[0], 0.2);
    EXPECT_LE(t[0], 1.5);
    EXPECT_GE(t[1], 0.1);
    EXPECT_LE(t[2], 3.0);
  }
}

TEST(DurationParametrization, FixedFinalTimeKeepsTheTotal) {
  const Vector tau = Eigen::Vector3d(1.0, 0.5, 2.0);
  const DurationParametrization p(FinalTime::kFixed, tau, Eigen::Vector3d(0.1, 0.1, 0.1));
  EXPECT_EQ(p.parameter_count(), 2);
  CheckRoundTripAndJacobian(p, tau);
  for (double s : {-30.0, 0.0, 7.0}) {
    const Vector t = p.Durations(Eigen::Vector2d(s, -s));
    EXPECT_NEAR(t.sum(), 3.5, 1e-12);
    EXPECT_TRUE((t.array() >= 0.1 - 1e-15).all());
  }
}

TEST(DurationParametrization, RejectsBadBounds) {
  const Vector tau = Eigen::Vector2d(1.0, 1.0);
  EXPECT_THROW(DurationParametrization(FinalTime::kFree, tau, Eigen::Vector2d(-1, 0)), std::invalid_argument);
  EXPECT_THROW(DurationParametrization(FinalTime::kFree, tau, Eigen::Vector2d(0.5, 0), Eigen::Vector2d(0.4, 2)), std::invalid_argument);
  EXPECT_THROW(DurationParametrization(FinalTime::kFree, tau, Eigen::Vector2d(1.0, 0)), std::invalid_argument);
  EXPECT_THROW(DurationParametrization(FinalTime::kFree, tau, Vector::Zero(3)), std::invalid_argument);
  EXPECT_THROW(DurationParametrization(FinalTime::kFixed, tau, Vector(), Eigen::Vector2d(2, 2)), std::invalid_argument);
  try {
    DurationParametrization(FinalTime::kFree, tau, Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(3.0, 0.5));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "phase 1 duration = 1: must lie strictly inside its bounds (0, 0.5)");
  }
}

TEST(ScalingFactors, RoundTrip) {
  const Vector nominal = Eigen::Vector2d(1.0, 2.0);
  const Vector tau = Eigen::Vector2d(0.5, 4.0);
  const Vector beta = ScalingFactors(nominal, tau);
  EXPECT_TRUE(beta.isApprox(Eigen::Vector2d(2.0, 0.5)));
  EXPECT_TRUE(DurationsFromScaling(nominal, beta).isApprox(tau));
  EXPECT_THROW(DurationsFromScaling(nominal, Eigen::Vector2d(1.0, 0.0)), std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
