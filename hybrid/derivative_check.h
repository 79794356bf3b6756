// The derivatives a problem's models and costs give, checked against central differences of
// their values along a trajectory (IlqrOptions::check_derivatives runs it at the first
// iterate). A wrong hand-written Jacobian does not make the iLQR fail: it stops at a point
// that is not optimal and calls it usable, so this is the check for a new model.
//
// Checked, in this order: per phase j and step k, the mode's fx and fu and the running cost's
// lx and lu at (x_k, u_k); per switch, the via cost's gradient and the jump's Jacobian at
// x(T_j-) (the last state of phase j); the terminal cost's gradient at the final state. Each
// input z_i is moved by +-h_i, h_i = cbrt(eps) max(1, |z_i|), the step that balances
// truncation and rounding (an error of about 1e-11 relative on a smooth model). An entry a
// and its difference d disagree when |a - d| > tolerance * max(1, |a|, |d|); a non-finite
// entry disagrees with everything.
#ifndef MULTIPHASE_HYBRID_DERIVATIVE_CHECK_H_
#define MULTIPHASE_HYBRID_DERIVATIVE_CHECK_H_

#include <optional>
#include <string>

#include "hybrid/problem.h"
#include "hybrid/trajectory.h"

namespace multiphase {

// The first entry that disagrees.
struct DerivativeMismatch {
  std::string where;   // "phase 1 ('stance'), step 3", "switch 0 (end of phase 0)", ...
  std::string part;    // "dynamics fx", "dynamics fu", "running cost lx", "running cost lu",
                       // "via cost gradient", "jump Jacobian", "terminal cost gradient"
  int row = 0;         // the entry: (row, column) of a Jacobian; a gradient's index is `column`
  int column = 0;      // and row is -1
  double given = 0.0;  // what the model or cost returned
  double central_difference = 0.0;  // what its values say
  double tolerance = 0.0;

  // "phase 1 ('stance'), step 3: dynamics fx(1, 0) = 2.5, central difference -1
  // (|difference| 3.5 > tolerance 1e-06 max(1, |values|))".
  std::string Message() const;
};

// Checks every derivative named in the header at the states and controls of `trajectory` (a
// rollout of `problem`: its sizes are trusted). Returns the first entry that disagrees, or
// nothing when all agree. tolerance > 0 (std::invalid_argument otherwise). What a model or cost
// throws at a perturbed input propagates.
std::optional<DerivativeMismatch> CheckDerivatives(const HybridProblem& problem,
                                                   const Trajectory& trajectory, double tolerance);

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_DERIVATIVE_CHECK_H_
