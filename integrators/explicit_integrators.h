// Fixed-step explicit integrators: one step of a Boost.Odeint stepper on the step's equations
// (step_equations.h) with ds = 1. Applying an explicit Runge-Kutta scheme to the variational
// equations gives the exact derivatives of the discrete map, so A, B and F_h are those of the
// step actually taken:
//   euler: F = x + h f, A = I + h fx, B = h fu, F_h = f, c = h l  (the paper's (17), (19)).
//   rk4:   classic fourth-order Runge-Kutta, cost by the same stages.
#ifndef MULTIPHASE_INTEGRATORS_EXPLICIT_INTEGRATORS_H_
#define MULTIPHASE_INTEGRATORS_EXPLICIT_INTEGRATORS_H_

#include "integrators/integrator.h"

namespace multiphase {

class EulerIntegrator : public Integrator {
 public:
  std::string name() const override { return "euler"; }
  std::unique_ptr<Integrator> Clone() const override;

 protected:
  bool DoStep(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
              const Vector& u, double h, StepOutput output, StepResult* result) override;
};

class Rk4Integrator : public Integrator {
 public:
  std::string name() const override { return "rk4"; }
  std::unique_ptr<Integrator> Clone() const override;

 protected:
  bool DoStep(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
              const Vector& u, double h, StepOutput output, StepResult* result) override;
};

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_EXPLICIT_INTEGRATORS_H_
