#include "hybrid/point_costs.h"

#include <algorithm>
#include <stdexcept>

namespace multiphase {
namespace {

void CheckWeightMatrix(const std::string& what, const Matrix& W, Eigen::Index size) {
  CheckSize(what + " rows", W.rows(), size);
  CheckSize(what + " columns", W.cols(), size);
  CheckFinite(what, W);
  const double asymmetry = (W - W.transpose()).cwiseAbs().maxCoeff();
  if (asymmetry > 1e-12 * (1.0 + W.cwiseAbs().maxCoeff())) {
    throw std::invalid_argument(what +
                                " is not symmetric: max |W - W'| = " + FormatNumber(asymmetry));
  }
  // A negative eigenvalue makes J unbounded below (iLQR then runs to J = -1e10 and beyond).
  if (size == 0) return;
  const Vector eigenvalues =
      Eigen::SelfAdjointEigenSolver<Matrix>(W, Eigen::EigenvaluesOnly).eigenvalues();
  const double scale = std::max(1.0, eigenvalues.cwiseAbs().maxCoeff());
  if (eigenvalues.minCoeff() < -1e-12 * scale) {
    throw std::invalid_argument(what + " is not positive semidefinite: smallest eigenvalue " +
                                FormatNumber(eigenvalues.minCoeff()));
  }
}

// e' W e with e = v - ref, W e into We when not null, and along the directions V (n x p,
// row-major; p = 0: none) l_dot += 2 V' W e; by loops over the (small) sizes so that no
// temporary is allocated (the costs run on every step of every rollout).
double QuadraticForm(const Matrix& W, const ConstVectorRef& v, const Vector& ref, Vector* We,
                     int p = 0, const double* V = nullptr, double* l_dot = nullptr) {
  const Eigen::Index n = v.size();
  double value = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    double row = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) row += W(i, j) * (v[j] - ref[j]);
    value += (v[i] - ref[i]) * row;
    if (We) (*We)[i] = row;
    for (int k = 0; k < p; ++k) l_dot[k] += 2.0 * row * V[i * p + k];
  }
  return value;
}

// QuadraticForm with its tangents, and l_ddot += 2 V' W V (p x p, row-major, when not null).
double AddQuadraticTangents(const Matrix& W, const ConstVectorRef& v, const Vector& ref, int p,
                            const double* V, double* l_dot, double* l_ddot) {
  const Eigen::Index n = v.size();
  const double value = QuadraticForm(W, v, ref, nullptr, p, V, l_dot);
  if (l_ddot) {
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) {
        const double w = 2.0 * W(i, j);
        if (w == 0.0) continue;
        for (int a = 0; a < p; ++a) {
          const double wa = w * V[i * p + a];
          if (wa == 0.0) continue;
          for (int b = 0; b < p; ++b) l_ddot[a * p + b] += wa * V[j * p + b];
        }
      }
    }
  }
  return value;
}

}  // namespace

QuadraticPointCost::QuadraticPointCost(const Matrix& Q, const Vector& target)
    : Q_(Q), target_(target) {
  CheckFinite("point cost target", target_);
  CheckWeightMatrix("point cost Q", Q_, target_.size());
}

void QuadraticPointCost::Evaluate(const ConstVectorRef& x, double* value, Vector* gradient,
                                  Matrix* hessian) const {
  if (gradient) {
    gradient->resize(target_.size());
    *value = QuadraticForm(Q_, x, target_, gradient);
    *gradient *= 2.0;
  } else {
    *value = QuadraticForm(Q_, x, target_, nullptr);
  }
  if (hessian) *hessian = 2.0 * Q_;
}

QuadraticRunningCost::QuadraticRunningCost(const Matrix& Q, const Vector& x_ref, const Matrix& R,
                                           const Vector& u_ref)
    : Q_(Q), R_(R), x_ref_(x_ref), u_ref_(u_ref) {
  CheckFinite("running cost x_ref", x_ref_);
  CheckFinite("running cost u_ref", u_ref_);
  CheckWeightMatrix("running cost Q", Q_, x_ref_.size());
  CheckWeightMatrix("running cost R", R_, u_ref_.size());
}

void QuadraticRunningCost::Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, double* l,
                                    Vector* lx, Vector* lu, Matrix* lxx, Matrix* lux,
                                    Matrix* luu) const {
  if (lx) lx->resize(x_ref_.size());
  if (lu) lu->resize(u_ref_.size());
  *l = QuadraticForm(Q_, x, x_ref_, lx) + QuadraticForm(R_, u, u_ref_, lu);
  if (lx) *lx *= 2.0;
  if (lu) *lu *= 2.0;
  if (lxx) *lxx = 2.0 * Q_;
  if (lux) lux->setZero(u_ref_.size(), x_ref_.size());
  if (luu) *luu = 2.0 * R_;
}

bool QuadraticRunningCost::EvaluateTangents(const ConstVectorRef& x, const ConstVectorRef& u, int p,
                                            const double* x_dot, const double* u_dot, double* l,
                                            double* l_dot, double* l_ddot) const {
  std::fill(l_dot, l_dot + p, 0.0);
  if (l_ddot) std::fill(l_ddot, l_ddot + p * p, 0.0);
  const double state = AddQuadraticTangents(Q_, x, x_ref_, p, x_dot, l_dot, l_ddot);
  *l = state + AddQuadraticTangents(R_, u, u_ref_, p, u_dot, l_dot, l_ddot);
  return true;
}

}  // namespace multiphase
