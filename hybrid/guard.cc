#include "hybrid/guard.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "integrators/validation.h"

namespace multiphase {

AffineGuard::AffineGuard(const Vector& a, double b) : a_(a), b_(b) {
  if (a_.size() == 0)
    throw std::invalid_argument("AffineGuard a is empty: expected the state size");
  CheckFinite("AffineGuard a", a_);
  CheckFinite("AffineGuard b", b_);
}

double AffineGuard::Evaluate(const ConstVectorRef& x, Vector* gradient) const {
  if (gradient != nullptr) *gradient = a_;
  return a_.dot(x) + b_;
}

double EvaluateGuard(const std::string& what, const Guard& guard, const Vector& x,
                     Vector* gradient) {
  CheckSize(what + " state", x.size(), guard.state_size());
  const double g = guard.Evaluate(x, gradient);
  if (!std::isfinite(g)) {
    throw std::invalid_argument(what + " g(x) = " + FormatNumber(g) + " at x = " + FormatVector(x) +
                                ": expected a finite value");
  }
  if (gradient != nullptr) {
    CheckSize(what + " Guard::Evaluate: gradient", gradient->size(), guard.state_size());
    CheckFinite(what + " gradient", *gradient);
  }
  return g;
}

}  // namespace multiphase
