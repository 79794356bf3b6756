#include "integrators/validation.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "integrators/dynamics.h"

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

// Sizes are compared first: the messages are built only on a mismatch (these run every step).
void CheckDynamicsOutput(const Dynamics& dynamics, const Vector* f, const Matrix* fx,
                         const Matrix* fu) {
  const int n = dynamics.state_size(), m = dynamics.control_size();
  if (f && f->size() != n) CheckSize("Dynamics::Evaluate: f", f->size(), n);
  if (fx && (fx->rows() != n || fx->cols() != n)) CheckSize("Dynamics::Evaluate: fx", *fx, n, n);
  if (fu && (fu->rows() != n || fu->cols() != m)) CheckSize("Dynamics::Evaluate: fu", *fu, n, m);
}

void CheckRunningCostOutput(const RunningCost& cost, const Vector* lx, const Vector* lu,
                            const Matrix* lxx, const Matrix* lux, const Matrix* luu) {
  const int n = cost.state_size(), m = cost.control_size();
  auto bad = [](const Matrix* a, int rows, int cols) {
    return a && (a->rows() != rows || a->cols() != cols);
  };
  if (lx && lx->size() != n) CheckSize("RunningCost::Evaluate: lx", lx->size(), n);
  if (lu && lu->size() != m) CheckSize("RunningCost::Evaluate: lu", lu->size(), m);
  if (bad(lxx, n, n)) CheckSize("RunningCost::Evaluate: lxx", *lxx, n, n);
  if (bad(lux, m, n)) CheckSize("RunningCost::Evaluate: lux", *lux, m, n);
  if (bad(luu, m, m)) CheckSize("RunningCost::Evaluate: luu", *luu, m, m);
}

}  // namespace multiphase
