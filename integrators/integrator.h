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
#include <vector>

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
  // Hessian blocks of c in (x_k, u_k) for the backward pass, the Gauss-Newton form of the step
  // actually taken: the integral over the step of D' H D, H the Hessian blocks of l along the
  // step and D = d(x(t), u)/d(x_k, u_k) (euler: h H(x_k, u_k); rk4: h sum_i b_i D_i' H_i D_i
  // over its stages, as radau5 and implicit_euler; cvodes: a Gauss quadrature on its dense output).
  // It leaves out l's gradient times the state's second derivatives, so it is exact for linear
  // dynamics with a quadratic l; elsewhere it affects the speed of convergence, not the converged
  // answer, which the exact gradients decide.
  Matrix cost_xx, cost_ux, cost_uu;

  // Numerical failure (e.g. CV_TOO_MUCH_WORK, a non-finite state): ok = false and a message.
  bool ok = true;
  std::string message;
};

// The smallest rtol IntegratorOptions accepts: CVODES cannot meet tolerances near the unit
// roundoff (it fails with CV_TOO_MUCH_ACC).
constexpr double kMinRelativeTolerance = 1e-15;

// Settings of the integrators: the tolerances are the adaptive (CVODES) ones', which the
// fixed-step ones ignore; substeps is the fixed-step ones'.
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
  // of the exact derivatives (tests/integrators) at a third of the internal steps. Turn it on
  // where the state can be at rest while its sensitivities are not (x = 0 under u = 0): the
  // state then needs no internal steps, and the sensitivities of a few giant ones are off by
  // far more than the tolerance.
  bool sensitivity_error_control = false;
  // Fixed-step integrators: each step of length h is taken as `substeps` equal sub-steps of
  // h / substeps, with the exact derivatives of the composed map (A, B, F_h, the cost, its
  // gradient and its Hessian model). What acados calls sim_method_num_steps: the cure for an
  // explicit step past its stability bound. Must be >= 1; adaptive integrators choose their
  // own internal steps and accept only 1.
  int substeps = 1;
  // Fixed-step integrators: the ratio r of consecutive sub-steps' lengths, >= 1 (1: equal
  // sub-steps). With r > 1, sub-step j of k has length h r^j (r - 1) / (r^k - 1): the first
  // are short. Meant for the implicit (L-stable) integrators on stiff problems: each control
  // jump at a step's start excites the fast modes, whose transient lasts about 1 / |lambda|;
  // growing sub-steps resolve it with about log_r(h |lambda|) of them where equal ones need
  // about h |lambda|. Explicit integrators gain nothing (every sub-step is bound by stability).
  // r^k must be finite; adaptive integrators accept only 1.
  double substep_growth = 1.0;

  bool IsValid(std::string* error) const;
};

class Integrator {
 public:
  // The sub-step settings (IntegratorOptions::substeps, substep_growth); throws
  // std::invalid_argument if they are invalid.
  explicit Integrator(int substeps = 1, double substep_growth = 1.0);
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
  // Sub-steps per step and their growth (IntegratorOptions::substeps, substep_growth).
  int substeps() const { return substeps_; }
  double substep_growth() const { return substep_growth_; }

  // Advances one step. running_cost may be null (then c = 0). Throws std::invalid_argument on
  // sizes that do not match the dynamics, h <= 0, or NaN/Inf in x, u or h. Returns
  // result->ok; a numerical failure is not an exception: it is reported in result->message.
  // So is an exception thrown by the dynamics or the running cost, and an output of theirs
  // with the wrong size (see CheckDynamicsOutput): the step fails with that message, on every
  // integrator.
  bool Step(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
            const Vector& u, double h, StepOutput output, StepResult* result);

 protected:
  // IntegratorOptions with this integrator's sub-step settings (for Clone()).
  IntegratorOptions SubstepOptions() const;
  // Fills x_next and cost, and for kDerivatives A, B, F_h, cost_x, cost_u, cost_h. Inputs
  // are validated. Returns false with result->message on a numerical failure.
  virtual bool DoStep(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
                      const Vector& u, double h, StepOutput output, StepResult* result) = 0;
  // Whether DoStep also fills cost_xx, cost_ux and cost_uu for kDerivatives (the built-in
  // integrators do, with the exact model above). Otherwise Step sets them to h times the
  // Hessian of l at (x_k, u_k), exact only for Euler.
  virtual bool fills_cost_hessians() const { return false; }

 private:
  // One (sub-)step: DoStep with its exceptions turned into a failed step, the finiteness check,
  // the cost terms without a running cost, and the Hessian blocks DoStep does not fill.
  bool StepOnce(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
                const Vector& u, double h, StepOutput output, StepResult* result);
  // substeps_ > 1 sub-steps of h substep_fractions_[j] composed, with the chain rule for the
  // derivatives.
  bool StepComposed(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
                    const Vector& u, double h, StepOutput output, StepResult* result);

  int substeps_;
  double substep_growth_;
  std::vector<double> substep_fractions_;  // sub-step lengths over h, summing to 1
  // StepComposed's buffers (one integrator per thread: Clone).
  StepResult sub_step_;
  Vector sub_x_, cost_gradient_;
  Matrix sensitivity_, next_sensitivity_, chain_, chain_hessian_, cost_hessian_;
};

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_INTEGRATOR_H_
