// A value step needs f at the stages and one Jacobian; a derivative step adds the Jacobians at
// the converged stages and one factorization of the full Newton matrix (what a step costs
// against rk4: docs/performance.md).
#include "integrators/implicit_integrators.h"

#include <cmath>
#include <complex>
#include <limits>

#include "integrators/validation.h"

namespace multiphase {
namespace {

constexpr double kSqrt6 = 2.449489742783178098197284074705891;

// Radau IIA of order 5: Hairer & Wanner, Solving ODEs II, Sec. IV.5, Table 5.6, row-major.
// Nodes c = ((4 - sqrt 6) / 10, (4 + sqrt 6) / 10, 1); the last row is b.
// clang-format off
constexpr double kRadau5Matrix[9] = {
    (88 - 7 * kSqrt6) / 360,     (296 - 169 * kSqrt6) / 1800, (-2 + 3 * kSqrt6) / 225,
    (296 + 169 * kSqrt6) / 1800, (88 + 7 * kSqrt6) / 360,     (-2 - 3 * kSqrt6) / 225,
    (16 - kSqrt6) / 36,          (16 + kSqrt6) / 36,          1.0 / 9};
// clang-format on
// Radau IIA with one stage: implicit Euler.
constexpr double kImplicitEulerMatrix[1] = {1.0};

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();
// Newton stops when its update is below kUpdateTolerance (|x| + |Z|) in the max norm. The stage
// states X_j = x + Z_j carry a rounding error of eps |X_j|, and so does their effect on Z
// (M^{-1} h (A (x) I) fx has norm about min(1, h |fx|)): 10 eps is a few roundoffs above that
// floor. The update is still applied, and the iteration contracts by at least kMaxContraction
// (else it turns to full Newton), so the stages are left within rounding of the exact solution.
// kStallTolerance: updates that no longer halve are rounding noise (a model whose f loses digits to
// cancellation has a higher floor); they are accepted below 1e-12 (|x| + |Z|), not iterated on
// until the iteration limit.
constexpr double kUpdateTolerance = 10.0 * kEpsilon;
constexpr double kStallTolerance = 1e-12;

}  // namespace

RadauIIAIntegrator::RadauIIAIntegrator(int stages, const double* butcher_matrix,
                                       const IntegratorOptions& options)
    : Integrator(options.substeps, options.substep_growth),
      stages_(stages),
      butcher_matrix_(butcher_matrix) {
  // Radau IIA's A has distinct eigenvalues (radau5: one real, one complex pair), so it is
  // diagonalizable with well-conditioned eigenvectors.
  const Eigen::EigenSolver<Matrix> eigen(ButcherMatrix());
  eigenvalues_ = eigen.eigenvalues();
  eigenvectors_ = eigen.eigenvectors();
  inverse_eigenvectors_ = eigenvectors_.inverse();
  // EigenSolver gives a complex pair as adjacent conjugate eigenvalues with conjugate
  // eigenvectors; the second member's terms are the conjugates of the first's.
  for (int k = 0; k < stages; ++k) {
    const double imaginary = eigenvalues_[k].imag();
    if (imaginary < 0.0) continue;
    TransformedBlock block;
    block.k = k;
    block.pair = imaginary > 0.0;
    blocks_.push_back(block);
  }
}

Matrix RadauIIAIntegrator::ButcherMatrix() const {
  Matrix matrix(stages_, stages_);
  for (int i = 0; i < stages_; ++i) {
    for (int j = 0; j < stages_; ++j) matrix(i, j) = a(i, j);
  }
  return matrix;
}

void RadauIIAIntegrator::Resize(int n, int m) {
  if (n == sized_states_ && m == sized_controls_) return;
  const int s = stages_, p = n + m + 1;
  z_.resize(s * n);
  residual_.resize(s * n);
  update_.resize(s * n);
  stage_x_.resize(n);
  f_.assign(s, Vector(n));
  fx_.assign(s, Matrix(n, n));
  fu_.assign(s, Matrix(n, m));
  newton_matrix_.resize(s * n, s * n);
  lu_ = Eigen::PartialPivLU<Matrix>(s * n);
  for (TransformedBlock& block : blocks_) {
    const int size = block.pair ? 2 * n : n;
    block.matrix.resize(size, size);
    block.lu = Eigen::PartialPivLU<Matrix>(size);
    block.rhs.resize(size);
    block.solution.resize(size);
  }
  rhs_.resize(s * n, p);
  dz_dp_.resize(s * n, p);
  sx_.resize(n, n);
  su_.resize(n, m);
  lxx_sx_.resize(n, n);
  lxx_su_.resize(n, m);
  lux_sx_.resize(m, n);
  lux_su_.resize(m, m);
  stage_cost_.assign(s, 0.0);
  sized_states_ = n;
  sized_controls_ = m;
}

bool RadauIIAIntegrator::Fail(const std::string& what, double h, int iterations,
                              StepResult* result) const {
  result->message = name() + ": " + what + " (step length h = " + FormatNumber(h) +
                    ", Newton iteration " + std::to_string(iterations) + " of at most " +
                    std::to_string(kMaxNewtonIterations) + ", residual norm " +
                    FormatNumber(last_residual_norm_) + ", last update norm " +
                    FormatNumber(last_update_norm_) +
                    "): take smaller steps (IntegratorOptions::substeps, more steps per phase) "
                    "or an adaptive stiff integrator (cvodes_bdf)";
  return false;
}

namespace {
// Singular to working precision (pivots of an LU factorization): the step crosses a pole of
// the method's stability function (h fx has an eigenvalue near 1 / (eigenvalue of A), a
// growing mode).
template <typename Pivots>
bool IsSingular(const Pivots& pivots) {
  return !(pivots.minCoeff() > kEpsilon * pivots.maxCoeff());
}
constexpr char kSingular[] = "the Newton matrix I - h (A x I) fx is singular";
}  // namespace

bool RadauIIAIntegrator::FactorTransformed(const Matrix& J0, double h, int iteration,
                                           StepResult* result) {
  const int n = static_cast<int>(J0.rows());
  for (TransformedBlock& block : blocks_) {
    const std::complex<double> mu = eigenvalues_[block.k];
    // (I - h mu J0) (p + i q) = r + i s, mu = a + i b:
    //   [I - h a J0, h b J0; -h b J0, I - h a J0] (p, q) = (r, s).
    block.matrix.topLeftCorner(n, n) = (-h * mu.real()) * J0;
    if (block.pair) {
      block.matrix.topRightCorner(n, n) = (h * mu.imag()) * J0;
      block.matrix.bottomLeftCorner(n, n) = -block.matrix.topRightCorner(n, n);
      block.matrix.bottomRightCorner(n, n) = block.matrix.topLeftCorner(n, n);
    }
    block.matrix.diagonal().array() += 1.0;
    block.lu.compute(block.matrix);
    const auto pivots = block.lu.matrixLU().diagonal().cwiseAbs();
    if (!pivots.allFinite()) return Fail("non-finite stage values", h, iteration, result);
    if (IsSingular(pivots)) return Fail(kSingular, h, iteration, result);
  }
  return true;
}

void RadauIIAIntegrator::SolveTransformed() {
  const int s = stages_, n = static_cast<int>(stage_x_.size());
  // P^{-1} = (V (x) I) blockdiag((I - h mu_k J0)^{-1}) (V^{-1} (x) I). A pair's second member
  // contributes the conjugate of the first's term, so the pair adds twice its real part.
  update_.setZero();
  for (TransformedBlock& block : blocks_) {
    block.rhs.setZero();
    for (int j = 0; j < s; ++j) {
      const std::complex<double> c = inverse_eigenvectors_(block.k, j);
      const auto residual = residual_.segment(j * n, n);
      block.rhs.head(n) += c.real() * residual;
      if (block.pair) block.rhs.tail(n) += c.imag() * residual;
    }
    block.solution.noalias() = block.lu.solve(block.rhs);
    for (int i = 0; i < s; ++i) {
      const std::complex<double> v = eigenvectors_(i, block.k);
      auto update = update_.segment(i * n, n);
      if (block.pair) {
        update += (2.0 * v.real()) * block.solution.head(n);
        update -= (2.0 * v.imag()) * block.solution.tail(n);
      } else {
        update += v.real() * block.solution;
      }
    }
  }
}

bool RadauIIAIntegrator::FactorNewtonMatrix(double h, int iteration, StepResult* result) {
  const int s = stages_, n = static_cast<int>(stage_x_.size());
  for (int i = 0; i < s; ++i) {
    for (int j = 0; j < s; ++j) {
      newton_matrix_.block(i * n, j * n, n, n) = (-h * a(i, j)) * fx_[j];
    }
  }
  newton_matrix_.diagonal().array() += 1.0;
  lu_.compute(newton_matrix_);
  const auto pivots = lu_.matrixLU().diagonal().cwiseAbs();
  if (!pivots.allFinite()) return Fail("non-finite stage values", h, iteration, result);
  if (IsSingular(pivots)) return Fail(kSingular, h, iteration, result);
  return true;
}

bool RadauIIAIntegrator::SolveStages(const Dynamics& dynamics, const Vector& x, const Vector& u,
                                     double h, StepResult* result) {
  const int s = stages_, n = static_cast<int>(x.size());
  const ConstVectorRef uv(u);
  const double x_scale = x.lpNorm<Eigen::Infinity>();
  double previous_update = std::numeric_limits<double>::infinity();
  last_residual_norm_ = last_update_norm_ = 0.0;
  // Z = 0: every stage at x, one call, with the Jacobian J0 of the simplified iteration (its
  // first update is a linearly implicit, Rosenbrock-like, predictor). The value and the
  // derivative pass make the same calls, so that both iterate on the same numbers to the bit
  // whatever a model computes when asked for derivatives (automatic differentiation gets f
  // with fx).
  z_.setZero();
  dynamics.Evaluate(x, uv, &f_[0], &fx_[0], &fu_[0]);
  CheckDynamicsOutput(dynamics, &f_[0], &fx_[0], &fu_[0]);
  for (int j = 1; j < s; ++j) f_[j] = f_[0];
  last_newton_iterations_ = 1;
  if (!FactorTransformed(fx_[0], h, 1, result)) return false;
  bool full_newton = false;
  for (int iteration = 1; iteration <= kMaxNewtonIterations; ++iteration) {
    last_newton_iterations_ = iteration;
    if (iteration > 1) {
      for (int j = 0; j < s; ++j) {
        stage_x_ = x + z_.segment(j * n, n);
        if (full_newton) {
          dynamics.Evaluate(stage_x_, uv, &f_[j], &fx_[j], &fu_[j]);
          CheckDynamicsOutput(dynamics, &f_[j], &fx_[j], &fu_[j]);
        } else {
          dynamics.Evaluate(stage_x_, uv, &f_[j], nullptr, nullptr);
          CheckDynamicsOutput(dynamics, &f_[j], nullptr, nullptr);
        }
      }
    }
    // The residual G(Z) = Z - h (A (x) I) F(Z).
    for (int i = 0; i < s; ++i) {
      auto residual = residual_.segment(i * n, n);
      residual = z_.segment(i * n, n);
      for (int j = 0; j < s; ++j) residual -= (h * a(i, j)) * f_[j];
    }
    last_residual_norm_ = residual_.lpNorm<Eigen::Infinity>();
    if (!std::isfinite(last_residual_norm_)) {
      return Fail("non-finite stage values", h, iteration, result);
    }
    if (full_newton) {
      if (!FactorNewtonMatrix(h, iteration, result)) return false;
      update_.noalias() = lu_.solve(residual_);
    } else {
      SolveTransformed();
    }
    z_ -= update_;
    const double update = update_.lpNorm<Eigen::Infinity>();
    last_update_norm_ = update;
    if (!std::isfinite(update)) return Fail("non-finite Newton update", h, iteration, result);
    const double scale = x_scale + z_.lpNorm<Eigen::Infinity>();
    if (update <= kUpdateTolerance * scale ||
        (update <= kStallTolerance * scale && update > 0.5 * previous_update)) {
      return true;
    }
    if (!full_newton && update > kMaxContraction * previous_update) full_newton = true;
    previous_update = update;
  }
  return Fail("Newton's method on the stage equations did not converge", h, kMaxNewtonIterations,
              result);
}

bool RadauIIAIntegrator::DoStep(const Dynamics& dynamics, const RunningCost* running_cost,
                                const Vector& x, const Vector& u, double h, StepOutput output,
                                StepResult* result) {
  const int s = stages_, n = static_cast<int>(x.size()), m = static_cast<int>(u.size());
  Resize(n, m);
  for (int j = 0; j < s; ++j) SizeDynamicsOutput(n, m, &f_[j], &fx_[j], &fu_[j]);
  if (!SolveStages(dynamics, x, u, h, result)) return false;
  const ConstVectorRef uv(u);
  // Stiffly accurate: the step ends at the last stage.
  result->x_next = x + z_.segment((s - 1) * n, n);
  // The cost's values by a call without derivatives in both passes (the derivative pass asks
  // for the gradients separately), so that both give the same c to the bit.
  double weighted_cost = 0.0;
  if (running_cost) {
    for (int i = 0; i < s; ++i) {
      stage_x_ = x + z_.segment(i * n, n);
      running_cost->Evaluate(stage_x_, uv, &stage_cost_[i], nullptr, nullptr, nullptr, nullptr,
                             nullptr);
      weighted_cost += a(s - 1, i) * stage_cost_[i];  // b_i = a_si
    }
  }
  result->cost = h * weighted_cost;
  if (output == StepOutput::kValue) return true;

  // dZ/dp = M^{-1} (A (x) I) [h fx_j | h fu_j | f_j], with the model's Jacobians at the
  // converged stages.
  for (int j = 0; j < s; ++j) {
    stage_x_ = x + z_.segment(j * n, n);
    dynamics.Evaluate(stage_x_, uv, &f_[j], &fx_[j], &fu_[j]);
    CheckDynamicsOutput(dynamics, &f_[j], &fx_[j], &fu_[j]);
  }
  if (!FactorNewtonMatrix(h, last_newton_iterations_, result)) return false;
  for (int i = 0; i < s; ++i) {
    auto rhs = rhs_.middleRows(i * n, n);
    rhs.setZero();
    for (int j = 0; j < s; ++j) {
      rhs.leftCols(n) += (h * a(i, j)) * fx_[j];
      rhs.middleCols(n, m) += (h * a(i, j)) * fu_[j];
      rhs.col(n + m) += a(i, j) * f_[j];
    }
  }
  dz_dp_.noalias() = lu_.solve(rhs_);
  const auto last = dz_dp_.middleRows((s - 1) * n, n);
  result->A = last.leftCols(n);
  result->A.diagonal().array() += 1.0;
  result->B = last.middleCols(n, m);
  result->F_h = last.col(n + m);
  if (!running_cost) return true;  // Integrator::Step zeroes the cost terms.

  // c = h sum_i b_i l(X_i, u) with X_i = x + Z_i: dX_i/dp = [I | 0 | 0] + dZ_i/dp.
  SizeRunningCostOutput(n, m, &lx_, &lu_gradient_, &lxx_, &lux_, &luu_);
  result->cost_x.setZero(n);
  result->cost_u.setZero(m);
  result->cost_h = weighted_cost;
  result->cost_xx.setZero(n, n);
  result->cost_ux.setZero(m, n);
  result->cost_uu.setZero(m, m);
  for (int i = 0; i < s; ++i) {
    stage_x_ = x + z_.segment(i * n, n);
    double l = 0.0;
    running_cost->Evaluate(stage_x_, uv, &l, &lx_, &lu_gradient_, &lxx_, &lux_, &luu_);
    CheckRunningCostOutput(*running_cost, &lx_, &lu_gradient_, &lxx_, &lux_, &luu_);
    const double w = h * a(s - 1, i);
    const auto stage_dz = dz_dp_.middleRows(i * n, n);
    sx_ = stage_dz.leftCols(n);  // dX_i/dx_k
    sx_.diagonal().array() += 1.0;
    su_ = stage_dz.middleCols(n, m);  // dX_i/du_k
    result->cost_x.noalias() += w * (sx_.transpose() * lx_);
    result->cost_u.noalias() += w * (su_.transpose() * lx_);
    result->cost_u += w * lu_gradient_;
    result->cost_h += w * stage_dz.col(n + m).dot(lx_);
    // G_i' H_i G_i with G_i = [sx su; 0 I]: xx = sx' lxx sx, ux = su' lxx sx + lux sx,
    // uu = su' lxx su + lux su + (lux su)' + luu.
    lxx_sx_.noalias() = lxx_ * sx_;
    lxx_su_.noalias() = lxx_ * su_;
    lux_sx_.noalias() = lux_ * sx_;
    lux_su_.noalias() = lux_ * su_;
    result->cost_xx.noalias() += w * (sx_.transpose() * lxx_sx_);
    result->cost_ux.noalias() += w * (su_.transpose() * lxx_sx_);
    result->cost_ux += w * lux_sx_;
    result->cost_uu.noalias() += w * (su_.transpose() * lxx_su_);
    result->cost_uu += w * (lux_su_ + lux_su_.transpose() + luu_);
  }
  return true;
}

Radau5Integrator::Radau5Integrator(const IntegratorOptions& options)
    : RadauIIAIntegrator(3, kRadau5Matrix, options) {}

std::unique_ptr<Integrator> Radau5Integrator::Clone() const {
  return std::make_unique<Radau5Integrator>(SubstepOptions());
}

ImplicitEulerIntegrator::ImplicitEulerIntegrator(const IntegratorOptions& options)
    : RadauIIAIntegrator(1, kImplicitEulerMatrix, options) {}

std::unique_ptr<Integrator> ImplicitEulerIntegrator::Clone() const {
  return std::make_unique<ImplicitEulerIntegrator>(SubstepOptions());
}

}  // namespace multiphase
