// Derivatives by forward-mode automatic differentiation (ceres::Jet), so that a model is written
// once, templated on its scalar type, and its Jacobians are exact to rounding.
//
// A model functor provides
//   template <typename T> void operator()(const T* x, const T* u, T* xdot) const;
// a residual functor for a running cost provides
//   template <typename T> void operator()(const T* x, const T* u, T* residual) const;
#ifndef MULTIPHASE_INTEGRATORS_AUTODIFF_H_
#define MULTIPHASE_INTEGRATORS_AUTODIFF_H_

#include <ceres/jet.h>

#include <array>
#include <utility>

#include "integrators/dynamics.h"
#include "integrators/validation.h"

namespace multiphase {

// y = g(z) and J = dy/dz for z in R^kInputs, y in R^kOutputs, where g is a functor
// template <typename T> void operator()(const T* z, T* y) const. `jacobian` is a MatrixXd
// (resized if needed: no allocation once it has the size) or a fixed-size kOutputs x kInputs
// matrix.
template <int kInputs, int kOutputs, class Function, class Jacobian>
void EvaluateWithJacobian(const Function& g, const double* z, double* y, Jacobian* jacobian) {
  using Jet = ceres::Jet<double, kInputs>;
  std::array<Jet, kInputs> zj;
  for (int i = 0; i < kInputs; ++i) zj[i] = Jet(z[i], i);
  std::array<Jet, kOutputs> yj;
  g(zj.data(), yj.data());
  jacobian->resize(kOutputs, kInputs);
  for (int i = 0; i < kOutputs; ++i) {
    y[i] = yj[i].a;
    jacobian->row(i) = yj[i].v.transpose();
  }
}

// A fixed-size view of an output, sized first (a no-op once it has the size).
template <int kRows, int kCols, class Dense>
Eigen::Map<Eigen::Matrix<double, kRows, kCols>> FixedOutput(Dense* output) {
  output->resize(kRows, kCols);
  return Eigen::Map<Eigen::Matrix<double, kRows, kCols>>(output->data());
}

// Jets of the inputs (x, u) of a model: x_i seeded in direction i, u_i in direction
// kStates + i. Built from the inputs in place, without a copy of them, each Jet in its place in
// the array (assigning into a default array first would zero every Jet twice).
template <int kStates, int kControls, std::size_t... kIndex>
std::array<ceres::Jet<double, kStates + kControls>, kStates + kControls> SeedJets(
    const double* x, const double* u, std::index_sequence<kIndex...>) {
  using Jet = ceres::Jet<double, kStates + kControls>;
  return {Jet(kIndex < kStates ? x[kIndex] : u[kIndex - kStates], kIndex)...};
}
template <int kStates, int kControls>
std::array<ceres::Jet<double, kStates + kControls>, kStates + kControls> SeedJets(const double* x,
                                                                                  const double* u) {
  return SeedJets<kStates, kControls>(x, u, std::make_index_sequence<kStates + kControls>());
}

// The same along kDirections given directions: x_i's derivatives are row i of the row-major
// x_dot (kStates x kDirections), u_i's row i of u_dot (the layout of EvaluateTangents).
template <int kStates, int kControls, int kDirections, std::size_t... kIndex>
std::array<ceres::Jet<double, kDirections>, kStates + kControls> SeedTangentJets(
    const double* x, const double* u, const double* x_dot, const double* u_dot,
    std::index_sequence<kIndex...>) {
  using Jet = ceres::Jet<double, kDirections>;
  using Row = Eigen::Map<const Eigen::Matrix<double, kDirections, 1>>;
  return {(kIndex < kStates
               ? Jet(x[kIndex], Row(x_dot + kIndex * kDirections))
               : Jet(u[kIndex - kStates], Row(u_dot + (kIndex - kStates) * kDirections)))...};
}

// The one number of directions EvaluateTangents provides: the rk4 step's sensitivities to x, u
// and h (other numbers are left to the Jacobians).
template <int kStates, int kControls>
constexpr int kTangentDirections = kStates + kControls + 1;
template <int kStates, int kControls>
using TangentJet = ceres::Jet<double, kTangentDirections<kStates, kControls>>;

// g(x, u) with its outputs as Jets along the directions of EvaluateTangents (x_dot and u_dot
// row-major, p of them); false, and nothing evaluated, when p is not kTangentDirections.
template <int kStates, int kControls, std::size_t kOutputs, class Function>
bool EvaluateAlongDirections(const Function& g, const ConstVectorRef& x, const ConstVectorRef& u,
                             int p, const double* x_dot, const double* u_dot,
                             std::array<TangentJet<kStates, kControls>, kOutputs>* y) {
  constexpr int kDirections = kTangentDirections<kStates, kControls>;
  if (p != kDirections) return false;
  const auto z = SeedTangentJets<kStates, kControls, kDirections>(
      x.data(), u.data(), x_dot, u_dot, std::make_index_sequence<kStates + kControls>());
  g(z.data(), z.data() + kStates, y->data());
  return true;
}

// Dynamics from a templated model functor: f by a plain call, fx and fu by Jets, written into
// the outputs (no allocation once they have their sizes, as every caller in the library gives
// them).
template <class Model, int kStates, int kControls>
class AutoDiffDynamics : public Dynamics {
 public:
  explicit AutoDiffDynamics(Model model) : model_(std::move(model)) {}
  int state_size() const override { return kStates; }
  int control_size() const override { return kControls; }
  const Model& model() const { return model_; }

  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f, Matrix* fx,
                Matrix* fu) const override {
    f->resize(kStates);  // no-ops for preallocated outputs
    if (fx == nullptr && fu == nullptr) {
      model_(x.data(), u.data(), f->data());
      return;
    }
    const auto z = SeedJets<kStates, kControls>(x.data(), u.data());
    std::array<ceres::Jet<double, kStates + kControls>, kStates> y;
    model_(z.data(), z.data() + kStates, y.data());
    for (int i = 0; i < kStates; ++i) (*f)[i] = y[i].a;
    // Through fixed-size maps of the outputs: unrolled writes, no intermediate Jacobian.
    if (fx != nullptr) {
      fx->resize(kStates, kStates);
      Eigen::Map<Eigen::Matrix<double, kStates, kStates>> fxm(fx->data());
      for (int i = 0; i < kStates; ++i) fxm.row(i) = y[i].v.template head<kStates>().transpose();
    }
    if (fu != nullptr) {
      fu->resize(kStates, kControls);
      Eigen::Map<Eigen::Matrix<double, kStates, kControls>> fum(fu->data());
      for (int i = 0; i < kStates; ++i) fum.row(i) = y[i].v.template tail<kControls>().transpose();
    }
  }

  // The Jets seeded with the directions give f_dot = fx x_dot + fu u_dot directly, for the
  // price of n + m + 1 derivatives instead of n + m, and the caller's product with fx is gone
  // (docs/performance.md).
  bool EvaluateTangents(const ConstVectorRef& x, const ConstVectorRef& u, int p,
                        const double* x_dot, const double* u_dot, Vector* f,
                        double* f_dot) const override {
    constexpr int kDirections = kTangentDirections<kStates, kControls>;
    std::array<TangentJet<kStates, kControls>, kStates> y;
    if (!EvaluateAlongDirections<kStates, kControls>(model_, x, u, p, x_dot, u_dot, &y))
      return false;
    f->resize(kStates);
    for (int i = 0; i < kStates; ++i) {
      (*f)[i] = y[i].a;
      Eigen::Map<Eigen::Matrix<double, kDirections, 1>>(f_dot + i * kDirections) = y[i].v;
    }
    return true;
  }

 private:
  Model model_;
};

// Running cost l = sum_i w_i r_i(x,u)^2 from a templated residual functor. The gradient is
// exact; the Hessian is the Gauss-Newton 2 J' W J (exact when r is affine in (x, u)).
template <class Residual, int kStates, int kControls, int kResiduals>
class WeightedResidualCost : public RunningCost {
 public:
  using Weights = Eigen::Matrix<double, kResiduals, 1>;
  WeightedResidualCost(Residual residual, const Weights& weights)
      : residual_(std::move(residual)), weights_(weights) {
    for (int i = 0; i < kResiduals; ++i) {
      CheckFinite("running cost weight " + std::to_string(i), weights_[i]);
      if (weights_[i] < 0) {
        throw std::invalid_argument("running cost weight " + std::to_string(i) + " = " +
                                    FormatNumber(weights_[i]) + ": must be >= 0");
      }
    }
  }
  int state_size() const override { return kStates; }
  int control_size() const override { return kControls; }

  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, double* l, Vector* lx, Vector* lu,
                Matrix* lxx, Matrix* lux, Matrix* luu) const override {
    Eigen::Matrix<double, kResiduals, 1> r;
    const bool derivatives = lx || lu || lxx || lux || luu;
    if (!derivatives) {
      residual_(x.data(), u.data(), r.data());
      *l = r.dot(weights_.cwiseProduct(r));
      return;
    }
    // Fixed sizes throughout: no heap allocation once the outputs have their size.
    constexpr int kInputs = kStates + kControls;
    const auto z = SeedJets<kStates, kControls>(x.data(), u.data());
    std::array<ceres::Jet<double, kInputs>, kResiduals> rj;
    residual_(z.data(), z.data() + kStates, rj.data());
    Eigen::Matrix<double, kResiduals, kInputs> jacobian;
    for (int i = 0; i < kResiduals; ++i) {
      r[i] = rj[i].a;
      jacobian.row(i) = rj[i].v.transpose();
    }
    *l = r.dot(weights_.cwiseProduct(r));
    const Eigen::Matrix<double, kResiduals, kInputs> wj = weights_.asDiagonal() * jacobian;
    const Eigen::Matrix<double, kInputs, 1> gradient = 2.0 * wj.transpose() * r;
    // Into the outputs through fixed-size maps, each Hessian block by its own coefficient-based
    // product (cheaper than the blocked one at these sizes): unrolled, without the full Hessian
    // and the runtime-sized copies of its blocks.
    const auto jx = jacobian.template leftCols<kStates>();
    const auto ju = jacobian.template rightCols<kControls>();
    const auto wjx = wj.template leftCols<kStates>();
    const auto wju = wj.template rightCols<kControls>();
    if (lx) FixedOutput<kStates, 1>(lx) = gradient.template head<kStates>();
    if (lu) FixedOutput<kControls, 1>(lu) = gradient.template tail<kControls>();
    if (lxx) FixedOutput<kStates, kStates>(lxx) = 2.0 * jx.transpose().lazyProduct(wjx);
    if (lux) FixedOutput<kControls, kStates>(lux) = 2.0 * ju.transpose().lazyProduct(wjx);
    if (luu) FixedOutput<kControls, kControls>(luu) = 2.0 * ju.transpose().lazyProduct(wju);
  }

  // l_dot = 2 r' W dr/dp from the residual's Jets seeded with the directions, and l_ddot the
  // Gauss-Newton 2 (dr/dp)' W dr/dp, as Evaluate's Hessian along them.
  bool EvaluateTangents(const ConstVectorRef& x, const ConstVectorRef& u, int p,
                        const double* x_dot, const double* u_dot, double* l, double* l_dot,
                        double* l_ddot) const override {
    constexpr int kDirections = kTangentDirections<kStates, kControls>;
    std::array<TangentJet<kStates, kControls>, kResiduals> rj;
    if (!EvaluateAlongDirections<kStates, kControls>(residual_, x, u, p, x_dot, u_dot, &rj))
      return false;
    Eigen::Matrix<double, kResiduals, 1> r;
    for (int i = 0; i < kResiduals; ++i) r[i] = rj[i].a;
    *l = r.dot(weights_.cwiseProduct(r));  // as Evaluate's, to the bit
    Eigen::Map<Eigen::Matrix<double, kDirections, 1>> gradient(l_dot);
    gradient = (2.0 * weights_[0] * r[0]) * rj[0].v;
    for (int i = 1; i < kResiduals; ++i) gradient += (2.0 * weights_[i] * r[i]) * rj[i].v;
    if (l_ddot) {
      Eigen::Map<Eigen::Matrix<double, kDirections, kDirections, Eigen::RowMajor>> hessian(l_ddot);
      hessian = (2.0 * weights_[0]) * rj[0].v * rj[0].v.transpose();
      for (int i = 1; i < kResiduals; ++i) {
        hessian.noalias() += (2.0 * weights_[i]) * rj[i].v * rj[i].v.transpose();
      }
    }
    return true;
  }

 private:
  Residual residual_;
  Weights weights_;
};

}  // namespace multiphase

#endif  // MULTIPHASE_INTEGRATORS_AUTODIFF_H_
