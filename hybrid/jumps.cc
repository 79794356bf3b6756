#include "hybrid/jumps.h"

namespace multiphase {

AffineJump::AffineJump(const Matrix& Gamma, const Vector& gamma) : Gamma_(Gamma), gamma_(gamma) {
  CheckSize("jump offset gamma", gamma_.size(), Gamma_.rows());
  CheckFinite("jump matrix Gamma", Gamma_);
  CheckFinite("jump offset gamma", gamma_);
}

AffineJump AffineJump::Identity(int n) {
  return AffineJump(Matrix::Identity(n, n), Vector::Zero(n));
}

void AffineJump::Evaluate(const ConstVectorRef& x_minus, Vector* x_plus, Matrix* jacobian) const {
  // x_plus may hold x_minus itself (a jump in place): then through a temporary.
  const bool overlap = x_plus->data() < x_minus.data() + x_minus.size() &&
                       x_minus.data() < x_plus->data() + x_plus->size();
  if (overlap) {
    *x_plus = Gamma_ * x_minus + gamma_;
  } else {  // In place: no temporary (rollouts jump at every switch).
    x_plus->resize(Gamma_.rows());
    x_plus->noalias() = Gamma_ * x_minus;
    *x_plus += gamma_;
  }
  if (jacobian) *jacobian = Gamma_;
}

}  // namespace multiphase
