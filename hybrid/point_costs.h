// Costs on one state: the via-point costs psi_j(x(T_j-)) and the terminal cost phi(x(T_f)) of
// the paper's (12), and a general quadratic running cost.
#ifndef MULTIPHASE_HYBRID_POINT_COSTS_H_
#define MULTIPHASE_HYBRID_POINT_COSTS_H_

#include <array>

#include "integrators/autodiff.h"
#include "integrators/dynamics.h"

namespace multiphase {

class PointCost {
 public:
  virtual ~PointCost() = default;
  virtual int state_size() const = 0;
  // Writes the value; the gradient (exact) and Hessian (may be Gauss-Newton) when not null.
  // As for Dynamics::Evaluate: x a view, outputs preallocated by the caller (n, n x n).
  virtual void Evaluate(const ConstVectorRef& x, double* value, Vector* gradient,
                        Matrix* hessian) const = 0;
};

// (x - target)' Q (x - target), Q symmetric positive semidefinite.
class QuadraticPointCost : public PointCost {
 public:
  // Throws std::invalid_argument on mismatched sizes, an asymmetric or non-finite Q, or a Q
  // with a negative eigenvalue.
  QuadraticPointCost(const Matrix& Q, const Vector& target);
  int state_size() const override { return static_cast<int>(target_.size()); }
  const Matrix& Q() const { return Q_; }
  const Vector& target() const { return target_; }
  void Evaluate(const ConstVectorRef& x, double* value, Vector* gradient,
                Matrix* hessian) const override;

 private:
  Matrix Q_;
  Vector target_;
};

// sum_i w_i r_i(x)^2 from a templated residual functor
//   template <typename T> void operator()(const T* x, T* residual) const;
// exact gradient, Gauss-Newton Hessian 2 J' W J.
template <class Residual, int kStates, int kResiduals>
class WeightedResidualPointCost : public PointCost {
 public:
  using Weights = Eigen::Matrix<double, kResiduals, 1>;
  WeightedResidualPointCost(Residual residual, const Weights& weights)
      : residual_(std::move(residual)), weights_(weights) {
    CheckFinite("point cost weights", weights_);
    if ((weights_.array() < 0).any()) {
      throw std::invalid_argument("point cost weights " + FormatVector(weights_) +
                                  ": must be >= 0");
    }
  }
  int state_size() const override { return kStates; }
  const Residual& residual() const { return residual_; }

  void Evaluate(const ConstVectorRef& x, double* value, Vector* gradient,
                Matrix* hessian) const override {
    Eigen::Matrix<double, kResiduals, 1> r;
    if (gradient == nullptr && hessian == nullptr) {
      residual_(x.data(), r.data());
    } else {
      // Fixed sizes: no heap allocation once the outputs have their size.
      Eigen::Matrix<double, kResiduals, kStates> jacobian;
      EvaluateWithJacobian<kStates, kResiduals>(residual_, x.data(), r.data(), &jacobian);
      const Eigen::Matrix<double, kResiduals, kStates> wj = weights_.asDiagonal() * jacobian;
      if (gradient) *gradient = 2.0 * wj.transpose() * r;
      if (hessian) *hessian = 2.0 * jacobian.transpose().lazyProduct(wj);
    }
    *value = r.dot(weights_.cwiseProduct(r));
  }

 private:
  Residual residual_;
  Weights weights_;
};

// (x - x_ref)' Q (x - x_ref) + (u - u_ref)' R (u - u_ref), Q and R symmetric positive
// semidefinite; exact Hessian.
class QuadraticRunningCost : public RunningCost {
 public:
  // Throws std::invalid_argument on mismatched sizes, an asymmetric or non-finite Q or R, or
  // one with a negative eigenvalue.
  QuadraticRunningCost(const Matrix& Q, const Vector& x_ref, const Matrix& R, const Vector& u_ref);
  int state_size() const override { return static_cast<int>(x_ref_.size()); }
  int control_size() const override { return static_cast<int>(u_ref_.size()); }
  const Matrix& Q() const { return Q_; }
  const Vector& x_ref() const { return x_ref_; }
  const Matrix& R() const { return R_; }
  const Vector& u_ref() const { return u_ref_; }
  void Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, double* l, Vector* lx, Vector* lu,
                Matrix* lxx, Matrix* lux, Matrix* luu) const override;
  // l as Evaluate's (to the bit), l_dot = 2 (X' Q e_x + U' R e_u), l_ddot = 2 (X' Q X + U' R U)
  // for the directions X (n x p) and U (m x p): the rk4 step's stage model without forming
  // D' H D from the full Hessians (zero weights skipped).
  bool EvaluateTangents(const ConstVectorRef& x, const ConstVectorRef& u, int p,
                        const double* x_dot, const double* u_dot, double* l, double* l_dot,
                        double* l_ddot) const override;

 private:
  Matrix Q_, R_;
  Vector x_ref_, u_ref_;
};

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_POINT_COSTS_H_
