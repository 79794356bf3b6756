// The model interface the integrators work on: one mode's vector field and a running cost.
//
// Notation (used across the project): x in R^n is the state, u in R^m the control held over a
// step; f(x,u) = dx/dt; fx = df/dx (n x n), fu = df/du (n x m); l(x,u) the running cost with
// gradient lx, lu and (possibly Gauss-Newton) Hessian blocks lxx, lux, luu.
#ifndef MULTIPHASE_INTEGRATORS_DYNAMICS_H_
#define MULTIPHASE_INTEGRATORS_DYNAMICS_H_

#include <string>

#include "core/types.h"

namespace multiphase {

// xdot = f(x, u) of one mode. Implementations must be thread-safe for concurrent const calls.
//
// Modes are time-invariant: f depends on x and u only, not on t. The steps rely on it (each
// step integrates from s = 0, whatever its start time: integrators/step_equations.h), and so
// does the duration gradient: moving a switch instant shifts the later phases in time without
// changing their flows (temporal/duration_gradient.h). A mode that needs time carries it as a
// state with xdot = 1.
class Dynamics {
 public:
  virtual ~Dynamics() = default;
  virtual int state_size() const = 0;
  virtual int control_size() const = 0;
  // Writes f(x,u); also fx and fu when they are not null. Inputs have the right sizes
  // (callers validate) and are views, so that a caller passes solver memory without a copy.
  // Outputs arrive preallocated, with their sizes (n, n x n, n x m; contents unspecified:
  // write every entry): every caller in the library sizes them once and reuses them, so that
  // an evaluation allocates nothing. The library's own implementations also size an output
  // that arrives with another size (for callers such as tests).
  virtual void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                        Matrix* fu) const = 0;
  // Optional: f and its derivatives along p directions of the inputs, f_dot = fx x_dot + fu u_dot,
  // without fx and fu. x_dot (n x p), u_dot (m x p) and f_dot (n x p) are row-major arrays (row i:
  // the derivatives of component i along the p directions); f as for Evaluate. Returns false
  // when not provided for this p (the default): the caller then uses Evaluate's Jacobians. The
  // library asks p = n + m + 1 (the rk4 step's sensitivities to x, u and h), where forward-mode
  // automatic differentiation gets f_dot for about the price of fx and fu (AutoDiffDynamics).
  virtual bool EvaluateTangents(const ConstVectorRef& /*x*/, const ConstVectorRef& /*u*/, int /*p*/,
                                const double* /*x_dot*/, const double* /*u_dot*/, Vector* /*f*/,
                                double* /*f_dot*/) const {
    return false;
  }
};

// Running cost l(x, u), integrated over each step by the integrator. Thread-safe const calls;
// time-invariant, as the modes.
class RunningCost {
 public:
  virtual ~RunningCost() = default;
  virtual int state_size() const = 0;
  virtual int control_size() const = 0;
  // Writes l; the gradient (lx, lu) and the Hessian blocks (lxx, lux = d2l/du dx, luu) when
  // not null. Gradients must be exact; Hessians may be Gauss-Newton approximations. Inputs and
  // outputs as for Dynamics::Evaluate: views in, preallocated outputs (n, m, n x n, m x n,
  // m x m).
  virtual void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, double* l, Vector* lx,
                        Vector* lu, Matrix* lxx, Matrix* lux, Matrix* luu) const = 0;
  // Optional, as Dynamics::EvaluateTangents: l and l_dot = x_dot' lx + u_dot' lu (p values)
  // for row-major x_dot (n x p) and u_dot (m x p); false when not provided for this p. When
  // l_ddot is not null, also the Hessian along the directions (p x p, row-major),
  // D' [lxx lux'; lux luu] D with D = [x_dot; u_dot] and the Hessian Evaluate gives (so
  // possibly Gauss-Newton): what the rk4 step's exact cost model needs at each stage, for a
  // residual cost r' W r at the price of r outer products of r_dot instead of D' H D.
  virtual bool EvaluateTangents(const ConstVectorRef& /*x*/, const ConstVectorRef& /*u*/, int /*p*/,
                                const double* /*x_dot*/, const double* /*u_dot*/, double* /*l*/,
                                double* /*l_dot*/, double* /*l_ddot*/) const {
    return false;
  }
};

// What a caller does before Evaluate: gives the outputs that are not null the sizes of the
// interface with n states and m controls (the caller knows them: its inputs have them). Inline
// compares, so that once the outputs have their sizes this costs next to nothing per call.
inline void SizeDynamicsOutput(Eigen::Index n, Eigen::Index m, Vector* f, Matrix* fx, Matrix* fu) {
  if (f && f->size() != n) f->resize(n);
  if (fx && (fx->rows() != n || fx->cols() != n)) fx->resize(n, n);
  if (fu && (fu->rows() != n || fu->cols() != m)) fu->resize(n, m);
}
inline void SizeRunningCostOutput(Eigen::Index n, Eigen::Index m, Vector* lx, Vector* lu,
                                  Matrix* lxx, Matrix* lux, Matrix* luu) {
  if (lx && lx->size() != n) lx->resize(n);
  if (lu && lu->size() != m) lu->resize(m);
  if (lxx && (lxx->rows() != n || lxx->cols() != n)) lxx->resize(n, n);
  if (lux && (lux->rows() != m || lux->cols() != n)) lux->resize(m, n);
  if (luu && (luu->rows() != m || luu->cols() != m)) luu->resize(m, m);
}

// What every caller of user code checks once per call: the outputs that were asked for have
// the sizes of the interface (else a wrong size would read or write past a buffer later).
// Throw std::invalid_argument naming the interface, the output and both sizes, e.g.
// "Dynamics::Evaluate: f has size 1: expected 2".
void CheckDynamicsOutput(const Dynamics& dynamics, const Vector* f, const Matrix* fx,
                         const Matrix* fu);
void CheckRunningCostOutput(const RunningCost& cost, const Vector* lx, const Vector* lu,
                            const Matrix* lxx, const Matrix* lux, const Matrix* luu);

// For the message of a failed step: evaluates f, fx and fu at (x, u) and names the first
// non-finite entry, e.g. "the dynamics' Jacobian fx[0,1] = nan at x = [1, 2], u = [0]"; empty
// if all are finite (or the model throws, which its own message reports). Only failure paths
// call it: it evaluates the model once more.
std::string DescribeNonFiniteDynamics(const Dynamics& dynamics, const ConstVectorRef& x,
                                      const ConstVectorRef& u);

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_DYNAMICS_H_
