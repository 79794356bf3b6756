#include "integrators/linear_dynamics.h"

#include <stdexcept>
#include <string>

#include "core/validation.h"

namespace multiphase {

LinearDynamics::LinearDynamics(const Matrix& A, const Matrix& B, const Vector& c)
    : A_(A), B_(B), c_(c) {
  if (A_.rows() < 1) {
    throw std::invalid_argument("LinearDynamics: A has size " + std::to_string(A_.rows()) + "x" +
                                std::to_string(A_.cols()) + ": expected n x n with n >= 1");
  }
  const Eigen::Index n = A_.rows();
  CheckSize("LinearDynamics: A", A_, n, n);
  if (B_.rows() != n) CheckSize("LinearDynamics: B", B_, n, B_.cols());
  CheckSize("LinearDynamics: c", c_.size(), n);
  CheckFinite("LinearDynamics: A", A_);
  CheckFinite("LinearDynamics: B", B_);
  CheckFinite("LinearDynamics: c", c_);
}

void LinearDynamics::Evaluate(const ConstVectorRef& x, const ConstVectorRef& u, Vector* f,
                              Matrix* fx, Matrix* fu) const {
  SizeDynamicsOutput(A_.rows(), B_.cols(), f, fx, fu);
  f->noalias() = A_ * x;
  if (B_.cols() > 0) f->noalias() += B_ * u;
  *f += c_;
  if (fx) *fx = A_;
  if (fu) *fu = B_;
}

bool LinearDynamics::EvaluateTangents(const ConstVectorRef& x, const ConstVectorRef& u, int p,
                                      const double* x_dot, const double* u_dot, Vector* f,
                                      double* f_dot) const {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Index n = A_.rows(), m = B_.cols();
  Evaluate(x, u, f, nullptr, nullptr);
  Eigen::Map<RowMajor> out(f_dot, n, p);
  out.noalias() = A_ * Eigen::Map<const RowMajor>(x_dot, n, p);
  if (m > 0) out.noalias() += B_ * Eigen::Map<const RowMajor>(u_dot, m, p);
  return true;
}

}  // namespace multiphase
