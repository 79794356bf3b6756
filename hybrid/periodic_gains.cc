#include "hybrid/periodic_gains.h"

#include <cmath>
#include <stdexcept>

#include "hybrid/box_qp.h"
#include "hybrid/switch_step.h"
#include "integrators/validation.h"

namespace multiphase {
namespace {

// The projection P = I - f g' / (g' f) of an event with guard gradient g and flow f; the
// identity for an empty g (a switch at its time).
Matrix EventProjection(const std::string& what, const Vector& guard_gradient, const Vector& flow) {
  const int n = static_cast<int>(flow.size());
  if (guard_gradient.size() == 0) return Matrix::Identity(n, n);
  CheckSize(what + " guard gradient", guard_gradient.size(), n);
  CheckFinite(what + " guard gradient", guard_gradient);
  const double transversality = guard_gradient.dot(flow);
  if (!(std::abs(transversality) > 1e-12 * guard_gradient.norm() * flow.norm())) {
    throw std::invalid_argument(
        what + ": the guard is tangent to the flow (g_x' f = " + FormatNumber(transversality) +
        "); the event time is not a function of the state");
  }
  return Matrix::Identity(n, n) - flow * guard_gradient.transpose() / transversality;
}

// The events' projections and the closure, from checked inputs.
struct CycleModel {
  std::vector<Matrix> switch_projections;
  Matrix end_projection;
  Matrix closure;  // n_0 x n_last
};

CycleModel MakeCycleModel(const HybridProblem& problem, const Trajectory& trajectory,
                          const Linearization& linearization, const CycleEvents& events) {
  problem.Validate();
  const int phases = problem.phase_count();
  CheckSize("trajectory phases", trajectory.phases.size(), phases);
  CheckSize("linearization phases", linearization.steps.size(), phases);
  CheckSize("linearization jump Jacobians", linearization.jump_jacobians.size(), phases - 1);
  CheckSize("linearization via-point Hessians", linearization.via_hessians.size(), phases - 1);
  const int n_last = problem.phases.back().dynamics->state_size();
  CheckSize("linearization terminal Hessian rows", linearization.terminal_hessian.rows(), n_last);
  CheckSize("switch guard gradients", events.switch_guard_gradients.size(), phases - 1);
  for (int j = 0; j < phases; ++j) {
    const std::string phase = "phase " + std::to_string(j);
    CheckSize(phase + " trajectory controls", trajectory.phases[j].u.size(),
              problem.phases[j].steps);
    CheckSize(phase + " trajectory states", trajectory.phases[j].x.size(),
              problem.phases[j].steps + 1);
    CheckSize(phase + " linearization steps", linearization.steps[j].size(),
              problem.phases[j].steps);
  }
  auto flow_at_end = [&](int j) {
    Vector f(problem.phases[j].dynamics->state_size());
    problem.phases[j].dynamics->Evaluate(trajectory.phases[j].x.back(),
                                         trajectory.phases[j].u.back(), &f, nullptr, nullptr);
    CheckDynamicsOutput(*problem.phases[j].dynamics, &f, nullptr, nullptr);
    return f;
  };
  CycleModel model;
  for (int j = 0; j + 1 < phases; ++j) {
    model.switch_projections.push_back(EventProjection(
        "switch " + std::to_string(j), events.switch_guard_gradients[j], flow_at_end(j)));
  }
  model.end_projection =
      EventProjection("cycle end", events.end_guard_gradient, flow_at_end(phases - 1));
  const int n0 = problem.phases.front().dynamics->state_size();
  if (events.closure_jacobian.size() == 0) {
    CheckSize("closure: the first phase's state size against the last's", n0, n_last);
    model.closure = Matrix::Identity(n0, n_last);
  } else {
    CheckSize("closure Jacobian rows", events.closure_jacobian.rows(), n0);
    CheckSize("closure Jacobian columns", events.closure_jacobian.cols(), n_last);
    CheckFinite("closure Jacobian", events.closure_jacobian);
    model.closure = events.closure_jacobian;
  }
  return model;
}

// Whether control i is at one of its bounds (an empty bound vector: none on that side).
bool AtBound(const Phase& phase, const Vector& u, int i, double tolerance) {
  auto near = [&](const Vector& bound) {
    return bound.size() > 0 && std::isfinite(bound[i]) &&
           std::abs(u[i] - bound[i]) <= tolerance * std::max(1.0, std::abs(bound[i]));
  };
  return near(phase.control_lower) || near(phase.control_upper);
}

}  // namespace

bool PeriodicGainOptions::IsValid(std::string* error) const {
  if (max_cycles < 1) {
    *error = "max_cycles = " + std::to_string(max_cycles) + ": must be >= 1";
    return false;
  }
  if (!(tolerance > 0) || !std::isfinite(tolerance)) {
    *error = "tolerance = " + FormatNumber(tolerance) + ": must be > 0 and finite";
    return false;
  }
  if (!(bound_tolerance >= 0) || !std::isfinite(bound_tolerance)) {
    *error = "bound_tolerance = " + FormatNumber(bound_tolerance) + ": must be >= 0 and finite";
    return false;
  }
  return true;
}

std::string PeriodicGainSummary::BriefReport() const {
  return std::string(converged ? "converged" : "not converged") + " after " +
         std::to_string(cycles) + " cycles, relative change " + FormatNumber(relative_change) +
         (message.empty() ? "" : ": " + message);
}

PeriodicGainSummary ComputePeriodicGains(const HybridProblem& problem, const Trajectory& trajectory,
                                         const Linearization& linearization,
                                         const CycleEvents& events,
                                         const PeriodicGainOptions& options,
                                         std::vector<std::vector<Matrix>>* gains) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("PeriodicGainOptions: " + error);
  if (!gains) throw std::invalid_argument("ComputePeriodicGains: gains must not be null");
  const CycleModel model = MakeCycleModel(problem, trajectory, linearization, events);
  const int phases = problem.phase_count();

  // Which controls are free at each step (fixed: the nominal trajectory does not move).
  std::vector<std::vector<FreeSet>> free_controls(phases);
  for (int j = 0; j < phases; ++j) {
    const Phase& phase = problem.phases[j];
    for (const Vector& u : trajectory.phases[j].u) {
      FreeSet free(u.size());
      for (int i = 0; i < u.size(); ++i) free[i] = !AtBound(phase, u, i, options.bound_tolerance);
      free_controls[j].push_back(free);
    }
  }

  gains->assign(phases, {});
  for (int j = 0; j < phases; ++j) {
    const int m = problem.phases[j].dynamics->control_size(),
              n = problem.phases[j].dynamics->state_size();
    (*gains)[j].assign(problem.phases[j].steps, Matrix::Zero(m, n));
  }

  PeriodicGainSummary summary;
  Matrix start = Matrix::Zero(problem.phases.front().dynamics->state_size(),
                              problem.phases.front().dynamics->state_size());
  Matrix S_minus, scratch;
  FreeSetFactor Quu_free;
  for (summary.cycles = 1; summary.cycles <= options.max_cycles; ++summary.cycles) {
    // The cycle's end: this cycle's terminal cost and the next cycle's cost-to-go, both at the
    // end event.
    Matrix S =
        model.end_projection.transpose() *
        (linearization.terminal_hessian + model.closure.transpose() * start * model.closure) *
        model.end_projection;
    for (int j = phases - 1; j >= 0; --j) {
      const std::vector<StepResult>& steps = linearization.steps[j];
      for (int k = problem.phases[j].steps - 1; k >= 0; --k) {
        const StepResult& s = steps[k];
        const Matrix SA = S * s.A;
        const Matrix Qxx = s.cost_xx + s.A.transpose() * SA;
        const Matrix Qux = s.cost_ux + s.B.transpose() * SA;
        const Matrix Quu = s.cost_uu + s.B.transpose() * S * s.B;
        const FreeSet& free = free_controls[j][k];
        Matrix& L = (*gains)[j][k];
        L.setZero();
        if (free.any()) {
          if (!Quu_free.Compute(Quu, free)) {
            summary.message = "Quu is not positive definite at step " + std::to_string(k) +
                              " of phase " + std::to_string(j) + " in cycle " +
                              std::to_string(summary.cycles);
            summary.start_hessian = start;
            return summary;
          }
          // L = -Quu_ff^-1 Qux_f on the free rows, zero on the clamped ones (solved with -Qux,
          // which negates exactly and keeps the clamped rows +0).
          Quu_free.Solve(-Qux, &L);
        }
        // S = Qxx + L' Qux (the optimal L makes L' Quu L + L' Qux + Qux' L = L' Qux).
        S = Qxx + L.transpose() * Qux;
        S = 0.5 * (S + S.transpose());
      }
      if (j > 0) {  // through the switch, then its event's projection
        SwitchCostToGoHessian(linearization, j - 1, S, &S_minus, &scratch);
        const Matrix& P = model.switch_projections[j - 1];
        S = P.transpose() * S_minus * P;
      }
    }
    const double norm = S.norm();
    summary.relative_change = (S - start).norm() / std::max(norm, 1e-300);
    start = S;
    if (!std::isfinite(norm)) {
      summary.message =
          "the cost-to-go became non-finite in cycle " + std::to_string(summary.cycles);
      break;
    }
    if (summary.relative_change < options.tolerance) {
      summary.converged = true;
      break;
    }
  }
  summary.cycles = std::min(summary.cycles, options.max_cycles);
  summary.start_hessian = start;
  if (!summary.converged && summary.message.empty()) {
    summary.message = "the cost-to-go did not settle: the repeated cycle may not be stabilizable";
  }
  return summary;
}

Matrix ClosedLoopCycleMap(const HybridProblem& problem, const Trajectory& trajectory,
                          const Linearization& linearization, const CycleEvents& events,
                          const std::vector<std::vector<Matrix>>& gains) {
  const CycleModel model = MakeCycleModel(problem, trajectory, linearization, events);
  CheckSize("gains phases", gains.size(), problem.phase_count());
  const int n0 = problem.phases.front().dynamics->state_size();
  Matrix M = Matrix::Identity(n0, n0), switch_map;
  for (int j = 0; j < problem.phase_count(); ++j) {
    if (j > 0) {  // Gamma P: the event's projection, then the switch
      SwitchTangent(linearization, j - 1, model.switch_projections[j - 1], &switch_map);
      M = switch_map * M;
    }
    CheckSize("phase " + std::to_string(j) + " gains", gains[j].size(), problem.phases[j].steps);
    for (int k = 0; k < problem.phases[j].steps; ++k) {
      const StepResult& s = linearization.steps[j][k];
      CheckSize("gain rows", gains[j][k].rows(), s.B.cols());
      CheckSize("gain columns", gains[j][k].cols(), s.A.cols());
      M = (s.A + s.B * gains[j][k]) * M;
    }
  }
  return model.closure * model.end_projection * M;
}

}  // namespace multiphase
