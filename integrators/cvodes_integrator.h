// One step by SUNDIALS CVODES, with forward sensitivity analysis to p = (x_k, u_k, h) and the
// running cost as a quadrature with quadrature sensitivities (see step_equations.h), so that
// x_next, A, B, F_h, c and its gradient all come from one adaptive solve on s in [0, 1].
// (cvodes_adams carries the cost as an extra state instead: see the Workspace in the .cc.)
//
//   cvodes_bdf:   variable-order BDF with Newton iteration and a dense direct linear solver
//                 on the exact Jacobian h fx.
//   cvodes_adams: variable-order Adams-Moulton with fixed-point (functional) iteration, the
//                 usual choice for non-stiff problems.
// State and quadrature are in the error test; the sensitivities, by default, are not (see
// IntegratorOptions::sensitivity_error_control). Every SUNDIALS flag goes through
// CheckSundialsFlag; a failed solve (e.g. CV_TOO_MUCH_WORK) is reported in StepResult, not thrown.
#ifndef MULTIPHASE_INTEGRATORS_CVODES_INTEGRATOR_H_
#define MULTIPHASE_INTEGRATORS_CVODES_INTEGRATOR_H_

#include <memory>

#include "integrators/integrator.h"

namespace multiphase {

class CvodesIntegrator : public Integrator {
 public:
  enum class Method { kBdf, kAdams };

  // Throws std::invalid_argument if !options.IsValid().
  CvodesIntegrator(Method method, const IntegratorOptions& options);
  ~CvodesIntegrator() override;

  std::string name() const override;
  std::unique_ptr<Integrator> Clone() const override;
  bool is_adaptive() const override { return true; }
  double relative_accuracy() const override { return options_.rtol; }
  const IntegratorOptions& options() const { return options_; }
  // Internal CVODES steps taken by the last call of Step.
  long last_internal_steps() const { return last_stats_.steps; }
  // CVODES's counters for the last call of Step (for profiling and tests).
  struct Stats {
    long steps = 0, rhs_evals = 0, sensitivity_rhs_evals = 0, linear_setups = 0, jacobian_evals = 0,
         nonlinear_iterations = 0, sensitivity_nonlinear_iterations = 0, error_test_failures = 0;
    int last_order = 0;
    double first_step = 0, last_step = 0;
  };
  const Stats& last_stats() const { return last_stats_; }

 protected:
  bool DoStep(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
              const Vector& u, double h, StepOutput output, StepResult* result) override;
  bool fills_cost_hessians() const override { return true; }

 private:
  struct Workspace;
  Workspace& WorkspaceFor(int n, int m);
  // Adds the Gauss-Legendre quadrature of the step-cost Hessian over the internal step
  // [from, to] to the workspace's sum.
  void AccumulateCostHessian(Workspace& ws, const RunningCost& running_cost, const Vector& u,
                             double h, double from, double to);

  Method method_;
  IntegratorOptions options_;
  std::unique_ptr<Workspace> workspace_;  // Created for the sizes of the first step.
  Stats last_stats_;
};

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_CVODES_INTEGRATOR_H_
