// Input checks shared by every library: each throws std::invalid_argument naming the argument,
// the expected and the actual value.
#ifndef MULTIPHASE_CORE_VALIDATION_H_
#define MULTIPHASE_CORE_VALIDATION_H_

#include <string>

#include "core/types.h"

namespace multiphase {

// "what has size 3: expected 2".
void CheckSize(const std::string& what, Eigen::Index actual, Eigen::Index expected);
// "what has size 3x3: expected 2x2".
void CheckSize(const std::string& what, const Eigen::MatrixXd& actual, Eigen::Index rows,
               Eigen::Index cols);
// Throws if any entry is NaN or Inf, naming the first offending index and its value.
void CheckFinite(const std::string& what, const Eigen::Ref<const Eigen::MatrixXd>& value);
void CheckFinite(const std::string& what, double value);
// Throws unless value > 0 (and finite).
void CheckPositive(const std::string& what, double value);

// Formats a double with enough digits to read it back.
std::string FormatNumber(double value);
std::string FormatVector(const Eigen::Ref<const Eigen::VectorXd>& v);

}  // namespace multiphase

#endif  // MULTIPHASE_CORE_VALIDATION_H_
