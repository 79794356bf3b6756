// Rollouts and linearizations of a hybrid problem through any integrator of the factory.
// The running cost of each step is integrated by the same integrator as the state; via-point
// costs use the pre-jump state. Linearization runs the (independent) steps on several threads,
// each with its own clone of the integrator, on a pool of threads started once.
#ifndef MULTIPHASE_HYBRID_ROLLOUT_H_
#define MULTIPHASE_HYBRID_ROLLOUT_H_

#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "hybrid/policy.h"
#include "hybrid/problem.h"
#include "hybrid/trajectory.h"
#include "hybrid/worker_pool.h"
#include "integrators/integrator.h"

namespace multiphase {

// Any law u_{j,k}(x) (open loop: ignore x); a feedback policy is a Policy (policy.h). Rollout
// clamps the result into the phase's bounds.
using ControlLaw = std::function<Vector(int phase, int step, const Vector& x)>;

// The derivatives of everything J depends on, at one trajectory.
struct Linearization {
  std::vector<std::vector<StepResult>> steps;  // per phase per step: A, B, F_h, cost derivatives
  std::vector<Matrix> jump_jacobians;          // Gamma_j at x(T_j-), per switch
  std::vector<Vector> via_gradients;           // psi_j,x (zero where there is no via cost)
  std::vector<Matrix> via_hessians;            // psi_j,xx
  Vector terminal_gradient;                    // phi_x
  Matrix terminal_hessian;                     // phi_xx
};

class TrajectoryEvaluator {
 public:
  // num_threads >= 1 (throws std::invalid_argument otherwise).
  TrajectoryEvaluator(const Integrator& integrator, int num_threads);

  // Simulates the problem from its initial state under `law` and evaluates every cost. On a
  // numerical failure returns false with *error set (the trajectory is then incomplete); so
  // does model code (dynamics, costs, jumps) that throws or returns a wrongly sized result.
  bool Rollout(const HybridProblem& problem, const ControlLaw& law, Trajectory* trajectory,
               std::string* error);
  // The rollout under a policy of the problem (its phases and steps must be the problem's,
  // else std::invalid_argument), step k of phase j by Policy::ControlAtStep(j, k, x).
  bool Rollout(const HybridProblem& problem, const Policy& policy, Trajectory* trajectory,
               std::string* error);
  // Open-loop rollout of given controls (checked first with CheckControls).
  bool Rollout(const HybridProblem& problem, const Controls& controls, Trajectory* trajectory,
               std::string* error);
  // The same without the check of the controls, for callers that checked them once.
  bool RolloutUnchecked(const HybridProblem& problem, const Controls& controls,
                        Trajectory* trajectory, std::string* error);
  // The iLQR forward pass: u = u_ref + alpha l + L (x - x_ref) at each step, clamped into the
  // bounds, with u_ref, x_ref from `reference` (a trajectory of the problem) and l, L per phase
  // per step. No heap allocation once `trajectory` has the problem's sizes.
  bool RolloutFeedback(const HybridProblem& problem, const Trajectory& reference,
                       const std::vector<std::vector<Vector>>& feedforward,
                       const std::vector<std::vector<Matrix>>& gains, double alpha,
                       Trajectory* trajectory, std::string* error);

  // Derivatives at a trajectory of the problem (from Rollout). Returns false on failure: a
  // failed step, user code (a jump or point cost) that throws or returns a wrongly sized
  // result, or a non-finite entry anywhere (CheckLinearization). No heap allocation once
  // `linearization` has the problem's sizes.
  bool Linearize(const HybridProblem& problem, const Trajectory& trajectory,
                 Linearization* linearization, std::string* error);

  Integrator& integrator() { return *integrators_.front(); }
  int num_threads() const { return static_cast<int>(integrators_.size()); }

  // A linearization runs on the threads only when one thread is expected to take at least this
  // long and the threads were measured to be faster (see Linearize): below it the wake-up and
  // join of the pool cost more than the second thread saves. Chosen from the crossover measured
  // in bench/linearize_bench.cc (see kDefaultMinParallelSeconds in rollout.cc). 0 forces the
  // threads on every linearization (for benchmarks).
  void set_min_parallel_seconds(double seconds) { min_parallel_seconds_ = seconds; }

 private:
  template <class ControlFunction>
  bool RolloutImpl(const HybridProblem& problem, const ControlFunction& control,
                   Trajectory* trajectory, std::string* error);

  std::vector<std::unique_ptr<Integrator>> integrators_;  // one per thread
  WorkerPool pool_;
  double min_parallel_seconds_;
  // Wall time per step of the linearization on one thread and on all of them (averaged over
  // the runs of each; < 0: not measured yet), and the number of linearizations so far.
  double serial_seconds_per_step_ = -1.0, parallel_seconds_per_step_ = -1.0;
  long linearizations_ = 0;
  // When the path not taken is measured again (see Linearize): the call's number, the
  // interval that doubles while the choice stands, and the choice.
  static constexpr long kFirstProbeInterval = 32, kLastProbeInterval = 1024;
  long next_probe_ = 0, probe_interval_ = kFirstProbeInterval;
  bool threads_worth_it_ = false;
  // Scratch reused by every call.
  StepResult step_;
  Vector x_, dx_, feedback_, x_plus_;
  std::vector<std::string> errors_;             // one per thread
  std::vector<std::exception_ptr> exceptions_;  // one per thread
  std::vector<int> phase_begin_;                // flat index of each phase's first step
};

// Returns false, naming the term and its first NaN/Inf entry (e.g. "phase 1 step 3:
// cost_xx[0,1] = nan"), unless every matrix of the linearization is finite: the step
// derivatives and cost Hessians, the jump Jacobians, the via and terminal gradients and
// Hessians. Linearize calls it on every linearization.
bool CheckLinearization(const HybridProblem& problem, const Linearization& linearization,
                        std::string* error);

// Controls from each phase's nominal control (zero if none), clamped into the bounds.
Controls NominalControls(const HybridProblem& problem);

// One phase's controls moved onto n steps of the same phase, in time normalized by the phase's
// duration: each target step gets the exact average of the piecewise-constant source over it
// (a warm start across step sizes or durations). Throws std::invalid_argument on n <= 0 or an
// empty source.
std::vector<Vector> ResamplePhaseControls(const std::vector<Vector>& source, int n);
// Every phase of `controls` resampled onto the step counts of `target`.
Controls ResampleControls(const Controls& controls, const HybridProblem& target);

// Throws std::invalid_argument unless controls has one entry per step of every phase, each of
// the phase's control size and finite.
void CheckControls(const HybridProblem& problem, const Controls& controls);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_ROLLOUT_H_
