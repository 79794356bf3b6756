// The vector and matrix types of every library of the project: dynamic sizes, double.
#ifndef MULTIPHASE_CORE_TYPES_H_
#define MULTIPHASE_CORE_TYPES_H_

#include <Eigen/Dense>

namespace multiphase {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

// A read-only vector argument that binds without a copy to a Vector, a contiguous segment of
// one, a fixed-size vector or a Map of solver memory (a CVODES N_Vector); the model interfaces
// take their inputs as this.
using ConstVectorRef = Eigen::Ref<const Vector>;

}  // namespace multiphase

#endif  // MULTIPHASE_CORE_TYPES_H_
