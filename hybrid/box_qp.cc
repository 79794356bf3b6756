#include "hybrid/box_qp.h"

namespace multiphase {
namespace {

constexpr int kMaxIterations = 100;
constexpr double kArmijo = 0.1;  // sufficient-decrease fraction of the projected step
constexpr double kBacktrack = 0.6;
constexpr double kMinStep = 1e-12;
constexpr double kRelativeImprovement = 1e-14;

double Value(const Matrix& H, const Vector& g, const Vector& x, Vector* Hx) {
  Hx->noalias() = H * x;
  return 0.5 * x.dot(*Hx) + g.dot(x);
}

}  // namespace

bool FreeSetFactor::Compute(const Matrix& H, const FreeSet& free) {
  free_ = free;
  any_free_ = free.any();
  if (!any_free_) return true;
  restricted_ = H;
  for (Eigen::Index i = 0; i < free.size(); ++i) {
    if (free[i]) continue;
    restricted_.row(i).setZero();
    restricted_.col(i).setZero();
    restricted_(i, i) = 1.0;
  }
  factor_.compute(restricted_);
  return factor_.info() == Eigen::Success;
}

void FreeSetFactor::Mask(const Vector& v, Vector* out) const {
  *out = v;
  for (Eigen::Index i = 0; i < free_.size(); ++i)
    if (!free_[i]) (*out)[i] = 0.0;
}

void FreeSetFactor::Solve(const Vector& b, Vector* x) {
  if (!any_free_) {
    x->setZero(b.size());
    return;
  }
  Mask(b, &masked_vector_);
  *x = factor_.solve(masked_vector_);
}

void FreeSetFactor::Solve(const Matrix& b, Matrix* x) {
  if (!any_free_) {
    x->setZero(b.rows(), b.cols());
    return;
  }
  masked_ = b;
  for (Eigen::Index i = 0; i < free_.size(); ++i)
    if (!free_[i]) masked_.row(i).setZero();
  *x = factor_.solve(masked_);
}

bool SolveBoxQp(const Matrix& H, const Vector& g, const Vector& lower, const Vector& upper,
                const Vector& x0, BoxQpResult* result) {
  const int n = static_cast<int>(g.size());
  BoxQpResult& r = *result;
  Vector& x = r.x;
  x = x0.cwiseMax(lower).cwiseMin(upper);
  double f = Value(H, g, x, &r.Hx);
  auto& free = r.free;
  free.resize(n);
  bool factored = false;
  r.iterations = 0;
  for (int it = 0; it < kMaxIterations; ++it) {
    r.iterations = it + 1;
    r.grad = g;
    r.grad.noalias() += H * x;
    for (int i = 0; i < n; ++i) {
      const bool at_lower = x[i] <= lower[i] && r.grad[i] > 0;
      const bool at_upper = x[i] >= upper[i] && r.grad[i] < 0;
      free[i] = !(at_lower || at_upper);
    }
    if (!free.any()) break;
    if (!factored || (free != r.free_factor.free()).any()) {
      if (!r.free_factor.Compute(H, free)) return false;
      factored = true;
    }
    r.free_factor.Mask(r.grad, &r.rhs);
    if (r.rhs.norm() < 1e-13 * (1.0 + g.norm())) break;
    // Newton step on the free components, clamped ones held.
    r.free_factor.Solve(r.rhs, &r.direction);
    r.direction = -r.direction;
    const double expected = r.grad.dot(r.direction);  // < 0
    double step = 1.0;
    bool accepted = false;
    double f_try = f;
    while (step > kMinStep) {
      r.x_try = (x + step * r.direction).cwiseMax(lower).cwiseMin(upper);
      f_try = Value(H, g, r.x_try, &r.Hx);
      if ((f - f_try) >= -kArmijo * step * expected) {
        accepted = true;
        break;
      }
      step *= kBacktrack;
    }
    if (!accepted) break;
    const double improvement = f - f_try;
    x.swap(r.x_try);
    f = f_try;
    if (improvement < kRelativeImprovement * (1.0 + std::abs(f))) break;
  }
  // The free set and its factor at the solution, for the gains.
  r.grad = g;
  r.grad.noalias() += H * x;
  for (int i = 0; i < n; ++i) {
    free[i] = !((x[i] <= lower[i] && r.grad[i] > 0) || (x[i] >= upper[i] && r.grad[i] < 0));
  }
  return r.free_factor.Compute(H, free);
}

}  // namespace multiphase
