#include "integrators/integrator_factory.h"

#include <gtest/gtest.h>

#include "integrators/explicit_integrators.h"
#include "integrators/validation.h"

namespace multiphase {
namespace {

TEST(IntegratorFactory, MakesEveryBuiltInByName) {
  for (const std::string name :
       {"euler", "rk4", "implicit_euler", "radau5", "cvodes_bdf", "cvodes_adams"}) {
    EXPECT_EQ(MakeIntegrator(name)->name(), name);
  }
}

// Callers tell integrators apart by their capabilities, never by name (a registered adaptive
// integrator must not be taken for a fixed-step one).
TEST(IntegratorFactory, CapabilitiesSayWhatKindOfStepItIs) {
  IntegratorOptions options;
  options.rtol = 1e-7;
  for (const std::string name : {"euler", "rk4", "implicit_euler", "radau5"}) {
    const auto integrator = MakeIntegrator(name, options);
    EXPECT_FALSE(integrator->is_adaptive()) << name;
    EXPECT_EQ(integrator->relative_accuracy(), 0.0) << name;
    EXPECT_FALSE(integrator->Clone()->is_adaptive()) << name;
  }
  for (const std::string name : {"cvodes_bdf", "cvodes_adams"}) {
    const auto integrator = MakeIntegrator(name, options);
    EXPECT_TRUE(integrator->is_adaptive()) << name;
    EXPECT_EQ(integrator->relative_accuracy(), 1e-7) << name;
    EXPECT_EQ(integrator->Clone()->relative_accuracy(), 1e-7) << name;
  }
}

TEST(IntegratorFactory, UnknownNameListsTheKnownOnes) {
  try {
    MakeIntegrator("rk5");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "unknown integrator 'rk5'; known: cvodes_adams, cvodes_bdf, euler, "
                 "implicit_euler, radau5, rk4");
  }
}

TEST(IntegratorFactory, RejectsInvalidTolerances) {
  IntegratorOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  for (double rtol : {0.0, -1e-6, 1.0, std::numeric_limits<double>::quiet_NaN()}) {
    options = {};
    options.rtol = rtol;
    EXPECT_FALSE(options.IsValid(&error));
    EXPECT_THROW(MakeIntegrator("cvodes_bdf", options), std::invalid_argument);
  }
  for (double atol : {0.0, -1.0, std::numeric_limits<double>::infinity()}) {
    options = {};
    options.atol = atol;
    EXPECT_THROW(MakeIntegrator("cvodes_adams", options), std::invalid_argument);
  }
  // Tolerances CVODES cannot meet (CV_TOO_MUCH_ACC in every step), e.g. --rtol 1e-300.
  for (double rtol : {1e-300, 1e-16}) {
    options = {};
    options.rtol = rtol;
    EXPECT_FALSE(options.IsValid(&error));
    EXPECT_EQ(error, "rtol = " + FormatNumber(rtol) + ": must be in [1e-15, 1)");
  }
  options = {};
  options.rtol = kMinRelativeTolerance;
  EXPECT_TRUE(options.IsValid(&error));
  options = {};
  options.max_internal_steps = 0;
  try {
    MakeIntegrator("cvodes_bdf", options);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "integrator options: max_internal_steps = 0: must be > 0");
  }
}

TEST(IntegratorFactory, RegistersANewIntegrator) {
  class NamedEuler : public EulerIntegrator {
   public:
    std::string name() const override { return "my_euler"; }
  };
  RegisterIntegrator("my_euler",
                     [](const IntegratorOptions&) { return std::make_unique<NamedEuler>(); });
  EXPECT_EQ(MakeIntegrator("my_euler")->name(), "my_euler");
  const auto names = IntegratorNames();
  EXPECT_NE(std::find(names.begin(), names.end(), "my_euler"), names.end());
  EXPECT_THROW(RegisterIntegrator("", nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace multiphase
