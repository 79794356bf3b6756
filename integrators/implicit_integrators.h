// Fixed-step implicit integrators with the exact derivatives of the discrete map: Radau IIA
// collocation (Hairer & Wanner, Solving Ordinary Differential Equations II, 2nd ed., Sec. IV.5):
//   radau5:         3 stages, order 5, L-stable, stiffly accurate (Table 5.6);
//   implicit_euler: 1 stage (Radau IIA of order 1), the implicit counterpart of euler.
// On s in [0, 1] with dx/ds = h f(x, u) (integrator.h), the stage increments Z_i solve
//   Z_i = sum_j a_ij h f(x + Z_j, u),   i = 1..s,
// to rounding; then x_next = x + Z_s (stiffly accurate: the last stage is the step's end) and
// c = h sum_i b_i l(x + Z_i, u), which is the same method applied to the cost quadrature
// dq/ds = h l.
//
// The stages: simplified Newton, with the Jacobian J0 = fx(x_k) at the step's start for every
// stage, as Hairer & Wanner's RADAU5 (Sec. IV.8): A = V diag(mu) V^{-1} splits the matrix
// I - h (A (x) J0) into the s systems I - h mu_k J0 of size n (complex for radau5's pair), one
// factorization each per step, and the iterations need f alone. Exact after one update for
// linear dynamics; linear convergence otherwise, and where it contracts slowly (a strongly
// nonlinear stiff step) the iteration turns to full Newton on the stages' own Jacobians.
//
// The derivatives follow from the implicit function theorem at the converged stages: with the
// Newton matrix M = I - h (A (x) I) blockdiag(fx(X_j)), the model's Jacobians at the stages,
//   dZ/dp = M^{-1} (A (x) I) [h fx(X_j) | h fu(X_j) | f(X_j)]_j   for p = (x_k, u_k, h),
// all n + m + 1 directions from one factorization of M (s n x s n). The cost Hessian blocks
// are the Gauss-Newton form h sum_i b_i G_i' H_i G_i, H_i the Hessian blocks of l at stage i
// and G_i = d(X_i, u)/d(x_k, u_k): exact for linear dynamics and a quadratic cost.
//
// A step whose Newton iteration fails (no convergence, a singular matrix, non-finite values)
// returns false with a message; take smaller steps or cvodes_bdf then. Each object keeps its
// scratch (no allocation after the first step of a size); use one object per thread (Clone()).
#ifndef MULTIPHASE_INTEGRATORS_IMPLICIT_INTEGRATORS_H_
#define MULTIPHASE_INTEGRATORS_IMPLICIT_INTEGRATORS_H_

#include <vector>

#include "integrators/integrator.h"

namespace multiphase {

// The Radau IIA step for a given stage count; Radau5Integrator and ImplicitEulerIntegrator give
// it its coefficients and its name.
class RadauIIAIntegrator : public Integrator {
 public:
  int stages() const { return stages_; }
  // The Butcher matrix A (s x s); its last row is b, and its row sums are the nodes c.
  Matrix ButcherMatrix() const;
  // The Newton iterations of the last step (for tests and profiling).
  int last_newton_iterations() const { return last_newton_iterations_; }

  // At most this many Newton iterations per step, simplified and full together: simplified
  // Newton at its slowest accepted contraction (kMaxContraction) gains a decade in three, and
  // full Newton converges quadratically, so a step that needs more is far from its solution
  // (or its stages diverge).
  static constexpr int kMaxNewtonIterations = 16;
  // Simplified Newton turns to full Newton when an update is more than this fraction of the
  // one before.
  static constexpr double kMaxContraction = 0.5;

 protected:
  // butcher_matrix: s x s, row-major, with static storage duration; options: the sub-steps'.
  RadauIIAIntegrator(int stages, const double* butcher_matrix, const IntegratorOptions& options);

  bool DoStep(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
              const Vector& u, double h, StepOutput output, StepResult* result) override;
  bool fills_cost_hessians() const override { return true; }

 private:
  double a(int i, int j) const { return butcher_matrix_[i * stages_ + j]; }
  // Newton's method on the stage equations: fills z_ and the stage values f_. False with
  // result->message on a failure.
  bool SolveStages(const Dynamics& dynamics, const Vector& x, const Vector& u, double h,
                   StepResult* result);
  // Factors I - h mu_k J0 for every block of A's eigenvalues; and the simplified Newton
  // update P^{-1} residual_ into update_.
  bool FactorTransformed(const Matrix& J0, double h, int iteration, StepResult* result);
  void SolveTransformed();
  // Factors M = I - h (A (x) I) blockdiag(fx_[j]) into lu_.
  bool FactorNewtonMatrix(double h, int iteration, StepResult* result);
  void Resize(int n, int m);
  bool Fail(const std::string& what, double h, int iterations, StepResult* result) const;

  const int stages_;
  const double* const butcher_matrix_;
  int sized_states_ = -1, sized_controls_ = -1;  // the sizes the scratch has
  int last_newton_iterations_ = 0;
  double last_residual_norm_ = 0.0, last_update_norm_ = 0.0;

  // A = V diag(mu) V^{-1}, from the constructor, as one block per real eigenvalue and per
  // complex pair (its member with Im mu > 0: the other's terms are the conjugates). A pair's
  // system (I - h mu J0) W = R is solved in real arithmetic, as the 2n x 2n system for
  // (Re W, Im W).
  struct TransformedBlock {
    int k = 0;          // the eigenvalue's index
    bool pair = false;  // a complex pair
    Matrix matrix;      // I - h mu_k J0 (n x n), or its real form (2n x 2n)
    Eigen::PartialPivLU<Matrix> lu;
    Vector rhs, solution;  // (Re R_k, Im R_k) and (Re W_k, Im W_k); the first n for a real one
  };
  std::vector<TransformedBlock> blocks_;
  Eigen::VectorXcd eigenvalues_;
  Eigen::MatrixXcd eigenvectors_, inverse_eigenvectors_;

  // Scratch, sized by the first step of a size. z_: the stacked stage increments (s n); the
  // stage evaluations f(X_j), fx(X_j), fu(X_j); the Newton matrix and its LU factorization.
  Vector z_, residual_, update_, stage_x_;
  std::vector<Vector> f_;
  std::vector<Matrix> fx_, fu_;
  Matrix newton_matrix_;
  Eigen::PartialPivLU<Matrix> lu_;

  // Derivative pass: the right-hand sides and solutions for p = (x_k, u_k, h); the cost's.
  Matrix rhs_, dz_dp_;
  Vector lx_, lu_gradient_;
  Matrix lxx_, lux_, luu_, sx_, su_, lxx_sx_, lxx_su_, lux_sx_, lux_su_;
  std::vector<double> stage_cost_;
};

class Radau5Integrator final : public RadauIIAIntegrator {
 public:
  // Reads substeps (the tolerances are not its); throws std::invalid_argument if invalid.
  explicit Radau5Integrator(const IntegratorOptions& options = {});
  std::string name() const override { return "radau5"; }
  std::unique_ptr<Integrator> Clone() const override;
};

class ImplicitEulerIntegrator final : public RadauIIAIntegrator {
 public:
  // As Radau5Integrator's.
  explicit ImplicitEulerIntegrator(const IntegratorOptions& options = {});
  std::string name() const override { return "implicit_euler"; }
  std::unique_ptr<Integrator> Clone() const override;
};

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_IMPLICIT_INTEGRATORS_H_
