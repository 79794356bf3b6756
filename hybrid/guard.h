// Guards of a hybrid system: g(x) on the state of the mode a transition leaves, whose zero
// crossing in a given direction triggers the transition (touchdown when the foot height falls
// through 0). The event simulator locates the crossings (CVODES root finding on g); the cycle
// events of the periodic gains need the gradient g_x at the nominal event, for the projection
// P = I - f- g_x' / (g_x' f-) (periodic_gains.h).
#ifndef MULTIPHASE_HYBRID_GUARD_H_
#define MULTIPHASE_HYBRID_GUARD_H_

#include <string>
#include <utility>

#include "integrators/autodiff.h"
#include "integrators/dynamics.h"

namespace multiphase {

// Which zero crossings of a guard trigger its transition.
enum class CrossingDirection {
  kRising,   // g goes from < 0 to > 0.
  kFalling,  // g goes from > 0 to < 0.
  kEither,   // either way.
};

// g(x) and its gradient. Implementations must be thread-safe for concurrent const calls and
// smooth near their zeros (CVODES locates them on the solution's interpolating polynomial).
class Guard {
 public:
  virtual ~Guard() = default;
  virtual int state_size() const = 0;
  // Returns g(x); writes dg/dx (state_size() entries) when gradient is not null. x has
  // state_size() entries (callers check) and is a view, as for Dynamics::Evaluate.
  virtual double Evaluate(const ConstVectorRef& x, Vector* gradient) const = 0;
};

// g(x) = a' x + b, e.g. a wall at position p: a = e_position, b = -p.
class AffineGuard : public Guard {
 public:
  // Throws std::invalid_argument if a is empty or a or b is not finite.
  AffineGuard(const Vector& a, double b);
  int state_size() const override { return static_cast<int>(a_.size()); }
  const Vector& a() const { return a_; }
  double b() const { return b_; }
  double Evaluate(const ConstVectorRef& x, Vector* gradient) const override;

 private:
  Vector a_;
  double b_;
};

// A nonlinear guard from a templated functor
//   template <typename T> T operator()(const T* x) const;
// with its exact gradient by automatic differentiation (as AutoDiffJump for jumps).
template <class Function, int kStates>
class AutoDiffGuard : public Guard {
 public:
  explicit AutoDiffGuard(Function function) : function_(std::move(function)) {}
  int state_size() const override { return kStates; }
  const Function& function() const { return function_; }
  double Evaluate(const ConstVectorRef& x, Vector* gradient) const override {
    if (gradient == nullptr) return function_(x.data());
    double g = 0.0;
    Eigen::Matrix<double, 1, kStates> jacobian;
    EvaluateWithJacobian<kStates, 1>([this](const auto* z, auto* y) { y[0] = function_(z); },
                                     x.data(), &g, &jacobian);
    *gradient = jacobian.transpose();
    return g;
  }

 private:
  Function function_;
};

// Calls a guard as user code: g(x) and, when gradient is not null, its gradient, checked.
// Throws std::invalid_argument naming `what` (e.g. "transition 0 (touchdown) guard") on an x of
// the wrong size, a gradient of the wrong size, or a non-finite value or gradient.
double EvaluateGuard(const std::string& what, const Guard& guard, const Vector& x,
                     Vector* gradient);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_GUARD_H_
