// Table I's model (docs/models.md Sec. 1): its solver settings.
#include "models/linear_switching.h"

#include <gtest/gtest.h>

#include <string>

namespace multiphase {
namespace {

// Each time optimization is the method asked for, with the settings' `ilqr` as changed after
// construction as its inner iLQR; the paper's descent has its own learning rate and stop.
TEST(LinearSwitchingSolverSettings, TimeOptimizationIsTheMethodWithTheIlqr) {
  LinearSwitchingSolverSettings settings;
  settings.ilqr.num_threads = 1;
  const TemporalOptions descent = settings.TimeOptimization(TemporalMethod::kGradientDescent);
  const TemporalOptions lbfgs = settings.TimeOptimization(TemporalMethod::kLbfgs);
  EXPECT_EQ(descent.method, TemporalMethod::kGradientDescent);
  EXPECT_EQ(lbfgs.method, TemporalMethod::kLbfgs);
  EXPECT_EQ(descent.inner.num_threads, 1);
  EXPECT_EQ(lbfgs.inner.num_threads, 1);
  EXPECT_EQ(descent.learning_rate, 3e-3);
  EXPECT_EQ(descent.function_tolerance, 1e-6);
  EXPECT_EQ(lbfgs.function_tolerance, TemporalOptions().function_tolerance);
  std::string error;
  EXPECT_TRUE(descent.IsValid(&error)) << error;
  EXPECT_TRUE(lbfgs.IsValid(&error)) << error;
}

}  // namespace
}  // namespace multiphase
