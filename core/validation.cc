#include "core/validation.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace multiphase {

void CheckSize(const std::string& what, Eigen::Index actual, Eigen::Index expected) {
  if (actual != expected) {
    throw std::invalid_argument(what + " has size " + std::to_string(actual) + ": expected " +
                                std::to_string(expected));
  }
}

void CheckSize(const std::string& what, const Eigen::MatrixXd& actual, Eigen::Index rows,
               Eigen::Index cols) {
  if (actual.rows() != rows || actual.cols() != cols) {
    throw std::invalid_argument(what + " has size " + std::to_string(actual.rows()) + "x" +
                                std::to_string(actual.cols()) + ": expected " +
                                std::to_string(rows) + "x" + std::to_string(cols));
  }
}

void CheckFinite(const std::string& what, const Eigen::Ref<const Eigen::MatrixXd>& value) {
  for (Eigen::Index j = 0; j < value.cols(); ++j) {
    for (Eigen::Index i = 0; i < value.rows(); ++i) {
      if (!std::isfinite(value(i, j))) {
        const std::string index =
            value.cols() == 1 ? std::to_string(i) : std::to_string(i) + "," + std::to_string(j);
        throw std::invalid_argument(what + "[" + index + "] = " + FormatNumber(value(i, j)) +
                                    ": must be finite");
      }
    }
  }
}

void CheckFinite(const std::string& what, double value) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(what + " = " + FormatNumber(value) + ": must be finite");
  }
}

void CheckPositive(const std::string& what, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(what + " = " + FormatNumber(value) + ": must be > 0 and finite");
  }
}

std::string FormatNumber(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

std::string FormatVector(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + FormatNumber(v[i]);
  return s + "]";
}

}  // namespace multiphase
