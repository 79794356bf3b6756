// The model interface the integrators work on: one mode's vector field and a running cost.
//
// Notation (used across the project): x in R^n is the state, u in R^m the control held over a
// step; f(x,u) = dx/dt; fx = df/dx (n x n), fu = df/du (n x m); l(x,u) the running cost with
// gradient lx, lu and (possibly Gauss-Newton) Hessian blocks lxx, lux, luu.
#ifndef MULTIPHASE_INTEGRATORS_DYNAMICS_H_
#define MULTIPHASE_INTEGRATORS_DYNAMICS_H_

#include "core/types.h"

namespace multiphase {

// xdot = f(x, u) of one mode. Implementations must be thread-safe for concurrent const calls.
class Dynamics {
 public:
  virtual ~Dynamics() = default;
  virtual int state_size() const = 0;
  virtual int control_size() const = 0;
  // Writes f(x,u); also fx and fu when they are not null. Inputs have the right sizes
  // (callers validate); outputs are resized as needed.
  virtual void Evaluate(const Vector& x, const Vector& u, Vector* f, Matrix* fx,
                        Matrix* fu) const = 0;
};

// Running cost l(x, u), integrated over each step by the integrator. Thread-safe const calls.
class RunningCost {
 public:
  virtual ~RunningCost() = default;
  virtual int state_size() const = 0;
  virtual int control_size() const = 0;
  // Writes l; the gradient (lx, lu) and the Hessian blocks (lxx, lux = d2l/du dx, luu) when
  // not null. Gradients must be exact; Hessians may be Gauss-Newton approximations.
  virtual void Evaluate(const Vector& x, const Vector& u, double* l, Vector* lx, Vector* lu,
                        Matrix* lxx, Matrix* lux, Matrix* luu) const = 0;
};

// What every caller of user code checks once per call: the outputs that were asked for have
// the sizes of the interface (else a wrong size would read or write past a buffer later).
// Throw std::invalid_argument naming the interface, the output and both sizes, e.g.
// "Dynamics::Evaluate: f has size 1: expected 2".
void CheckDynamicsOutput(const Dynamics& dynamics, const Vector* f, const Matrix* fx,
                         const Matrix* fu);
void CheckRunningCostOutput(const RunningCost& cost, const Vector* lx, const Vector* lu,
                            const Matrix* lxx, const Matrix* lux, const Matrix* luu);

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_DYNAMICS_H_
