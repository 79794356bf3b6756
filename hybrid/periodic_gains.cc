#include "hybrid/periodic_gains.h"

#include <cmath>
#include <stdexcept>
#include <utility>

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
  const int n_last = problem.dynamics(phases - 1).state_size();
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
    Vector f(problem.dynamics(j).state_size());
    problem.dynamics(j).Evaluate(trajectory.phases[j].x.back(), trajectory.phases[j].u.back(), &f,
                                 nullptr, nullptr);
    CheckDynamicsOutput(problem.dynamics(j), &f, nullptr, nullptr);
    return f;
  };
  CycleModel model;
  for (int j = 0; j + 1 < phases; ++j) {
    model.switch_projections.push_back(EventProjection(
        "switch " + std::to_string(j), events.switch_guard_gradients[j], flow_at_end(j)));
  }
  model.end_projection =
      EventProjection("cycle end", events.end_guard_gradient, flow_at_end(phases - 1));
  const int n0 = problem.dynamics(0).state_size();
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

CycleEvents CycleEvents::TimeBased() const {
  CycleEvents time_based;
  time_based.switch_guard_gradients.assign(switch_guard_gradients.size(), Vector());
  time_based.closure_jacobian = closure_jacobian;
  return time_based;
}

CycleEvents MakeCycleEvents(const HybridProblem& problem, const Trajectory& cycle,
                            int closing_transition) {
  problem.Validate();
  const HybridSystem& system = *problem.system;
  const int phases = problem.phase_count();
  CheckSize("cycle phases", cycle.phases.size(), phases);
  for (int j = 0; j < phases; ++j) {
    if (cycle.phases[j].x.empty()) {
      throw std::invalid_argument("cycle phase " + std::to_string(j) + " has no states");
    }
    CheckSize("cycle phase " + std::to_string(j) + " final state", cycle.phases[j].x.back().size(),
              problem.dynamics(j).state_size());
  }
  const int first_mode = problem.phases.front().mode, last_mode = problem.phases.back().mode;
  if (closing_transition < 0) {
    closing_transition = system.FindTransition(last_mode, first_mode);
  } else if (closing_transition >= system.transition_count()) {
    throw std::invalid_argument("closing_transition = " + std::to_string(closing_transition) +
                                ": expected in [0, " +
                                std::to_string(system.transition_count() - 1) + "]");
  }
  const Transition& closing = system.transitions[closing_transition];
  const std::string closing_label = "closing " + system.TransitionLabel(closing_transition);
  if (closing.from_mode != last_mode || closing.to_mode != first_mode) {
    throw std::invalid_argument(
        closing_label + " leads from " + system.ModeLabel(closing.from_mode) + " to " +
        system.ModeLabel(closing.to_mode) + ": expected from " + system.ModeLabel(last_mode) +
        " to " + system.ModeLabel(first_mode));
  }
  if (!closing.guard) {
    throw std::invalid_argument(closing_label + " has no guard: the cycle's end event needs one");
  }

  CycleEvents events;
  for (int j = 0; j + 1 < phases; ++j) {
    const Transition& tr = problem.transition(j);
    Vector gradient;
    if (tr.guard) {
      EvaluateGuard("switch " + std::to_string(j) + " " +
                        system.TransitionLabel(problem.transition_index(j)) + " guard",
                    *tr.guard, cycle.phases[j].x.back(), &gradient);
    }
    events.switch_guard_gradients.push_back(gradient);
  }
  const Vector& x_end = cycle.phases.back().x.back();
  EvaluateGuard(closing_label + " guard", *closing.guard, x_end, &events.end_guard_gradient);
  if (closing.jump) {
    Vector x_next;
    SizeJumpOutput(*closing.jump, &x_next, &events.closure_jacobian);
    closing.jump->Evaluate(x_end, &x_next, &events.closure_jacobian);
    CheckSize(closing_label + " JumpMap::Evaluate: Jacobian", events.closure_jacobian,
              closing.jump->output_size(), closing.jump->input_size());
    CheckFinite(closing_label + " jump Jacobian", events.closure_jacobian);
  }
  return events;
}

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
  if (!policy.IsValid(error)) {
    *error = "policy: " + *error;
    return false;
  }
  return true;
}

std::string PeriodicGainSummary::BriefReport() const {
  return std::string(converged ? "converged" : "not converged") + " after " +
         std::to_string(cycles) + " cycles, relative change " + FormatNumber(relative_change) +
         (message.empty() ? "" : ": " + message);
}

namespace {

// The periodic recursion on checked inputs; the gains through *gains.
PeriodicGainSummary PeriodicRecursion(const HybridProblem& problem, const Trajectory& trajectory,
                                      const Linearization& linearization, const CycleModel& model,
                                      const PeriodicGainOptions& options,
                                      std::vector<std::vector<Matrix>>* gains) {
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
    const int m = problem.dynamics(j).control_size(), n = problem.dynamics(j).state_size();
    (*gains)[j].assign(problem.phases[j].steps, Matrix::Zero(m, n));
  }

  PeriodicGainSummary summary;
  Matrix start = Matrix::Zero(problem.dynamics(0).state_size(), problem.dynamics(0).state_size());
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

}  // namespace

PeriodicGainSummary ComputePeriodicGains(const HybridProblem& problem, const Trajectory& trajectory,
                                         const Linearization& linearization,
                                         const CycleEvents& events,
                                         const PeriodicGainOptions& options, Policy* policy) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("PeriodicGainOptions: " + error);
  if (!policy) throw std::invalid_argument("ComputePeriodicGains: policy must not be null");
  const CycleModel model = MakeCycleModel(problem, trajectory, linearization, events);
  std::vector<std::vector<Matrix>> gains;
  const PeriodicGainSummary summary =
      PeriodicRecursion(problem, trajectory, linearization, model, options, &gains);
  *policy = Policy(problem, trajectory, std::move(gains), options.policy);
  return summary;
}

Matrix ClosedLoopCycleMap(const HybridProblem& problem, const Trajectory& trajectory,
                          const Linearization& linearization, const CycleEvents& events,
                          const std::vector<std::vector<Matrix>>& gains) {
  const CycleModel model = MakeCycleModel(problem, trajectory, linearization, events);
  CheckSize("gains phases", gains.size(), problem.phase_count());
  const int n0 = problem.dynamics(0).state_size();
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
