#include "temporal/durations.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/test_support.h"

namespace multiphase {
namespace {

void CheckRoundTripAndJacobian(const DurationParametrization& p, const Vector& tau) {
  const Vector z = p.Parameters(tau);
  EXPECT_EQ(z.size(), p.parameter_count());
  EXPECT_TRUE(testing::MatricesClose(p.Durations(z), tau, 1e-12));
  const Matrix numeric =
      testing::CentralDifferences([&](const Vector& v) { return p.Durations(v); }, z, 1e-6);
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
  EXPECT_THROW(DurationParametrization(FinalTime::kFree, tau, Eigen::Vector2d(-1, 0)),
               std::invalid_argument);
  EXPECT_THROW(DurationParametrization(FinalTime::kFree, tau, Eigen::Vector2d(0.5, 0),
                                       Eigen::Vector2d(0.4, 2)),
               std::invalid_argument);
  EXPECT_THROW(DurationParametrization(FinalTime::kFree, tau, Eigen::Vector2d(1.0, 0)),
               std::invalid_argument);
  EXPECT_THROW(DurationParametrization(FinalTime::kFree, tau, Vector::Zero(3)),
               std::invalid_argument);
  EXPECT_THROW(DurationParametrization(FinalTime::kFixed, tau, Vector(), Eigen::Vector2d(2, 2)),
               std::invalid_argument);
  try {
    DurationParametrization(FinalTime::kFree, tau, Eigen::Vector2d(0.0, 0.0),
                            Eigen::Vector2d(3.0, 0.5));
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

TEST(DurationParametrization, ProjectedGradientIsZeroOnlyAtFirstOrderOptima) {
  const Vector tau = Eigen::Vector3d(1.0, 0.5, 2.0);
  const Vector g = Eigen::Vector3d(0.3, -0.2, 0.1);
  // Inside the box and free: g itself.
  const DurationParametrization free(FinalTime::kFree, tau);
  EXPECT_TRUE(testing::MatricesClose(free.ProjectedGradient(tau, g), g, 1e-15));
  // On a lower bound with g pushing into it: that component vanishes; pulling away: it stays.
  const DurationParametrization bounded(FinalTime::kFree, Eigen::Vector3d(1.0 + 1e-12, 0.5, 2.0),
                                        Eigen::Vector3d(1.0, 0.0, 0.0));
  const Vector at_bound = Eigen::Vector3d(1.0, 0.5, 2.0);
  EXPECT_NEAR(bounded.ProjectedGradient(at_bound, g)[0], 0.0, 1e-15);
  EXPECT_NEAR(bounded.ProjectedGradient(at_bound, -g)[0], -0.3, 1e-15);
  // Fixed final time, inside: g minus its mean (the gradient on sum(dtau) = 0).
  const DurationParametrization fixed(FinalTime::kFixed, tau);
  EXPECT_TRUE(testing::MatricesClose(fixed.ProjectedGradient(tau, g),
                                     (g.array() - g.mean()).matrix(), 1e-15));
  // Fixed final time with phase 1 on its lower bound and g pushing into it: only phases 0
  // and 2 trade time, so the projected gradient is (g0 - g2) / 2 on them and 0 on phase 1.
  const DurationParametrization fixed_bounded(FinalTime::kFixed,
                                              Eigen::Vector3d(1.0, 0.5 + 1e-9, 2.0 - 1e-9),
                                              Eigen::Vector3d(0.0, 0.5, 0.0));
  const Vector on_face = Eigen::Vector3d(1.0, 0.5, 2.0);
  const Vector pushing = Eigen::Vector3d(0.1, 0.5, -0.1);
  const Vector p = fixed_bounded.ProjectedGradient(on_face, pushing);
  EXPECT_NEAR(p[0], 0.1, 1e-12);
  EXPECT_NEAR(p[1], 0.0, 1e-12);
  EXPECT_NEAR(p[2], -0.1, 1e-12);
}

// The projected gradient is the gradient, in its own units, not the step to a bound: half a
// second from its lower bound, a gradient of 1e8 pushing into it stays 1e8 (L-BFGS-B's
// tau - P(tau - g) would be 0.5), and only on the bound does it vanish.
TEST(DurationParametrization, ProjectedGradientKeepsItsSizeAwayFromTheBound) {
  const Vector g = Vector::Constant(1, 1e8);
  const DurationParametrization bounded(FinalTime::kFree, Vector::Constant(1, 1.0),
                                        Vector::Constant(1, 0.5));
  EXPECT_EQ(bounded.ProjectedGradient(Vector::Constant(1, 1.0), g)[0], 1e8);
  EXPECT_EQ(bounded.ProjectedGradient(Vector::Constant(1, 0.5 + 1e-6), g)[0], 1e8);
  EXPECT_EQ(bounded.ProjectedGradient(Vector::Constant(1, 0.5 + 1e-9), g)[0], 0.0);
  // Fixed final time, weights (1e6, 0) at (1, 1): the difference on sum(dtau) = 0, until the
  // first phase reaches its bound.
  const DurationParametrization fixed(FinalTime::kFixed, Eigen::Vector2d(1.0, 1.0),
                                      Eigen::Vector2d(0.2, 0.2));
  const Vector weights = Eigen::Vector2d(1e6, 0.0);
  EXPECT_TRUE(testing::MatricesClose(fixed.ProjectedGradient(Eigen::Vector2d(1.0, 1.0), weights),
                                     Eigen::Vector2d(5e5, -5e5), 1e-15));
  EXPECT_TRUE(testing::MatricesClose(fixed.ProjectedGradient(Eigen::Vector2d(0.2, 1.8), weights),
                                     Vector::Zero(2), 1e-15));
}

}  // namespace
}  // namespace multiphase
