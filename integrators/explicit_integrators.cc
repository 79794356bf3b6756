#include "integrators/explicit_integrators.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "integrators/validation.h"

namespace multiphase {
namespace {

// The explicit steps' stability bounds on the negative real axis: Euler's |1 + z| <= 1 reaches
// z = -2, RK4's 1 + z + z^2/2 + z^3/6 + z^4/24 reaches z = -2.785 (Hairer & Wanner, Solving
// ODEs II, Sec. IV.2).
constexpr double kEulerStabilityBound = 2.0;
constexpr double kRk4StabilityBound = 2.785;

// Whether h rho(fx) <= bound, rho the spectral radius of fx at the step's start: a step past
// it returns an amplified fast mode, garbage that a solver would otherwise take as a result.
// The bound is necessary, not sufficient: modes near the imaginary axis may still grow slowly
// inside it (Euler on an undamped oscillator grows by sqrt(1 + (h w)^2) a step: the paper's
// own baseline), which the check leaves alone. Cheap on every step: Gershgorin's bounds
// (rho <= the largest absolute row and column sums), O(n^2), and only when both exceed the
// bound the eigenvalues themselves. A non-finite fx passes: the non-finite check names it.
template <class Jacobian>
bool CheckExplicitStability(const char* name, double bound, double h, const Jacobian& fx,
                            const Vector& x, const Vector& u, std::string* message) {
  const double rows = fx.cwiseAbs().rowwise().sum().maxCoeff();
  if (!(h * rows > bound) || !std::isfinite(rows)) return true;
  const double columns = fx.cwiseAbs().colwise().sum().maxCoeff();
  if (!(h * columns > bound)) return true;
  const Eigen::EigenSolver<Matrix> eigen(Matrix(fx), /*computeEigenvectors=*/false);
  const double rho = eigen.info() == Eigen::Success ? eigen.eigenvalues().cwiseAbs().maxCoeff()
                                                    : std::min(rows, columns);
  if (!(h * rho > bound)) return true;
  *message = std::string(name) + ": unstable step: h |lambda|max = " + FormatNumber(h * rho) +
             " (h = " + FormatNumber(h) + ", |lambda|max of df/dx = " + FormatNumber(rho) +
             ") exceeds " + name + "'s stability bound " + FormatNumber(bound) +
             " at x = " + FormatVector(x) + ", u = " + FormatVector(u) +
             "; cures: IntegratorOptions::substeps >= " +
             std::to_string(static_cast<int>(std::ceil(h * rho / bound))) +
             " (sub-steps of h / substeps), an implicit integrator (radau5, implicit_euler), "
             "or cvodes_bdf";
  return false;
}

}  // namespace

EulerIntegrator::EulerIntegrator(const IntegratorOptions& options)
    : Integrator(options.substeps, options.substep_growth) {}

std::unique_ptr<Integrator> EulerIntegrator::Clone() const {
  return std::make_unique<EulerIntegrator>(SubstepOptions());
}

bool EulerIntegrator::DoStep(const Dynamics& dynamics, const RunningCost* running_cost,
                             const Vector& x, const Vector& u, double h, StepOutput output,
                             StepResult* result) {
  // The models' outputs, preallocated (n and m are the inputs' sizes, checked by Step), and
  // the inputs' views built once for both calls.
  const Eigen::Index n = x.size(), m = u.size();
  const ConstVectorRef xv(x), uv(u);
  if (output == StepOutput::kValue) {
    SizeDynamicsOutput(n, m, &f_, nullptr, nullptr);
    dynamics.Evaluate(xv, uv, &f_, nullptr, nullptr);
    CheckDynamicsOutput(dynamics, &f_, nullptr, nullptr);
    result->x_next = x + h * f_;
    double l = 0.0;
    if (running_cost) {
      running_cost->Evaluate(xv, uv, &l, nullptr, nullptr, nullptr, nullptr, nullptr);
    }
    result->cost = h * l;
    return true;
  }
  SizeDynamicsOutput(n, m, &f_, &fx_, &fu_);
  dynamics.Evaluate(xv, uv, &f_, &fx_, &fu_);
  CheckDynamicsOutput(dynamics, &f_, &fx_, &fu_);
  // Only here: a value step has no fx, and the linearization of every accepted trajectory
  // checks each of its steps.
  if (!CheckExplicitStability("euler", kEulerStabilityBound, h, fx_, x, u, &result->message)) {
    return false;
  }
  result->x_next = x + h * f_;
  result->A = h * fx_;
  result->A.diagonal().array() += 1.0;
  result->B = h * fu_;
  result->F_h = f_;
  if (running_cost) {
    double l = 0.0;
    SizeRunningCostOutput(n, m, &lx_, &lu_, &result->cost_xx, &result->cost_ux, &result->cost_uu);
    running_cost->Evaluate(xv, uv, &l, &lx_, &lu_, &result->cost_xx, &result->cost_ux,
                           &result->cost_uu);
    CheckRunningCostOutput(*running_cost, &lx_, &lu_, &result->cost_xx, &result->cost_ux,
                           &result->cost_uu);
    result->cost = h * l;
    result->cost_x = h * lx_;
    result->cost_u = h * lu_;
    result->cost_h = l;
    result->cost_xx *= h;
    result->cost_ux *= h;
    result->cost_uu *= h;
  }  // else Integrator::Step zeroes the cost terms.
  return true;
}

Rk4Integrator::Rk4Integrator(const IntegratorOptions& options)
    : Integrator(options.substeps, options.substep_growth) {}

std::unique_ptr<Integrator> Rk4Integrator::Clone() const {
  return std::make_unique<Rk4Integrator>(SubstepOptions());
}

namespace {

// The derivative pass of RK4 with n = N states and m = M controls fixed at compile time (or
// Eigen::Dynamic). K_i = dk_i/dp comes from the models' tangents along S_i when they provide
// them (EvaluateTangents: automatic differentiation seeded with S_i), else from the Jacobians
// and the stage products h fx S_i, unrolled for fixed sizes instead of going through Eigen's
// general matrix product, which costs more than the product itself at these sizes. The stage
// states and the cost are computed as in the value pass. Its buffers: on the stack for fixed
// sizes, kept in the integrator for dynamic ones.
template <int N, int M>
struct Rk4Buffers {
  static constexpr int P =
      (N == Eigen::Dynamic || M == Eigen::Dynamic) ? Eigen::Dynamic : N + M + 1;
  // Row-major, the directions' layout of EvaluateTangents (row i: component i's derivatives).
  using MatrixNP = Eigen::Matrix<double, N, P, Eigen::RowMajor>;
  // sensitivity accumulates S(1) = [A | B | F_h]; S is the current stage's S_i, K its dk_i/dp;
  // u_dot = du/dp = [0 | I | 0].
  MatrixNP sensitivity, S, K;
  Eigen::Matrix<double, M, P, Eigen::RowMajor> u_dot;
  Eigen::Matrix<double, P, 1> cost_sensitivity, stage_cost_sensitivity;
  // The cost model h sum_i b_i D_i' H_i D_i along p (its (x, u) block is the step's), and one
  // stage's D_i' H_i D_i, D_i = [S_i; u_dot].
  Eigen::Matrix<double, P, P, Eigen::RowMajor> cost_hessian, stage_hessian, stage_cross;
  MatrixNP lxx_S;  // HessianAlongDirections' scratch
  Eigen::Matrix<double, M, P, Eigen::RowMajor> lux_S, luu_u_dot;
  Eigen::Matrix<double, N, 1> x_next, k;
};

// D' [lxx lux'; lux luu] D for D = [S; u_dot] (n + m rows, p directions): a stage's cost
// Hessian along p from the running cost's Hessian blocks, for costs without tangents. Through
// fixed-size maps and coefficient-based products into the buffers' scratch (no allocation; the
// runtime-sized general product cost twice the rest of a 2 x 1 step).
template <int N, int M, class Buffers>
void HessianAlongDirections(const Matrix& lxx, const Matrix& lux, const Matrix& luu, Buffers* b) {
  const Eigen::Index n = lxx.rows(), m = luu.rows();
  const Eigen::Map<const Eigen::Matrix<double, N, N>> lxx_map(lxx.data(), n, n);
  const Eigen::Map<const Eigen::Matrix<double, M, N>> lux_map(lux.data(), m, n);
  const Eigen::Map<const Eigen::Matrix<double, M, M>> luu_map(luu.data(), m, m);
  b->lxx_S.noalias() = lxx_map.lazyProduct(b->S);
  b->lux_S.noalias() = lux_map.lazyProduct(b->S);
  b->stage_hessian.noalias() = b->S.transpose().lazyProduct(b->lxx_S);
  b->stage_cross.noalias() = b->u_dot.transpose().lazyProduct(b->lux_S);
  b->stage_hessian += b->stage_cross + b->stage_cross.transpose();
  b->luu_u_dot.noalias() = luu_map.lazyProduct(b->u_dot);
  b->stage_hessian.noalias() += b->u_dot.transpose().lazyProduct(b->luu_u_dot);
}

template <int N, int M>
bool Rk4Derivatives(const Dynamics& dynamics, const RunningCost* running_cost, const Vector& x,
                    const Vector& u, double h, Vector* f, Matrix* fx, Matrix* fu, Vector* lx,
                    Vector* lu, Matrix* lxx, Matrix* lux, Matrix* luu, Vector* stage_x,
                    Rk4Buffers<N, M>* buffers, StepResult* result) {
  using MatrixNN = Eigen::Matrix<double, N, N>;
  using MatrixNM = Eigen::Matrix<double, N, M>;
  using VectorN = Eigen::Matrix<double, N, 1>;
  using MatrixMN = Eigen::Matrix<double, M, N>;
  using MatrixMM = Eigen::Matrix<double, M, M>;
  constexpr double kB[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
  constexpr double kA[4] = {0.0, 0.5, 0.5, 1.0};
  const int n = static_cast<int>(x.size()), m = static_cast<int>(u.size()), p = n + m + 1;
  auto& sensitivity = buffers->sensitivity;
  auto& S = buffers->S;
  auto& K = buffers->K;
  auto& u_dot = buffers->u_dot;
  auto& cost_sensitivity = buffers->cost_sensitivity;
  auto& stage_cost_sensitivity = buffers->stage_cost_sensitivity;
  auto& cost_hessian = buffers->cost_hessian;
  auto& stage_hessian = buffers->stage_hessian;
  auto& x_next = buffers->x_next;
  auto& k = buffers->k;
  // Here and at the end, blocks of fixed sizes (leftCols(n) and the like are runtime-sized,
  // and their loops cost more: docs/performance.md).
  S.setZero(n, p);
  for (int r = 0; r < n; ++r) S(r, r) = 1.0;
  sensitivity = S;
  K.resize(n, p);
  u_dot.setZero(m, p);
  u_dot.middleCols(n, m).setIdentity();
  cost_sensitivity.setZero(p);
  stage_cost_sensitivity.resize(p);
  cost_hessian.setZero(p, p);
  stage_hessian.resize(p, p);
  x_next = x;
  k.resize(n);
  // The models' outputs, preallocated (no-ops once sized).
  SizeDynamicsOutput(n, m, f, fx, fu);
  if (running_cost) SizeRunningCostOutput(n, m, lx, lu, lxx, lux, luu);
  // Whether the models give tangents: asked at their first call, then kept.
  bool dynamics_tangents = true, cost_tangents = true;
  double cost = 0.0;
  const ConstVectorRef uv(u);  // the views of the inputs, built once per stage at most
  for (int i = 0; i < 4; ++i) {
    const ConstVectorRef xi(i == 0 ? x : *stage_x);
    // K_i = h (fx S_i + [0 | fu | 0]) + [0 | 0 | f]; K holds the term in parentheses until the
    // pass over its rows below. At stage 1, S_1 = [I | 0 | 0].
    if (dynamics_tangents) {
      dynamics_tangents = dynamics.EvaluateTangents(xi, uv, p, S.data(), u_dot.data(), f, K.data());
    }
    if (dynamics_tangents) {
      CheckDynamicsOutput(dynamics, f, nullptr, nullptr);
    } else {
      dynamics.Evaluate(xi, uv, f, fx, fu);
      CheckDynamicsOutput(dynamics, f, fx, fu);  // before the fixed-size maps read them
      const Eigen::Map<const MatrixNN> fxm(fx->data(), n, n);
      const Eigen::Map<const MatrixNM> fum(fu->data(), n, m);
      if (i == 0) {
        K.leftCols(n) = fxm;
        K.middleCols(n, m) = fum;
        K.col(n + m).setZero();
      } else {
        // Coefficient-based: at these sizes the blocked general product costs several times
        // more.
        K.noalias() = fxm.lazyProduct(S);
        K.middleCols(n, m) += fum;
      }
    }
    // At stage 1 the first n columns of K are fx(x_k): the stability check's matrix.
    if (i == 0 && !CheckExplicitStability("rk4", kRk4StabilityBound, h, K.template leftCols<N>(n),
                                          x, u, &result->message)) {
      return false;
    }
    const Eigen::Map<const VectorN> fm(f->data(), n);
    double l = 0.0;
    if (running_cost) {
      // The stage's cost sensitivity h dl/dp + [0 | 0 | l], dl/dp = S_i' lx + [0 | lu | 0], and
      // its Hessian along p, D_i' H_i D_i: the step's cost c = h sum b_i l(x_i, u) has the
      // Gauss-Newton Hessian h sum b_i D_i' H_i D_i in (x_k, u_k), exact for a quadratic l on
      // linear dynamics (the stages are then affine in x_k, u_k).
      if (cost_tangents) {
        cost_tangents =
            running_cost->EvaluateTangents(xi, uv, p, S.data(), u_dot.data(), &l,
                                           stage_cost_sensitivity.data(), stage_hessian.data());
      }
      if (!cost_tangents) {
        running_cost->Evaluate(xi, uv, &l, lx, lu, lxx, lux, luu);
        CheckRunningCostOutput(*running_cost, lx, lu, lxx, lux, luu);
        stage_cost_sensitivity.noalias() =
            S.transpose().lazyProduct(Eigen::Map<const VectorN>(lx->data(), n));
        stage_cost_sensitivity.segment(n, m) += *lu;
        HessianAlongDirections<N, M>(*lxx, *lux, *luu, buffers);
      }
      stage_cost_sensitivity *= h;
      stage_cost_sensitivity[n + m] += l;
      cost_sensitivity += kB[i] * stage_cost_sensitivity;
      cost_hessian += (kB[i] * h) * stage_hessian;
    }
    // K_i = h K + [0 | 0 | f]: the sum S(1) += b_i K_i and S_{i+1} = [I | 0 | 0] + a_{i+1} K_i
    // in one pass over K's rows, with h in the coefficients (cheaper than separate
    // assignments: docs/performance.md).
    const double bh = kB[i] * h, ah = i < 3 ? kA[i + 1] * h : 0.0;
    for (int r = 0; r < n; ++r) {
      sensitivity.row(r) += bh * K.row(r);
      sensitivity(r, n + m) += kB[i] * fm[r];
      if (i < 3) {
        S.row(r) = ah * K.row(r);
        S(r, n + m) += kA[i + 1] * fm[r];
        S(r, r) += 1.0;
      }
    }
    k = h * fm;
    x_next += kB[i] * k;
    cost += kB[i] * (h * l);
    if (i < 3) *stage_x = x + kA[i + 1] * k;
  }
  result->x_next = x_next;
  result->cost = cost;
  result->A.resize(n, n);  // no-ops once sized
  result->B.resize(n, m);
  result->F_h.resize(n);
  Eigen::Map<MatrixNN>(result->A.data(), n, n) = sensitivity.template leftCols<N>(n);
  Eigen::Map<MatrixNM>(result->B.data(), n, m) = sensitivity.template middleCols<M>(n, m);
  Eigen::Map<VectorN>(result->F_h.data(), n) = sensitivity.col(n + m);
  if (running_cost) {
    result->cost_x = cost_sensitivity.head(n);
    result->cost_u = cost_sensitivity.segment(n, m);
    result->cost_h = cost_sensitivity[n + m];
    SizeRunningCostOutput(n, m, nullptr, nullptr, &result->cost_xx, &result->cost_ux,
                          &result->cost_uu);
    Eigen::Map<MatrixNN>(result->cost_xx.data(), n, n) =
        cost_hessian.template topLeftCorner<N, N>(n, n);
    Eigen::Map<MatrixMN>(result->cost_ux.data(), m, n) =
        cost_hessian.template block<M, N>(n, 0, m, n);
    Eigen::Map<MatrixMM>(result->cost_uu.data(), m, m) =
        cost_hessian.template block<M, M>(n, n, m, m);
  }
  return true;
}

}  // namespace

struct Rk4Integrator::DynamicBuffers : Rk4Buffers<Eigen::Dynamic, Eigen::Dynamic> {};

bool Rk4Integrator::DoStep(const Dynamics& dynamics, const RunningCost* running_cost,
                           const Vector& x, const Vector& u, double h, StepOutput output,
                           StepResult* result) {
  const int n = static_cast<int>(x.size()), m = static_cast<int>(u.size());
  if (output == StepOutput::kDerivatives) {
    // Fixed-size paths for the project's model sizes (2 x 1: the linear switching system and
    // the pendulum; 8 x 2: brachiation and the coupled pendula).
    if (n == 2 && m == 1) {
      Rk4Buffers<2, 1> buffers;
      return Rk4Derivatives(dynamics, running_cost, x, u, h, &f_, &fx_, &fu_, &lx_, &lu_, &lxx_,
                            &lux_, &luu_, &stage_x_, &buffers, result);
    }
    if (n == 8 && m == 2) {
      Rk4Buffers<8, 2> buffers;
      return Rk4Derivatives(dynamics, running_cost, x, u, h, &f_, &fx_, &fu_, &lx_, &lu_, &lxx_,
                            &lux_, &luu_, &stage_x_, &buffers, result);
    }
    if (!dynamic_buffers_) dynamic_buffers_ = std::make_shared<DynamicBuffers>();
    return Rk4Derivatives(dynamics, running_cost, x, u, h, &f_, &fx_, &fu_, &lx_, &lu_, &lxx_,
                          &lux_, &luu_, &stage_x_, dynamic_buffers_.get(), result);
  }
  // Odeint's classic RK4 tableau, with the step ds = 1 of the normalized step.
  constexpr double kB[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
  constexpr double kA[4] = {0.0, 0.5, 0.5, 1.0};  // stage i starts at x + kA[i] k_{i-1}
  double cost = 0.0;
  result->x_next = x;
  SizeDynamicsOutput(n, m, &f_, nullptr, nullptr);
  const ConstVectorRef uv(u);
  for (int i = 0; i < 4; ++i) {
    const ConstVectorRef xi(i == 0 ? x : stage_x_);
    double l = 0.0;
    dynamics.Evaluate(xi, uv, &f_, nullptr, nullptr);
    CheckDynamicsOutput(dynamics, &f_, nullptr, nullptr);
    if (running_cost) {
      running_cost->Evaluate(xi, uv, &l, nullptr, nullptr, nullptr, nullptr, nullptr);
    }
    k_ = h * f_;
    if (i < 3) stage_k_[i] = k_;
    result->x_next += kB[i] * k_;
    cost += kB[i] * (h * l);
    if (i < 3) stage_x_ = x + kA[i + 1] * k_;
  }
  // A value step has no fx: Hairer's stiffness estimate from the stages it has (Hairer &
  // Wanner II, Sec. IV.2), h rho ~ |k_3 - k_2| / |x_3 - x_2| with x_3 - x_2 = (k_2 - k_1) / 2,
  // for free, decides whether fx is worth evaluating for the exact check. It sees only the
  // modes the stages excite; the linearization checks every accepted step exactly.
  const double excited = (stage_k_[2] - stage_k_[1]).squaredNorm();
  if (excited >
      0.25 * kRk4StabilityBound * kRk4StabilityBound * (stage_k_[1] - stage_k_[0]).squaredNorm()) {
    SizeDynamicsOutput(n, m, &f_, &fx_, &fu_);
    dynamics.Evaluate(ConstVectorRef(x), uv, &f_, &fx_, &fu_);
    CheckDynamicsOutput(dynamics, &f_, &fx_, &fu_);
    if (!CheckExplicitStability("rk4", kRk4StabilityBound, h, fx_, x, u, &result->message)) {
      return false;
    }
  }
  result->cost = cost;
  return true;
}

}  // namespace multiphase
