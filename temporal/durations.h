// Phase durations as optimization variables.
//
// The paper's temporal scaling factors (27): with nominal durations tau0_j, beta_j scales the
// step, h_j = h0_j / beta_j, so tau_j = tau0_j / beta_j and dJ/dbeta_j = -(tau_j / beta_j)
// dJ/dtau_j.
//
// For the Ceres refinement, an unconstrained parametrization z of tau:
//   free final time:   tau_j = lo_j + exp(z_j)                         (lower bound only)
//                      tau_j = lo_j + (hi_j - lo_j) / (1 + exp(-z_j))  (both bounds)
//   fixed final time:  tau = lo + (T - sum lo) softmax([0, z])         (K free parameters;
//                      the first phase's logit is held at 0 to remove the redundant direction)
// lo_j defaults to 0 (durations must stay positive) and hi_j to +inf.
#ifndef MULTIPHASE_TEMPORAL_DURATIONS_H_
#define MULTIPHASE_TEMPORAL_DURATIONS_H_

#include "core/types.h"

namespace multiphase {

enum class FinalTime {
  kFree,   // switch instants and T_f all free (the paper)
  kFixed,  // T_f fixed, switch instants free (the switched-systems literature)
};

class DurationParametrization {
 public:
  // lower/upper: per phase, or empty for (0, +inf). Throws std::invalid_argument on sizes,
  // lower < 0, lower >= upper, initial durations outside (lower, upper), or, for a fixed final
  // time, finite upper bounds (not supported) or sum(lower) >= T_f.
  DurationParametrization(FinalTime final_time, const Vector& initial_durations,
                          const Vector& lower = Vector(), const Vector& upper = Vector());

  int phase_count() const { return static_cast<int>(lower_.size()); }
  int parameter_count() const;
  FinalTime final_time() const { return final_time_; }
  double total_duration() const { return total_; }

  const Vector& lower() const { return lower_; }
  const Vector& upper() const { return upper_; }

  // The projected gradient, in the gradient's own units (J per second): g with the components
  // that push into a bound the duration sits on removed (set to 0), and for a fixed final time
  // projected onto sum(dtau) = 0 over the other phases (g_j minus their mean; a phase on its
  // lower bound whose g_j exceeds that mean is removed). Zero exactly at a first-order optimum,
  // on a bound or inside; inside and with a free final time it is g itself. "On a bound" is
  // within kOnBoundTolerance (1 + tau_j). (Not L-BFGS-B's tau - P(tau - g): that is a step in
  // seconds, at most the distance to the bound, whatever the size of g.)
  Vector ProjectedGradient(const Vector& durations, const Vector& gradient) const;
  // Whether duration j sits on one of its bounds (within kOnBoundTolerance (1 + tau_j)) with
  // the gradient pushing into it: such a duration stays put in a Newton step. Always false
  // for a fixed final time.
  static constexpr double kOnBoundTolerance = 1e-8;
  bool IsActive(int j, const Vector& durations, const Vector& gradient) const;

  Vector Parameters(const Vector& durations) const;  // z(tau)
  Vector Durations(const Vector& parameters) const;  // tau(z)
  Matrix Jacobian(const Vector& parameters) const;   // dtau/dz (phases x parameters)

 private:
  FinalTime final_time_;
  Vector lower_, upper_;
  double total_ = 0.0;  // T_f - T_0 for a fixed final time
};

// The closest point to y in the feasible durations: the box [lower, upper] (empty: [0, inf)),
// and for a fixed final time also sum(tau) = total.
Vector ProjectOntoFeasibleDurations(FinalTime final_time, const Vector& lower, const Vector& upper,
                                    double total, const Vector& y);
// The projected gradient of the member function for any durations in the closed feasible set
// (on a bound too); lower/upper per phase or empty, total = sum(durations) for a fixed final time.
Vector ProjectedGradient(FinalTime final_time, const Vector& lower, const Vector& upper,
                         const Vector& durations, const Vector& gradient);

// beta_j = tau0_j / tau_j and back; the gradient in beta from the gradient in tau.
Vector ScalingFactors(const Vector& nominal_durations, const Vector& durations);
Vector DurationsFromScaling(const Vector& nominal_durations, const Vector& beta);
Vector ScalingGradient(const Vector& durations, const Vector& beta, const Vector& gradient_tau);

}  // namespace multiphase

#endif  // MULTIPHASE_TEMPORAL_DURATIONS_H_
