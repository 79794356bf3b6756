// Shared test helpers: central differences and the one tolerance rule all derivative checks use.
#ifndef MULTIPHASE_TESTS_TEST_SUPPORT_H_
#define MULTIPHASE_TESTS_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "integrators/dynamics.h"

namespace multiphase {
namespace testing {

// d g / d z at z by central differences with step `step` * (1 + |z_i|).
Matrix CentralDifferences(const std::function<Vector(const Vector&)>& g, const Vector& z,
                          double step);

// The tolerance rule: |actual - expected| <= tolerance * (1 + max |expected|), entrywise.
::testing::AssertionResult MatricesClose(const Matrix& actual, const Matrix& expected,
                                         double tolerance);

// Whether `text` contains `part` (a message check that prints the whole message on failure).
::testing::AssertionResult Contains(const std::string& text, const std::string& part);

// Slope of log(error) against log(step) by least squares.
double LogLogSlope(const std::vector<double>& steps, const std::vector<double>& errors);

}  // namespace testing
}  // namespace multiphase

#endif  // MULTIPHASE_TESTS_TEST_SUPPORT_H_
