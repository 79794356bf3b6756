#include "models/linear_switching.h"

#include <cmath>

namespace multiphase {

Vector LinearOscillatorFlow(double stiffness, const Vector& x0, double u, double t) {
  CheckPositive("stiffness", stiffness);
  CheckSize("x0", x0.size(), 2);
  const double w = std::sqrt(stiffness);
  const double offset = u / stiffness;  // the equilibrium under constant u
  const double c = std::cos(w * t), s = std::sin(w * t);
  Vector x(2);
  x[0] = offset + (x0[0] - offset) * c + x0[1] / w * s;
  x[1] = -(x0[0] - offset) * w * s + x0[1] * c;
  return x;
}

}  // namespace multiphase
