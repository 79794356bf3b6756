#include "tests/test_support.h"

#include <cmath>
#include <sstream>

namespace multiphase {
namespace testing {

Matrix CentralDifferences(const std::function<Vector(const Vector&)>& g, const Vector& z,
                          double step) {
  const Vector g0 = g(z);
  Matrix jacobian(g0.size(), z.size());
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const double delta = step * (1.0 + std::abs(z[i]));
    Vector plus = z, minus = z;
    plus[i] += delta;
    minus[i] -= delta;
    jacobian.col(i) = (g(plus) - g(minus)) / (2.0 * delta);
  }
  return jacobian;
}

::testing::AssertionResult MatricesClose(const Matrix& actual, const Matrix& expected,
                                         double tolerance) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols()) {
    return ::testing::AssertionFailure()
           << "sizes differ: " << actual.rows() << "x" << actual.cols() << " vs " << expected.rows()
           << "x" << expected.cols();
  }
  const double scale = 1.0 + (expected.size() ? expected.cwiseAbs().maxCoeff() : 0.0);
  const double error = (actual - expected).cwiseAbs().maxCoeff();
  if (!(error <= tolerance * scale)) {
    std::ostringstream out;
    out << "max |actual - expected| = " << error << " > " << tolerance << " * " << scale
        << "\nactual:\n"
        << actual << "\nexpected:\n"
        << expected;
    return ::testing::AssertionFailure() << out.str();
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

double LogLogSlope(const std::vector<double>& steps, const std::vector<double>& errors) {
  const int n = static_cast<int>(steps.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i = 0; i < n; ++i) {
    const double x = std::log(steps[i]), y = std::log(errors[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace testing
}  // namespace multiphase
