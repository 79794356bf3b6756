// Fixed-step explicit integrators with the exact derivatives of the discrete map, in closed form
// (differentiating the scheme's stages is the same as applying the scheme to the variational
// equations of step_equations.h, which an earlier version did through Boost.Odeint; the tests
// compare the two to 1e-14):
//   euler: F = x + h f, A = I + h fx, B = h fu, F_h = f, c = h l  (the paper's (17), (19)).
//   rk4:   classic fourth-order Runge-Kutta, the cost by the same stages; stage i has
//          k_i = h f(x_i) and dk_i/d(x, u, h) = h fx(x_i) S_i + [0 | h fu(x_i) | f(x_i)], with
//          S_i = dx_i/d(x, u, h), so A, B and F_h come in one pass over the four stages;
//          fx S_i from the model's tangents along S_i when it gives them (EvaluateTangents).
// The state and cost arithmetic is that of Odeint's steppers operation for operation, so rollouts
// are unchanged to the bit. Each object keeps its scratch (no allocation after the first step
// of a size); use one object per thread (Clone()).
#ifndef MULTIPHASE_INTEGRATORS_EXPLICIT_INTEGRATORS_H_
#define MULTIPHASE_INTEGRATORS_EXPLICIT_INTEGRATORS_H_

#include "integrators/integrator.h"

namespace multiphase {

class EulerIntegrator : public Integrator {
 public:
  // Reads substeps (the tolerances are not its); throws std::invalid_argument if invalid.
  explicit EulerIntegrator(const IntegratorOptions& options = {});
  std::string name() const override { return "euler"; }
  std::unique_ptr<Integrator> Clone() const override;

 protected:
  bool DoStep(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
              const Vector& u, double h, StepOutput output, StepResult* result) override;
  bool fills_cost_hessians() const override { return true; }

 private:
  Vector f_, lx_, lu_;
  Matrix fx_, fu_;
};

class Rk4Integrator : public Integrator {
 public:
  // As EulerIntegrator's.
  explicit Rk4Integrator(const IntegratorOptions& options = {});
  std::string name() const override { return "rk4"; }
  std::unique_ptr<Integrator> Clone() const override;

 protected:
  bool DoStep(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
              const Vector& u, double h, StepOutput output, StepResult* result) override;
  bool fills_cost_hessians() const override { return true; }

 private:
  struct DynamicBuffers;  // the derivative pass's buffers for sizes without a fixed-size path
  std::shared_ptr<DynamicBuffers> dynamic_buffers_;
  Vector stage_x_, k_, f_, lx_, lu_;
  Vector stage_k_[3];  // k_1..k_3 of a value step, for its stiffness estimate
  Matrix fx_, fu_, lxx_, lux_, luu_;
};

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_EXPLICIT_INTEGRATORS_H_
