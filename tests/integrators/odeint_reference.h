// The explicit integrators as they were before their closed forms: one Boost.Odeint step of the
// augmented system (state, cost quadrature and their forward sensitivities, step_equations.h).
// Kept only as the reference the closed forms are tested against.
#ifndef MULTIPHASE_TESTS_INTEGRATORS_ODEINT_REFERENCE_H_
#define MULTIPHASE_TESTS_INTEGRATORS_ODEINT_REFERENCE_H_

#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>
#include <functional>

#include "integrators/integrator.h"
#include "integrators/step_equations.h"

namespace multiphase {
namespace testing {

// z = [x (n) | q (1) | vec(S) (n P) | qS (P)]; the sensitivity part only with derivatives.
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
    const auto x = z.head(n);
    eq_.StateRhs(x, dz.head(n));
    dz[n] = eq_.CostRhs(x);
    if (!sensitivities_) return;
    S_ = Eigen::Map<const Matrix>(z.data() + n + 1, n, p);
    dS_.resize(n, p);
    eq_.SensitivityRhs(x, S_, &dS_);
    eq_.CostSensitivityRhs(x, S_, &dqS_);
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
  mutable Matrix S_, dS_;
  mutable Eigen::RowVectorXd dqS_;
};

// One step by the named Odeint stepper ("euler" or "rk4"); no cost Hessians.
inline void OdeintReferenceStep(const std::string& stepper, const Dynamics& dynamics,
                                const RunningCost* running_cost, const Vector& x, const Vector& u,
                                double h, StepOutput output, StepResult* result) {
  namespace odeint = boost::numeric::odeint;
  const StepEquations equations(dynamics, running_cost, u, h);
  const AugmentedSystem system(equations, output == StepOutput::kDerivatives);
  Vector z = system.Initial(x);
  if (stepper == "euler") {
    odeint::euler<Vector, double, Vector, double, odeint::vector_space_algebra>().do_step(
        std::cref(system), z, 0.0, 1.0);
  } else {
    odeint::runge_kutta4<Vector, double, Vector, double, odeint::vector_space_algebra>().do_step(
        std::cref(system), z, 0.0, 1.0);
  }
  system.Extract(z, result);
}

}  // namespace testing
}  // namespace multiphase

#endif  // MULTIPHASE_TESTS_INTEGRATORS_ODEINT_REFERENCE_H_
