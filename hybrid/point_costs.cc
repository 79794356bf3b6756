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
    throw std::invalid_argument(what + " is not symmetric: max |W - W'| = " +
                                FormatNumber(asymmetry));
  }
  // A negative eigenvalue makes J unbounded below (iLQR then runs to J = -1e10 and beyond).
  if (size == 0) return;
  const Vector eigenvalues = Eigen::SelfAdjointEigenSolver<Matrix>(W, Eigen::EigenvaluesOnly)
                                 .eigenvalues();
  const double scale = std::max(1.0, eigenvalues.cwiseAbs().maxCoeff());
  if (eigenvalues.minCoeff() < -1e-12 * scale) {
    throw std::invalid_argument(what + " is not positive semidefinite: smallest eigenvalue " +
                                FormatNumber(eigenvalues.minCoeff()));
  }
}

}  // namespace

QuadraticPointCost::QuadraticPointCost(const Matrix& Q, const Vector& target)
    : Q_(Q), target_(target) {
  CheckFinite("point cost target", target_);
  CheckWeightMatrix("point cost Q", Q_, target_.size());
}

void QuadraticPointCost::Evaluate(const Vector& x, double* value, Vector* gradient,
                                  Matrix* hessian) const {
  const Vector e = x - target_;
  const Vector Qe = Q_ * e;
  *value = e.dot(Qe);
  if (gradient) *gradient = 2.0 * Qe;
  if (hessian) *hessian = 2.0 * Q_;
}

QuadraticRunningCost::QuadraticRunningCost(const Matrix& Q, const Vector& x_ref,
                                           const Matrix& R, const Vector& u_ref)
    : Q_(Q), R_(R), x_ref_(x_ref), u_ref_(u_ref) {
  CheckFinite("running cost x_ref", x_ref_);
  CheckFinite("running cost u_ref", u_ref_);
  CheckWeightMatrix("running cost Q", Q_, x_ref_.size());
  CheckWeightMatrix("running cost R", R_, u_ref_.size());
}

void QuadraticRunningCost::Evaluate(const Vector& x, const Vector& u, double* l, Vector* lx,
                                    Vector* lu, Matrix* lxx, Matrix* lux, Matrix* luu) const {
  const Vector ex = x - x_ref_, eu = u - u_ref_;
  const Vector Qe = Q_ * ex, Re = R_ * eu;
  *l = ex.dot(Qe) + eu.dot(Re);
  if (lx) *lx = 2.0 * Qe;
  if (lu) *lu = 2.0 * Re;
  if (lxx) *lxx = 2.0 * Q_;
  if (lux) lux->setZero(u_ref_.size(), x_ref_.size());
  if (luu) *luu = 2.0 * R_;
}

}  // namespace multiphase
