#include "integrators/integrator.h"

#include <cmath>
#include <exception>

#include "integrators/validation.h"

namespace multiphase {

bool IntegratorOptions::IsValid(std::string* error) const {
  // CVODES stops with CV_TOO_MUCH_ACC once rtol nears the unit roundoff (2.2e-16); 1e-15
  // leaves it a margin of a few roundoffs.
  if (!(rtol >= kMinRelativeTolerance && rtol < 1.0)) {
    *error = "rtol = " + FormatNumber(rtol) + ": must be in [" +
             FormatNumber(kMinRelativeTolerance) + ", 1)";
    return false;
  }
  if (!(atol > 0.0) || !std::isfinite(atol)) {
    *error = "atol = " + FormatNumber(atol) + ": must be > 0 and finite";
    return false;
  }
  if (max_internal_steps <= 0) {
    *error = "max_internal_steps = " + std::to_string(max_internal_steps) + ": must be > 0";
    return false;
  }
  return true;
}

namespace {

// Every entry of A finite: a * 0 is 0 for finite a and NaN for an infinite or NaN one, so the
// sum is 0 exactly when all are. A vectorized sum, where Eigen's allFinite() compares entry by
// entry: on an 8 x 2 rk4 step 0.4k instructions less; the smaller outputs keep allFinite(),
// cheaper than a sum for a few entries (all by sums: 8 x 2 60 less, 2 x 1 36 more).
bool AllFinite(const StepResult& r, StepOutput output) {
  if (!std::isfinite(r.cost) || !r.x_next.allFinite()) return false;
  if (output == StepOutput::kValue) return true;
  return (r.A.array() * 0.0).sum() == 0.0 && r.B.allFinite() && r.F_h.allFinite() &&
         r.cost_x.allFinite() && r.cost_u.allFinite() && std::isfinite(r.cost_h);
}

}  // namespace

bool Integrator::Step(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
                      const Vector& u, double h, StepOutput output, StepResult* result) {
  const int n = dynamics.state_size();
  const int m = dynamics.control_size();
  // Cheap tests first: the messages (strings) are built only when a check fails, since this
  // runs on every step of every rollout.
  if (x.size() != n) CheckSize("state x", x.size(), n);
  if (u.size() != m) CheckSize("control u", u.size(), m);
  if (running_cost != nullptr &&
      (running_cost->state_size() != n || running_cost->control_size() != m)) {
    CheckSize("running cost state size", running_cost->state_size(), n);
    CheckSize("running cost control size", running_cost->control_size(), m);
  }
  if (!x.allFinite()) CheckFinite("state x", x);
  if (!u.allFinite()) CheckFinite("control u", u);
  if (!(h > 0.0) || !std::isfinite(h)) CheckPositive("step length h", h);

  result->ok = true;
  result->message.clear();
  // The one place where an exception from the model (dynamics or running cost, a wrongly sized
  // output included) becomes a failed step with its message, as CVODES's callbacks already do,
  // so that a solve ends with FAILURE on every integrator (and no exception leaves a thread).
  bool ok = false;
  try {
    ok = DoStep(dynamics, running_cost, x, u, h, output, result);
  } catch (const std::exception& e) {
    result->ok = false;
    result->message = name() + ": " + e.what();
    return false;
  }
  if (!ok) {
    result->ok = false;
    if (result->message.empty()) result->message = name() + ": step failed";
    // A NaN in the model's own output at the step's start is the likely cause: name it.
    const std::string model = DescribeNonFiniteDynamics(dynamics, x, u);
    if (!model.empty()) result->message += "; " + model;
    return false;
  }
  if (!AllFinite(*result, output)) {
    result->ok = false;
    result->message = name() + ": non-finite result of a step of length " + FormatNumber(h) +
                      " from x = " + FormatVector(x) + ", u = " + FormatVector(u);
    const std::string model = DescribeNonFiniteDynamics(dynamics, x, u);
    if (!model.empty()) result->message += "; " + model;
    return false;
  }
  if (running_cost == nullptr) {  // Exactly zero, whatever an adaptive quadrature returned.
    result->cost = 0.0;
    if (output == StepOutput::kDerivatives) {
      result->cost_x.setZero(n);
      result->cost_u.setZero(m);
      result->cost_h = 0.0;
    }
  }
  if (output == StepOutput::kDerivatives) {
    if (running_cost != nullptr && !fills_cost_hessians()) {
      double l = 0.0;
      try {
        SizeRunningCostOutput(n, m, nullptr, nullptr, &result->cost_xx, &result->cost_ux,
                              &result->cost_uu);
        running_cost->Evaluate(x, u, &l, nullptr, nullptr, &result->cost_xx, &result->cost_ux,
                               &result->cost_uu);
        CheckRunningCostOutput(*running_cost, nullptr, nullptr, &result->cost_xx, &result->cost_ux,
                               &result->cost_uu);
      } catch (const std::exception& e) {
        result->ok = false;
        result->message = name() + ": " + e.what();
        return false;
      }
      result->cost_xx *= h;
      result->cost_ux *= h;
      result->cost_uu *= h;
    } else if (running_cost == nullptr) {
      result->cost_xx.setZero(n, n);
      result->cost_ux.setZero(m, n);
      result->cost_uu.setZero(m, m);
    }
  }
  return true;
}

}  // namespace multiphase
