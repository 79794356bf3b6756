#include "hybrid/rollout.h"

#include <gtest/gtest.h>

#include "models/linear_switching.h"

namespace multiphase {
namespace {

std::vector<Vector> Steps(std::initializer_list<double> values) {
  std::vector<Vector> u;
  for (double v : values) u.push_back(Vector::Constant(1, v));
  return u;
}

TEST(ResampleControls, KeepsTheSameGridAndTheIntegral) {
  const std::vector<Vector> source = Steps({1, 2, 3, 4, 5, 6});
  const auto same = ResamplePhaseControls(source, 6);
  for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(same[k][0], source[k][0]);
  // Coarser: exact averages over each target step.
  const auto coarse = ResamplePhaseControls(source, 4);
  EXPECT_NEAR(coarse[0][0], (1 + 0.5 * 2) / 1.5, 1e-14);
  double integral = 0;
  for (const auto& u : coarse) integral += u[0] / 4;
  EXPECT_NEAR(integral, 21.0 / 6, 1e-14);
  // Finer: each source step repeated.
  const auto fine = ResamplePhaseControls(Steps({1, 2}), 4);
  EXPECT_DOUBLE_EQ(fine[1][0], 1.0);
  EXPECT_DOUBLE_EQ(fine[2][0], 2.0);
}

TEST(ResampleControls, MapsEveryPhaseOntoTheTargetGrid) {
  LinearSwitchingParameters coarse;
  coarse.step = 0.1;
  LinearSwitchingParameters fine;
  fine.step = 0.025;
  const HybridProblem from = MakeLinearSwitchingProblem(coarse),
                      to = MakeLinearSwitchingProblem(fine);
  const Controls u = ResampleControls(NominalControls(from), to);
  EXPECT_NO_THROW(CheckControls(to, u));
  EXPECT_THROW(ResamplePhaseControls({}, 3), std::invalid_argument);
  EXPECT_THROW(ResamplePhaseControls(Steps({1}), 0), std::invalid_argument);
  EXPECT_THROW(ResampleControls(Controls(2), to), std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
