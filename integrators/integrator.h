// One step of a phase: x_{k+1} = F(x_k, u_k, h) with u_k held over the step, its running cost
// c_k = integral over the step of l(x(t), u_k) dt, and their first derivatives.
//
// Every integrator computes the step on s in [0, 1] with dx/ds = h f(x, u), so that the initial
// state x_k, the control u_k and the step length h are all parameters p = (x_k, u_k, h) of one
// flow; A = dF/dx, B = dF/du, F_h = dF/dh and the cost gradient are its sensitivities.
#ifndef MULTIPHASE_INTEGRATORS_INTEGRATOR_H_
#define MULTIPHASE_INTEGRATORS_INTEGRATOR_H_

#include <memory>
#include <string>

#include "integrators/dynamics.h"

namespace multiphase {

enum class StepOutput {
  kValue,        // x_next and cost only (rollouts, line searches).
  kDerivatives,  // Also A, B, F_h, the cost gradient and the cost Hessian approximation.
};

struct StepResult {
  Vector x_next;      // F(x, u, h).
  double cost = 0.0;  // c = integral of l over the step (0 without a running cost).

  // Filled for StepOutput::kDerivatives.
  Matrix A;             // dF/dx (n x n).
  Matrix B;             // dF/du (n x m).
  Vector F_h;           // dF/dh (n).
  Vector cost_x;        // dc/dx (n).
  Vector cost_u;        // dc/du (m).
  double cost_h = 0.0;  // dc/dh.
  // Hessian blocks of c for the backward pass: h times the Hessian of l at (x_k, u_k) (exact
  // for Euler; for exact flows a Gauss-Newton-like approximation that only affects the speed
  // of convergence, not the converged answer, which the exact gradients decide). The Radau
  // IIA integrators give the Gauss-Newton form through their stages instead
  // (implicit_integrators.h), exact for linear dynamics and a quadratic cost.
  Matrix cost_xx, cost_ux, cost_uu;

  // Numerical failure (e.g. CV_TOO_MUCH_WORK, a non-finite state): ok = false and a message.
  bool ok = true;
  std::string message;
};

// The smallest rtol IntegratorOptions accepts: CVODES cannot meet tolerances near the unit
// roundoff (it fails with CV_TOO_MUCH_ACC).
constexpr double kMinRelativeTolerance = 1e-15;

// Settings of the adaptive (CVODES) integrators; the fixed-step ones ignore them.
struct IntegratorOptions {
  // Relative and absolute tolerances on the state, the running-cost quadrature and (estimated
  // from these) the sensitivities. rtol in [kMinRelativeTolerance, 1); atol > 0 and finite.
  double rtol = 1e-8;
  double atol = 1e-10;
  // Largest number of internal steps CVODES may take within one step; must be > 0.
  long max_internal_steps = 20000;
  // Whether the sensitivities (and the cost's) take part in CVODES's error test, with
  // tolerances estimated from the state's. Off by default: the sensitivities then follow the
  // step sizes the state needs, which on the test models keeps them within a few tolerances
  // of the exact derivatives (tests/integrators) at a third of the internal steps.
  bool sensitivity_error_control = false;

  bool IsValid(std::string* error) const;
};

class Integrator {
 public:
  virtual ~Integrator() = default;

  // The name the factory knows it by ("euler", "rk4", "implicit_euler", "radau5", "cvodes_bdf",
  // "cvodes_adams").
  virtual std::string name() const = 0;
  // An independent copy (own solver memory), for running steps on another thread.
  virtual std::unique_ptr<Integrator> Clone() const = 0;
  // Whether a step is computed to a tolerance (error-controlled internal steps) rather than as
  // one fixed discrete map whose derivatives are exact. Callers decide by this, never by name.
  virtual bool is_adaptive() const { return false; }
  // The relative accuracy of one step's value: the relative tolerance of an adaptive
  // integrator, 0 for a fixed-step one (its step is the exact map being optimized). The
  // optimizers take J and its gradients as known no better than this.
  virtual double relative_accuracy() const { return 0.0; }

  // Advances one step. running_cost may be null (then c = 0). Throws std::invalid_argument on
  // sizes that do not match the dynamics, h <= 0, or NaN/Inf in x, u or h. Returns
  // result->ok; a numerical failure is not an exception: it is reported in result->message.
  // So is an exception thrown by the dynamics or the running cost, and an output of theirs
  // with the wrong size (see CheckDynamicsOutput): the step fails with that message, on every
  // integrator.
  bool Step(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
            const Vector& u, double h, StepOutput output, StepResult* result);

 protected:
  // Fills x_next and cost, and for kDerivatives A, B, F_h, cost_x, cost_u, cost_h. Inputs
  // are validated. Returns false with result->message on a numerical failure.
  virtual bool DoStep(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
                      const Vector& u, double h, StepOutput output, StepResult* result) = 0;
  // Whether DoStep also fills cost_xx, cost_ux and cost_uu for kDerivatives (h times the
  // Hessian of l at (x_k, u_k), or its own model of them), sparing Step a second evaluation of
  // the running cost.
  virtual bool fills_cost_hessians() const { return false; }
};

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_INTEGRATOR_H_
