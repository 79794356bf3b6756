#include "hybrid/box_qp.h"

namespace multiphase {
namespace {

constexpr int kMaxIterations = 100;
constexpr double kArmijo = 0.1;  // sufficient-decrease fraction of the projected step
constexpr double kBacktrack = 0.6;
constexpr double kMinStep = 1e-12;
constexpr double kRelativeImprovement = 1e-14;

// H on the free set, embedded with the identity on the clamped components.
void Restrict(const Matrix& H, const Eigen::Array<bool, Eigen::Dynamic, 1>& free, Matrix* Hff) {
  *Hff = H;
  for (Eigen::Index i = 0; i < free.size(); ++i) {
    if (free[i]) continue;
    Hff->row(i).setZero();
    Hff->col(i).setZero();
    (*Hff)(i, i) = 1.0;
  }
}

// v with the clamped components zeroed.
void Mask(const Vector& v, const Eigen::Array<bool, Eigen::Dynamic, 1>& free, Vector* out) {
  *out = v;
  for (Eigen::Index i = 0; i < free.size(); ++i)
    if (!free[i]) (*out)[i] = 0.0;
}

double Value(const Matrix& H, const Vector& g, const Vector& x, Vector* Hx) {
  Hx->noalias() = H * x;
  return 0.5 * x.dot(*Hx) + g.dot(x);
}

}  // namespace

void ZeroClampedRows(const Eigen::Array<bool, Eigen::Dynamic, 1>& free, Matrix* b) {
  for (Eigen::Index i = 0; i < free.size(); ++i)
    if (!free[i]) b->row(i).setZero();
}

bool SolveBoxQp(const Matrix& H, const Vector& g, const Vector& lower, const Vector& upper,
                const Vector& x0, BoxQpResult* result) {
  const int n = static_cast<int>(g.size());
  BoxQpResult& r = *result;
  Vector& x = r.x;
  x = x0.cwiseMax(lower).cwiseMin(upper);
  double f = Value(H, g, x, &r.Hx);
  auto& free = r.free;
  auto& previous_free = r.previous_free;
  free.resize(n);
  previous_free.resize(n);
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
    if (!factored || (free != previous_free).any()) {
      Restrict(H, free, &r.free_hessian);
      r.free_factor.compute(r.free_hessian);
      if (r.free_factor.info() != Eigen::Success) return false;
      factored = true;
      previous_free = free;
    }
    Mask(r.grad, free, &r.rhs);
    if (r.rhs.norm() < 1e-13 * (1.0 + g.norm())) break;
    // Newton step on the free components, clamped ones held (their rows of rhs are zero).
    r.direction = r.free_factor.solve(r.rhs);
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
  if (free.any()) {
    Restrict(H, free, &r.free_hessian);
    r.free_factor.compute(r.free_hessian);
    if (r.free_factor.info() != Eigen::Success) return false;
  }
  return true;
}

}  // namespace multiphase
