#include "integrators/explicit_integrators.h"

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>

#include "integrators/step_equations.h"

namespace multiphase {
namespace {

namespace odeint = boost::numeric::odeint;
using EulerStepper = odeint::euler<Vector, double, Vector, double, odeint::vector_space_algebra>;
using Rk4Stepper =
    odeint::runge_kutta4<Vector, double, Vector, double, odeint::vector_space_algebra>;

// The augmented state z = [x (n) | q (1) | vec(S) (n P) | qS (P)]; the sensitivity part is
// present only when derivatives are requested.
class AugmentedSystem {
 public:
  AugmentedSystem(const StepEquations& equations, bool sensitivities)
      : eq_(equations), sensitivities_(sensitivities) {}

  int size() const {
    const int n = eq_.state_size(), p = eq_.parameter_count();
    return n + 1 + (sensitivities_ ? n * p + p : 0);
  }

  Vector Initial(const Vector& x) const {
    Vector z = Vector::Zero(size());
    const int n = eq_.state_size();
    z.head(n) = x;
    if (sensitivities_) {
      const Matrix S0 = eq_.InitialSensitivities();
      z.segment(n + 1, S0.size()) = Eigen::Map<const Vector>(S0.data(), S0.size());
    }
    return z;
  }

  void operator()(const Vector& z, Vector& dz, double /*s*/) const {
    const int n = eq_.state_size(), p = eq_.parameter_count();
    dz.resize(z.size());
    x_ = z.head(n);
    eq_.StateRhs(x_, &dx_);
    dz.head(n) = dx_;
    dz[n] = eq_.CostRhs(x_);
    if (!sensitivities_) return;
    S_ = Eigen::Map<const Matrix>(z.data() + n + 1, n, p);
    dS_.resize(n, p);
    eq_.SensitivityRhs(x_, S_, &dS_);
    eq_.CostSensitivityRhs(x_, S_, &dqS_);
    Eigen::Map<Matrix>(dz.data() + n + 1, n, p) = dS_;
    dz.tail(p) = dqS_.transpose();
  }

  void Extract(const Vector& z, StepResult* r) const {
    const int n = eq_.state_size(), m = eq_.control_size(), p = eq_.parameter_count();
    r->x_next = z.head(n);
    r->cost = z[n];
    if (!sensitivities_) return;
    const Eigen::Map<const Matrix> S(z.data() + n + 1, n, p);
    r->A = S.leftCols(n);
    r->B = S.middleCols(n, m);
    r->F_h = S.col(n + m);
    const auto qS = z.tail(p);
    r->cost_x = qS.head(n);
    r->cost_u = qS.segment(n, m);
    r->cost_h = qS[n + m];
  }

 private:
  const StepEquations& eq_;
  const bool sensitivities_;
  mutable Vector x_, dx_;
  mutable Matrix S_, dS_;
  mutable Eigen::RowVectorXd dqS_;
};

template <class Stepper>
bool OdeintStep(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
                const Vector& u, double h, StepOutput output, StepResult* result) {
  const StepEquations equations(dynamics, running_cost, u, h);
  const AugmentedSystem system(equations, output == StepOutput::kDerivatives);
  Vector z = system.Initial(x);
  Stepper stepper;
  stepper.do_step(std::cref(system), z, 0.0, 1.0);
  system.Extract(z, result);
  return true;
}

}  // namespace

std::unique_ptr<Integrator> EulerIntegrator::Clone() const {
  return std::make_unique<EulerIntegrator>();
}

bool EulerIntegrator::DoStep(const Dynamics& dynamics, const RunningCost* running_cost,
                             const Vector& x, const Vector& u, double h, StepOutput output,
                             StepResult* result) {
  return OdeintStep<EulerStepper>(dynamics, running_cost, x, u, h, output, result);
}

std::unique_ptr<Integrator> Rk4Integrator::Clone() const {
  return std::make_unique<Rk4Integrator>();
}

bool Rk4Integrator::DoStep(const Dynamics& dynamics, const RunningCost* running_cost,
                           const Vector& x, const Vector& u, double h, StepOutput output,
                           StepResult* result) {
  return OdeintStep<Rk4Stepper>(dynamics, running_cost, x, u, h, output, result);
}

}  // namespace multiphase
