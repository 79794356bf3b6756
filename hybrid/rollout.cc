#include "hybrid/rollout.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>

#include "hybrid/switch_step.h"
#include "integrators/validation.h"

namespace multiphase {

namespace {

// The fast pass of CheckLinearization: no strings, no allocation (it runs every iteration).
// With first_derivatives_checked (Linearize: Integrator::Step has checked each step's A, B,
// F_h and cost gradient), only the steps' cost Hessians are left to look at.
bool AllFinite(const Linearization& lin, bool first_derivatives_checked) {
  for (const auto& phase : lin.steps) {
    for (const StepResult& r : phase) {
      if (!first_derivatives_checked &&
          (!r.A.allFinite() || !r.B.allFinite() || !r.F_h.allFinite() || !r.cost_x.allFinite() ||
           !r.cost_u.allFinite() || !std::isfinite(r.cost_h))) {
        return false;
      }
      if (!r.cost_xx.allFinite() || !r.cost_ux.allFinite() || !r.cost_uu.allFinite()) return false;
    }
  }
  for (size_t j = 0; j < lin.jump_jacobians.size(); ++j) {
    if (!lin.jump_jacobians[j].allFinite() || !lin.via_gradients[j].allFinite() ||
        !lin.via_hessians[j].allFinite()) {
      return false;
    }
  }
  return lin.terminal_gradient.allFinite() && lin.terminal_hessian.allFinite();
}

}  // namespace

bool CheckLinearization(const HybridProblem& problem, const Linearization& lin,
                        std::string* error) {
  if (AllFinite(lin, /*first_derivatives_checked=*/false)) return true;
  // Names the first non-finite entry of a term, e.g. "phase 1 step 3: cost_xx[0,1] = nan".
  auto finite = [error](const std::string& what, const Matrix& value) {
    for (Eigen::Index c = 0; c < value.cols(); ++c) {
      for (Eigen::Index r = 0; r < value.rows(); ++r) {
        if (!std::isfinite(value(r, c))) {
          *error = what + "[" + std::to_string(r) +
                   (value.cols() > 1 ? "," + std::to_string(c) : std::string()) +
                   "] = " + FormatNumber(value(r, c)) + ": derivatives must be finite";
          return false;
        }
      }
    }
    return true;
  };
  for (int j = 0; j < problem.phase_count(); ++j) {
    for (int k = 0; k < problem.phases[j].steps; ++k) {
      const StepResult& r = lin.steps[j][k];
      const std::string at = "phase " + std::to_string(j) + " step " + std::to_string(k) + ": ";
      if (!finite(at + "A", r.A) || !finite(at + "B", r.B) || !finite(at + "F_h", r.F_h) ||
          !finite(at + "cost_x", r.cost_x) || !finite(at + "cost_u", r.cost_u) ||
          !finite(at + "cost_h", Matrix::Constant(1, 1, r.cost_h)) ||
          !finite(at + "cost_xx", r.cost_xx) || !finite(at + "cost_ux", r.cost_ux) ||
          !finite(at + "cost_uu", r.cost_uu)) {
        return false;
      }
    }
  }
  for (int j = 0; j + 1 < problem.phase_count(); ++j) {
    const std::string at = "switch " + std::to_string(j) + ": ";
    if (!finite(at + "jump Jacobian", lin.jump_jacobians[j]) ||
        !finite(at + "via cost gradient", lin.via_gradients[j]) ||
        !finite(at + "via cost Hessian", lin.via_hessians[j])) {
      return false;
    }
  }
  return finite("terminal cost gradient", lin.terminal_gradient) &&
         finite("terminal cost Hessian", lin.terminal_hessian);
}

Controls Trajectory::controls() const {
  Controls u(phases.size());
  for (size_t j = 0; j < phases.size(); ++j) u[j] = phases[j].u;
  return u;
}

namespace {

// The smallest expected one-thread linearization time for which the pool is used: five times
// the serial work at which a second thread's saving merely pays for the wake-up and the join of
// the worker, because on a shared machine the second core is often busy
// (bench/linearize_bench.cc; the measurements: docs/performance.md).
constexpr double kDefaultMinParallelSeconds = 200e-6;

using Clock = std::chrono::steady_clock;

// u clamped into the phase's bounds, in place (as ClampToBounds).
void ClampInPlace(const Phase& phase, Vector* u) {
  if (phase.control_lower.size()) *u = u->cwiseMax(phase.control_lower);
  if (phase.control_upper.size()) *u = u->cwiseMin(phase.control_upper);
}

}  // namespace

TrajectoryEvaluator::TrajectoryEvaluator(const Integrator& integrator, int num_threads)
    : pool_([num_threads] {
        if (num_threads < 1) {
          throw std::invalid_argument("num_threads = " + std::to_string(num_threads) +
                                      ": must be >= 1");
        }
        return num_threads;
      }()),
      min_parallel_seconds_(kDefaultMinParallelSeconds),
      errors_(num_threads),
      exceptions_(num_threads) {
  for (int i = 0; i < num_threads; ++i) integrators_.push_back(integrator.Clone());
}

// The rollout under control(j, k, x, &u), which writes the step's control into u (sized).
template <class ControlFunction>
bool TrajectoryEvaluator::RolloutImpl(const HybridProblem& problem, const ControlFunction& control,
                                      Trajectory* trajectory, std::string* error) {
  Integrator& integrator = *integrators_.front();
  const int phases = problem.phase_count();
  trajectory->phases.resize(phases);
  CostBreakdown& cost = trajectory->cost;
  // Reset in place (keeps the vectors' storage).
  cost.running = cost.via = cost.terminal = cost.time = 0.0;
  cost.phase_running.assign(phases, 0.0);
  cost.switch_via.assign(phases - 1, 0.0);
  Vector& x = x_;
  x = problem.initial_state;
  StepResult& step = step_;
  for (int j = 0; j < phases; ++j) {
    const Phase& phase = problem.phases[j];
    PhaseTrajectory& pt = trajectory->phases[j];
    const double h = phase.step_length();
    pt.x.resize(phase.steps + 1);
    pt.u.resize(phase.steps);
    pt.step_cost.resize(phase.steps);
    pt.x[0] = x;
    pt.duration = phase.duration;
    for (int k = 0; k < phase.steps; ++k) {
      control(j, k, pt.x[k], &pt.u[k]);
      ClampInPlace(phase, &pt.u[k]);
      if (!pt.u[k].allFinite()) {
        *error = "phase " + std::to_string(j) + " step " + std::to_string(k) +
                 ": non-finite control " + FormatVector(pt.u[k]);
        return false;
      }
      if (!integrator.Step(problem.dynamics(j), phase.running_cost.get(), pt.x[k], pt.u[k], h,
                           StepOutput::kValue, &step)) {
        *error = "phase " + std::to_string(j) + " step " + std::to_string(k) + ": " + step.message;
        return false;
      }
      pt.x[k + 1] = step.x_next;
      pt.step_cost[k] = step.cost;
      cost.phase_running[j] += step.cost;
    }
    cost.running += cost.phase_running[j];
    cost.time += phase.time_cost_weight * phase.duration;
    if (j + 1 < phases) {
      if (!StepThroughSwitch(problem, j, pt.x.back(), &x, &cost.switch_via[j], nullptr, nullptr,
                             nullptr, error)) {
        return false;
      }
      cost.via += cost.switch_via[j];
    }
  }
  if (problem.terminal_cost &&
      !EvaluatePointCost(*problem.terminal_cost, -1, trajectory->final_state(), &cost.terminal,
                         nullptr, nullptr, error)) {
    return false;
  }
  if (!std::isfinite(cost.total())) {
    *error = "non-finite cost " + FormatNumber(cost.total());
    return false;
  }
  return true;
}

bool TrajectoryEvaluator::Rollout(const HybridProblem& problem, const ControlLaw& law,
                                  Trajectory* trajectory, std::string* error) {
  return RolloutImpl(
      problem, [&law](int j, int k, const Vector& x, Vector* u) { *u = law(j, k, x); }, trajectory,
      error);
}

bool TrajectoryEvaluator::Rollout(const HybridProblem& problem, const Policy& policy,
                                  Trajectory* trajectory, std::string* error) {
  CheckSize("policy phases", policy.phase_count(), problem.phase_count());
  for (int j = 0; j < problem.phase_count(); ++j) {
    CheckSize("policy phase " + std::to_string(j) + " steps", policy.steps(j),
              problem.phases[j].steps);
  }
  return RolloutImpl(
      problem,
      [&policy](int j, int k, const Vector& x, Vector* u) { *u = policy.ControlAtStep(j, k, x); },
      trajectory, error);
}

bool TrajectoryEvaluator::Rollout(const HybridProblem& problem, const Controls& controls,
                                  Trajectory* trajectory, std::string* error) {
  CheckControls(problem, controls);
  return RolloutUnchecked(problem, controls, trajectory, error);
}

bool TrajectoryEvaluator::RolloutUnchecked(const HybridProblem& problem, const Controls& controls,
                                           Trajectory* trajectory, std::string* error) {
  return RolloutImpl(
      problem, [&controls](int j, int k, const Vector&, Vector* u) { *u = controls[j][k]; },
      trajectory, error);
}

bool TrajectoryEvaluator::RolloutFeedback(const HybridProblem& problem, const Trajectory& reference,
                                          const std::vector<std::vector<Vector>>& feedforward,
                                          const std::vector<std::vector<Matrix>>& gains,
                                          double alpha, Trajectory* trajectory,
                                          std::string* error) {
  // The same arithmetic as u_ref + alpha l + L (x - x_ref) written as one expression.
  return RolloutImpl(
      problem,
      [&](int j, int k, const Vector& x, Vector* u) {
        const PhaseTrajectory& ref = reference.phases[j];
        dx_ = x - ref.x[k];
        feedback_.noalias() = gains[j][k] * dx_;
        *u = ref.u[k] + alpha * feedforward[j][k] + feedback_;
      },
      trajectory, error);
}

bool TrajectoryEvaluator::Linearize(const HybridProblem& problem, const Trajectory& trajectory,
                                    Linearization* lin, std::string* error) {
  const int phases = problem.phase_count();
  lin->steps.resize(phases);
  phase_begin_.resize(phases + 1);
  phase_begin_[0] = 0;
  for (int j = 0; j < phases; ++j) {
    lin->steps[j].resize(problem.phases[j].steps);
    phase_begin_[j + 1] = phase_begin_[j] + problem.phases[j].steps;
  }
  const int total = phase_begin_[phases];
  // Each thread gets a contiguous share of equal size of the flattened steps.
  int threads = std::min(num_threads(), std::max(1, total));
  // The first linearization runs on one thread and measures the serial wall time per step.
  // Only when that work is above min_parallel_seconds is the pool tried (its worker thread is
  // started then: below, the process stays single-threaded, and glibc's malloc with it), and
  // the threads are then used when they were measured faster by 10%. Measured rather than
  // assumed: on a virtual machine two threads can be slower than one at every size, on a real
  // one they halve large linearizations (docs/performance.md). The path not taken is probed
  // again after 32 calls, then after twice as many each time the choice stands (up to 1024),
  // so that a changed load is noticed at little cost.
  ++linearizations_;
  if (threads > 1 && min_parallel_seconds_ > 0.0) {
    const bool large = serial_seconds_per_step_ >= 0.0 &&
                       serial_seconds_per_step_ * total >= min_parallel_seconds_;
    if (!large) {
      threads = 1;
    } else if (parallel_seconds_per_step_ >= 0.0) {  // both measured: choose, and re-probe
      const bool worth_it = parallel_seconds_per_step_ < 0.9 * serial_seconds_per_step_;
      if (worth_it != threads_worth_it_) {  // the choice changed: probe soon again
        probe_interval_ = kFirstProbeInterval;
        next_probe_ = linearizations_ + probe_interval_;
        threads_worth_it_ = worth_it;
      }
      const bool reprobe = linearizations_ >= next_probe_;
      if (reprobe) {
        next_probe_ = linearizations_ + probe_interval_;
        probe_interval_ = std::min(2 * probe_interval_, kLastProbeInterval);
      }
      if (worth_it == reprobe) threads = 1;
    } else {  // the first parallel run: its measurement
      next_probe_ = linearizations_ + probe_interval_;
    }
  }
  auto run = [&](int t) {
    std::string& thread_error = errors_[t];
    thread_error.clear();
    const int begin = static_cast<int>(static_cast<long>(total) * t / threads);
    const int end = static_cast<int>(static_cast<long>(total) * (t + 1) / threads);
    int j = 0;
    while (phase_begin_[j + 1] <= begin && j + 1 < phases) ++j;
    for (int i = begin; i < end; ++i) {
      while (i >= phase_begin_[j + 1]) ++j;
      const int k = i - phase_begin_[j];
      const Phase& phase = problem.phases[j];
      StepResult& r = lin->steps[j][k];
      if (!integrators_[t]->Step(problem.dynamics(j), phase.running_cost.get(),
                                 trajectory.phases[j].x[k], trajectory.phases[j].u[k],
                                 phase.step_length(), StepOutput::kDerivatives, &r)) {
        thread_error =
            "phase " + std::to_string(j) + " step " + std::to_string(k) + ": " + r.message;
        return;
      }
    }
  };
  const auto start = Clock::now();
  if (threads == 1) {
    run(0);
  } else {
    // A model's exception on a worker is carried to this thread (as on one thread).
    std::vector<std::exception_ptr>& caught = exceptions_;
    pool_.Run(threads, [&](int t) {
      try {
        run(t);
      } catch (...) {
        caught[t] = std::current_exception();
      }
    });
    for (auto& e : caught) {
      if (e) {
        std::exception_ptr rethrow = e;
        for (auto& c : caught) c = nullptr;
        std::rethrow_exception(rethrow);
      }
    }
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  if (total > 0) {
    double& measured = threads == 1 ? serial_seconds_per_step_ : parallel_seconds_per_step_;
    const double now = elapsed / total;
    measured = measured < 0.0 ? now : 0.5 * (measured + now);
  }
  for (int t = 0; t < threads; ++t) {
    if (!errors_[t].empty()) {
      *error = errors_[t];
      return false;
    }
  }

  lin->jump_jacobians.resize(phases - 1);
  lin->via_gradients.resize(phases - 1);
  lin->via_hessians.resize(phases - 1);
  for (int j = 0; j + 1 < phases; ++j) {
    if (!StepThroughSwitch(problem, j, trajectory.phases[j].x.back(), &x_plus_, nullptr,
                           &lin->jump_jacobians[j], &lin->via_gradients[j], &lin->via_hessians[j],
                           error)) {
      return false;
    }
  }
  const int n = static_cast<int>(trajectory.final_state().size());
  if (problem.terminal_cost) {
    double value;
    if (!EvaluatePointCost(*problem.terminal_cost, -1, trajectory.final_state(), &value,
                           &lin->terminal_gradient, &lin->terminal_hessian, error)) {
      return false;
    }
  } else {
    lin->terminal_gradient.setZero(n);
    lin->terminal_hessian.setZero(n, n);
  }
  // The full check, which names the entry, only when the fast one finds something.
  if (AllFinite(*lin, /*first_derivatives_checked=*/true)) return true;
  return CheckLinearization(problem, *lin, error);
}

Controls NominalControls(const HybridProblem& problem) {
  Controls u(problem.phase_count());
  for (int j = 0; j < problem.phase_count(); ++j) {
    const Phase& phase = problem.phases[j];
    const Vector nominal = phase.nominal_control.size()
                               ? phase.nominal_control
                               : Vector::Zero(problem.dynamics(j).control_size());
    u[j].assign(phase.steps, ClampToBounds(phase, nominal));
  }
  return u;
}

std::vector<Vector> ResamplePhaseControls(const std::vector<Vector>& source, int n) {
  if (source.empty()) throw std::invalid_argument("ResamplePhaseControls: source has no steps");
  if (n <= 0) {
    throw std::invalid_argument("ResamplePhaseControls: n = " + std::to_string(n) +
                                ": must be > 0");
  }
  const int m = static_cast<int>(source.size());
  std::vector<Vector> out(n, Vector::Zero(source.front().size()));
  for (int k = 0; k < n; ++k) {
    const double a = static_cast<double>(k) / n, b = static_cast<double>(k + 1) / n;
    for (int i = std::max(0, static_cast<int>(std::floor(a * m)));
         i < std::min(m, static_cast<int>(std::ceil(b * m))); ++i) {
      const double overlap = std::min(b, (i + 1.0) / m) - std::max(a, static_cast<double>(i) / m);
      if (overlap > 0) out[k] += overlap * source[i];
    }
    out[k] *= n;
  }
  return out;
}

Controls ResampleControls(const Controls& controls, const HybridProblem& target) {
  CheckSize("controls (phases)", controls.size(), target.phase_count());
  Controls out;
  for (int j = 0; j < target.phase_count(); ++j) {
    out.push_back(ResamplePhaseControls(controls[j], target.phases[j].steps));
  }
  return out;
}

void CheckControls(const HybridProblem& problem, const Controls& controls) {
  CheckSize("controls (phases)", controls.size(), problem.phase_count());
  for (int j = 0; j < problem.phase_count(); ++j) {
    // The labels (strings) are built only for a failing check.
    auto label = [j] { return "controls of phase " + std::to_string(j); };
    const int m = problem.dynamics(j).control_size();
    if (controls[j].size() != static_cast<size_t>(problem.phases[j].steps)) {
      CheckSize(label() + " (steps)", controls[j].size(), problem.phases[j].steps);
    }
    for (size_t k = 0; k < controls[j].size(); ++k) {
      if (controls[j][k].size() != m) {
        CheckSize(label() + " step " + std::to_string(k), controls[j][k].size(), m);
      }
      if (!controls[j][k].allFinite()) {
        CheckFinite(label() + " step " + std::to_string(k), controls[j][k]);
      }
    }
  }
}

}  // namespace multiphase
