// An affine mode xdot = A x + B u + c with its exact Jacobians (fx = A, fu = B): a linear model
// needs no functor, no automatic differentiation and, from Python, no binding of its own.
#ifndef MULTIPHASE_INTEGRATORS_LINEAR_DYNAMICS_H_
#define MULTIPHASE_INTEGRATORS_LINEAR_DYNAMICS_H_

#include "integrators/dynamics.h"

namespace multiphase {

class LinearDynamics final : public Dynamics {
 public:
  // A is n x n (n >= 1), B n x m (m >= 0; a 0-column B for an uncontrolled mode), c n entries.
  // Throws std::invalid_argument naming the argument, the expected and the actual size, or the
  // first entry that is NaN or Inf.
  LinearDynamics(const Matrix& A, const Matrix& B, const Vector& c);

  int state_size() const override { return static_cast<int>(A_.rows()); }
  int control_size() const override { return static_cast<int>(B_.cols()); }
  const Matrix& A() const { return A_; }
  const Matrix& B() const { return B_; }
  const Vector& c() const { return c_; }

  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override;
  // f_dot = A x_dot + B u_dot for any p: exact, and cheaper than forming fx and fu products.
  bool EvaluateTangents(const ConstVectorRef& x, const ConstVectorRef& u, int p,
                        const double* x_dot, const double* u_dot, Vector* f,
                        double* f_dot) const override;

 private:
  Matrix A_, B_;
  Vector c_;
};

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_LINEAR_DYNAMICS_H_
