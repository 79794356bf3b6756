#include "core/validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace multiphase {
namespace {

// The message of what `check` throws (std::invalid_argument), or "" if it does not throw.
template <class Check>
std::string Message(Check check) {
  try {
    check();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Validation, CheckSizeNamesBothSizes) {
  EXPECT_EQ(Message([] { CheckSize("x", 3, 2); }), "x has size 3: expected 2");
  EXPECT_EQ(Message([] { CheckSize("x", 2, 2); }), "");
  EXPECT_EQ(Message([] { CheckSize("Q", Matrix::Zero(3, 3), 2, 3); }),
            "Q has size 3x3: expected 2x3");
  EXPECT_EQ(Message([] { CheckSize("Q", Matrix::Zero(2, 3), 2, 3); }), "");
}

TEST(Validation, CheckFiniteNamesTheFirstBadEntry) {
  Vector v = Vector::Zero(3);
  v[1] = NAN;
  EXPECT_EQ(Message([&] { CheckFinite("v", v); }), "v[1] = nan: must be finite");
  Matrix m = Matrix::Zero(2, 2);
  m(1, 0) = std::numeric_limits<double>::infinity();
  m(0, 1) = NAN;  // column-major: (1, 0) comes first
  EXPECT_EQ(Message([&] { CheckFinite("m", m); }), "m[1,0] = inf: must be finite");
  EXPECT_EQ(Message([] { CheckFinite("a", -INFINITY); }), "a = -inf: must be finite");
  EXPECT_EQ(Message([] { CheckFinite("a", 1.0); }), "");
}

TEST(Validation, CheckPositiveRejectsZeroNegativeAndNonFinite) {
  EXPECT_EQ(Message([] { CheckPositive("h", 0.0); }), "h = 0: must be > 0 and finite");
  EXPECT_EQ(Message([] { CheckPositive("h", -1.0); }), "h = -1: must be > 0 and finite");
  EXPECT_EQ(Message([] { CheckPositive("h", NAN); }), "h = nan: must be > 0 and finite");
  EXPECT_EQ(Message([] { CheckPositive("h", INFINITY); }), "h = inf: must be > 0 and finite");
  EXPECT_EQ(Message([] { CheckPositive("h", 1e-300); }), "");
}

TEST(Validation, FormatsNumbersAndVectors) {
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(1.0 / 3.0), "0.3333333333");
  EXPECT_EQ(FormatVector(Eigen::Vector3d(1.0, -2.5, 0.0)), "[1, -2.5, 0]");
  EXPECT_EQ(FormatVector(Vector()), "[]");
}

}  // namespace
}  // namespace multiphase
