#include "integrators/dynamics.h"

#include <cmath>
#include <exception>

#include "core/validation.h"

namespace multiphase {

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

std::string DescribeNonFiniteDynamics(const Dynamics& dynamics, const ConstVectorRef& x,
                                      const ConstVectorRef& u) {
  const int n = dynamics.state_size(), m = dynamics.control_size();
  Vector f(n);
  Matrix fx(n, n), fu(n, m);
  try {
    dynamics.Evaluate(x, u, &f, &fx, &fu);
    CheckDynamicsOutput(dynamics, &f, &fx, &fu);
  } catch (const std::exception&) {
    return "";
  }
  const std::string at = " at x = " + FormatVector(x) + ", u = " + FormatVector(u);
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(f[i]))
      return "the dynamics' f[" + std::to_string(i) + "] = " + FormatNumber(f[i]) + at;
  }
  const auto entry = [&](const char* name, const Matrix& a) -> std::string {
    for (Eigen::Index c = 0; c < a.cols(); ++c) {
      for (Eigen::Index r = 0; r < a.rows(); ++r) {
        if (!std::isfinite(a(r, c))) {
          return std::string("the dynamics' Jacobian ") + name + "[" + std::to_string(r) + "," +
                 std::to_string(c) + "] = " + FormatNumber(a(r, c)) + at;
        }
      }
    }
    return "";
  };
  std::string found = entry("fx", fx);
  return found.empty() ? entry("fu", fu) : found;
}

}  // namespace multiphase
