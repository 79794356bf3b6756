#include "hybrid/box_qp.h"

namespace multiphase {
namespace {

constexpr int kMaxIterations = 100;
constexpr double kArmijo = 0.1;         // sufficient-decrease fraction of the projected step
constexpr double kBacktrack = 0.6;
constexpr double kMinStep = 1e-12;
constexpr double kRelativeImprovement = 1e-14;

Matrix Restrict(const Matrix& H, const Eigen::Array<bool, Eigen::Dynamic, 1>& free) {
  std::vector<int> idx;
  for (int i = 0; i < free.size(); ++i)
    if (free[i]) idx.push_back(i);
  Matrix Hff(idx.size(), idx.size());
  for (size_t a = 0; a < idx.size(); ++a)
    for (size_t b = 0; b < idx.size(); ++b) Hff(a, b) = H(idx[a], idx[b]);
  return Hff;
}

Vector Gather(const Vector& v, const Eigen::Array<bool, Eigen::Dynamic, 1>& free) {
  Vector out(free.count());
  for (int i = 0, a = 0; i < free.size(); ++i)
    if (free[i]) out[a++] = v[i];
  return out;
}

}  // namespace

bool SolveBoxQp(const Matrix& H, const Vector& g, const Vector& lower, const Vector& upper,
                const Vector& x0, BoxQpResult* result) {
  const int n = static_cast<int>(g.size());
  auto value = [&](const Vector& x) { return 0.5 * x.dot(H * x) + g.dot(x); };
  Vector x = x0.cwiseMax(lower).cwiseMin(upper);
  double f = value(x);
  Eigen::Array<bool, Eigen::Dynamic, 1> free(n), previous_free(n);
  bool factored = false;
  result->iterations = 0;
  for (int it = 0; it < kMaxIterations; ++it) {
    result->iterations = it + 1;
    const Vector grad = g + H * x;
    for (int i = 0; i < n; ++i) {
      const bool at_lower = x[i] <= lower[i] && grad[i] > 0;
      const bool at_upper = x[i] >= upper[i] && grad[i] < 0;
      free[i] = !(at_lower || at_upper);
    }
    if (!free.any()) break;
    if (!factored || (free != previous_free).any()) {
      result->free_factor.compute(Restrict(H, free));
      if (result->free_factor.info() != Eigen::Success) return false;
      factored = true;
      previous_free = free;
    }
    const Vector grad_free = Gather(grad, free);
    if (grad_free.norm() < 1e-13 * (1.0 + g.norm())) break;
    // Newton step on the free components, clamped ones held.
    const Vector step_free = -result->free_factor.solve(grad_free);
    Vector direction = Vector::Zero(n);
    for (int i = 0, a = 0; i < n; ++i)
      if (free[i]) direction[i] = step_free[a++];
    const double expected = grad.dot(direction);  // < 0
    double step = 1.0;
    bool accepted = false;
    Vector x_try;
    double f_try = f;
    while (step > kMinStep) {
      x_try = (x + step * direction).cwiseMax(lower).cwiseMin(upper);
      f_try = value(x_try);
      if ((f - f_try) >= -kArmijo * step * expected) {
        accepted = true;
        break;
      }
      step *= kBacktrack;
    }
    if (!accepted) break;
    const double improvement = f - f_try;
    x = x_try;
    f = f_try;
    if (improvement < kRelativeImprovement * (1.0 + std::abs(f))) break;
  }
  // The free set and its factor at the solution, for the gains.
  const Vector grad = g + H * x;
  for (int i = 0; i < n; ++i) {
    free[i] = !((x[i] <= lower[i] && grad[i] > 0) || (x[i] >= upper[i] && grad[i] < 0));
  }
  if (free.any()) {
    result->free_factor.compute(Restrict(H, free));
    if (result->free_factor.info() != Eigen::Success) return false;
  }
  result->x = x;
  result->free = free;
  return true;
}

}  // namespace multiphase
