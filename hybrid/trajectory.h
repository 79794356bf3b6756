// A hybrid trajectory: per phase j, the states x_{j,0..n_j} (x_{j,0} is the post-jump state,
// x_{j,n_j} the pre-jump one), the controls u_{j,0..n_j-1} held over each step, and the cost
// split into its parts.
#ifndef MULTIPHASE_HYBRID_TRAJECTORY_H_
#define MULTIPHASE_HYBRID_TRAJECTORY_H_

#include <vector>

#include "integrators/dynamics.h"

namespace multiphase {

// Controls per phase per step.
using Controls = std::vector<std::vector<Vector>>;

struct CostBreakdown {
  double running = 0.0;               // sum of the integrals of l over all phases
  double via = 0.0;                   // sum of psi_j(x(T_j-))
  double terminal = 0.0;              // phi(x(T_f))
  double time = 0.0;                  // sum of w_j tau_j
  std::vector<double> phase_running;  // running cost of each phase
  std::vector<double> switch_via;     // psi_j of each switch (0 where there is none)

  double total() const { return running + via + terminal + time; }
};

struct PhaseTrajectory {
  std::vector<Vector> x;          // n_j + 1 states
  std::vector<Vector> u;          // n_j controls
  std::vector<double> step_cost;  // c_k, the running cost of each step
  // tau_j of the rollout that wrote it (0: not recorded, e.g. built by hand): a Policy built
  // on a problem with other durations would play these controls on another schedule.
  double duration = 0.0;
};

struct Trajectory {
  std::vector<PhaseTrajectory> phases;
  CostBreakdown cost;

  Controls controls() const;
  const Vector& final_state() const { return phases.back().x.back(); }
};

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_TRAJECTORY_H_
