#include "temporal/durations.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/validation.h"

namespace multiphase {

DurationParametrization::DurationParametrization(FinalTime final_time,
                                                 const Vector& initial_durations,
                                                 const Vector& lower, const Vector& upper)
    : final_time_(final_time) {
  const Eigen::Index n = initial_durations.size();
  if (n == 0) throw std::invalid_argument("initial durations: expected at least one phase");
  lower_ = lower.size() ? lower : Vector::Zero(n);
  upper_ = upper.size() ? upper : Vector::Constant(n, std::numeric_limits<double>::infinity());
  CheckSize("duration lower bounds", lower_.size(), n);
  CheckSize("duration upper bounds", upper_.size(), n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const std::string phase = "phase " + std::to_string(j);
    if (!(lower_[j] >= 0.0) || !std::isfinite(lower_[j])) {
      throw std::invalid_argument(phase + " duration lower bound = " + FormatNumber(lower_[j]) +
                                  ": must be finite and >= 0");
    }
    if (!(upper_[j] > lower_[j])) {
      throw std::invalid_argument(phase + " duration upper bound = " + FormatNumber(upper_[j]) +
                                  ": must be above the lower bound " + FormatNumber(lower_[j]));
    }
    if (!(initial_durations[j] > lower_[j] && initial_durations[j] < upper_[j])) {
      throw std::invalid_argument(phase + " duration = " + FormatNumber(initial_durations[j]) +
                                  ": must lie strictly inside its bounds (" +
                                  FormatNumber(lower_[j]) + ", " + FormatNumber(upper_[j]) + ")");
    }
  }
  if (final_time_ == FinalTime::kFixed) {
    if (upper_.array().isFinite().any()) {
      throw std::invalid_argument(
          "duration upper bounds are not supported with a fixed final time");
    }
    total_ = initial_durations.sum();
    if (!(lower_.sum() < total_)) {
      throw std::invalid_argument("sum of duration lower bounds = " + FormatNumber(lower_.sum()) +
                                  ": must be below the fixed total duration " +
                                  FormatNumber(total_));
    }
  }
}

int DurationParametrization::parameter_count() const {
  return final_time_ == FinalTime::kFree ? phase_count() : phase_count() - 1;
}

Vector DurationParametrization::Parameters(const Vector& tau) const {
  CheckSize("durations", tau.size(), phase_count());
  Vector z(parameter_count());
  if (final_time_ == FinalTime::kFree) {
    for (int j = 0; j < phase_count(); ++j) {
      const double excess = tau[j] - lower_[j];
      if (std::isfinite(upper_[j])) {
        const double fraction = excess / (upper_[j] - lower_[j]);
        z[j] = std::log(fraction / (1.0 - fraction));
      } else {
        z[j] = std::log(excess);
      }
    }
  } else {
    // softmax logits relative to the first phase: z_j = log(w_j / w_0).
    const double w0 = tau[0] - lower_[0];
    for (int j = 1; j < phase_count(); ++j) z[j - 1] = std::log((tau[j] - lower_[j]) / w0);
  }
  return z;
}

Vector ProjectOntoFeasibleDurations(FinalTime final_time, const Vector& lower_in,
                                    const Vector& upper_in, double total, const Vector& y) {
  const Eigen::Index n = y.size();
  const Vector lower = lower_in.size() ? lower_in : Vector::Zero(n);
  const Vector upper =
      upper_in.size() ? upper_in : Vector::Constant(n, std::numeric_limits<double>::infinity());
  CheckSize("lower durations", lower.size(), n);
  CheckSize("upper durations", upper.size(), n);
  if (final_time == FinalTime::kFree) return y.cwiseMax(lower).cwiseMin(upper);
  // Onto {sum = total, tau >= lower}: tau = lower + max(w - theta, 0) with w = y - lower and
  // theta from the sorted w (the simplex projection of Held, Wolfe & Crowder 1974).
  const Vector w = y - lower;
  const double free_total = total - lower.sum();
  std::vector<double> sorted(w.data(), w.data() + w.size());
  std::sort(sorted.rbegin(), sorted.rend());
  double sum = 0.0, theta = 0.0;
  for (size_t i = 0; i < sorted.size(); ++i) {
    sum += sorted[i];
    const double candidate = (sum - free_total) / static_cast<double>(i + 1);
    if (sorted[i] - candidate > 0) theta = candidate;
  }
  return lower + (w.array() - theta).cwiseMax(0.0).matrix();
}

Vector ProjectedGradient(FinalTime final_time, const Vector& lower_in, const Vector& upper_in,
                         const Vector& tau, const Vector& g) {
  const Eigen::Index n = tau.size();
  CheckSize("duration gradient", g.size(), n);
  const Vector lower = lower_in.size() ? lower_in : Vector::Zero(n);
  const Vector upper =
      upper_in.size() ? upper_in : Vector::Constant(n, std::numeric_limits<double>::infinity());
  CheckSize("lower durations", lower.size(), n);
  CheckSize("upper durations", upper.size(), n);
  const auto near = [&](Eigen::Index j) {
    return DurationParametrization::kOnBoundTolerance * (1.0 + std::abs(tau[j]));
  };
  Vector projected = g;
  if (final_time == FinalTime::kFree) {
    for (Eigen::Index j = 0; j < n; ++j) {
      if ((tau[j] <= lower[j] + near(j) && g[j] > 0) || (tau[j] >= upper[j] - near(j) && g[j] < 0))
        projected[j] = 0.0;
    }
    return projected;
  }
  // On sum(dtau) = 0: g minus its mean over the phases not held on their lower bound. Holding a
  // phase (its g_j above the mean: descent would shorten it) lowers the mean, which may hold
  // more; this ends after at most n rounds (the projection onto the tangent cone).
  std::vector<bool> held(n, false);
  double mean = 0.0;
  for (bool changed = true; changed;) {
    changed = false;
    double sum = 0.0;
    int count = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!held[j]) sum += g[j], ++count;
    }
    if (count == 0) break;
    mean = sum / count;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!held[j] && tau[j] <= lower[j] + near(j) && g[j] > mean) held[j] = changed = true;
    }
  }
  for (Eigen::Index j = 0; j < n; ++j) projected[j] = held[j] ? 0.0 : g[j] - mean;
  return projected;
}

Vector DurationParametrization::ProjectedGradient(const Vector& tau, const Vector& g) const {
  CheckSize("durations", tau.size(), phase_count());
  return multiphase::ProjectedGradient(final_time_, lower_, upper_, tau, g);
}

bool DurationParametrization::IsActive(int j, const Vector& tau, const Vector& g) const {
  if (final_time_ == FinalTime::kFixed) return false;
  const double near = kOnBoundTolerance * (1.0 + std::abs(tau[j]));
  return (tau[j] <= lower_[j] + near && g[j] > 0) || (tau[j] >= upper_[j] - near && g[j] < 0);
}

Vector DurationParametrization::Durations(const Vector& z) const {
  CheckSize("duration parameters", z.size(), parameter_count());
  Vector tau(phase_count());
  if (final_time_ == FinalTime::kFree) {
    for (int j = 0; j < phase_count(); ++j) {
      tau[j] = std::isfinite(upper_[j])
                   ? lower_[j] + (upper_[j] - lower_[j]) / (1.0 + std::exp(-z[j]))
                   : lower_[j] + std::exp(z[j]);
    }
  } else {
    Vector logits(phase_count());
    logits << 0.0, z;
    const double shift = logits.maxCoeff();
    const Vector w = (logits.array() - shift).exp();
    tau = lower_ + (total_ - lower_.sum()) * w / w.sum();
  }
  return tau;
}

Matrix DurationParametrization::Jacobian(const Vector& z) const {
  const Vector tau = Durations(z);
  Matrix J = Matrix::Zero(phase_count(), parameter_count());
  if (final_time_ == FinalTime::kFree) {
    for (int j = 0; j < phase_count(); ++j) {
      if (std::isfinite(upper_[j])) {
        const double range = upper_[j] - lower_[j];
        const double s = (tau[j] - lower_[j]) / range;
        J(j, j) = range * s * (1.0 - s);
      } else {
        J(j, j) = tau[j] - lower_[j];
      }
    }
  } else {
    const double free_total = total_ - lower_.sum();
    const Vector p = (tau - lower_) / free_total;  // softmax probabilities
    for (int j = 0; j < phase_count(); ++j) {
      for (int i = 1; i < phase_count(); ++i) {
        J(j, i - 1) = free_total * p[j] * ((i == j ? 1.0 : 0.0) - p[i]);
      }
    }
  }
  return J;
}

Vector ScalingFactors(const Vector& nominal, const Vector& durations) {
  CheckSize("durations", durations.size(), nominal.size());
  return nominal.cwiseQuotient(durations);
}

Vector DurationsFromScaling(const Vector& nominal, const Vector& beta) {
  CheckSize("beta", beta.size(), nominal.size());
  for (Eigen::Index j = 0; j < beta.size(); ++j) {
    CheckPositive("beta[" + std::to_string(j) + "]", beta[j]);
  }
  return nominal.cwiseQuotient(beta);
}

Vector ScalingGradient(const Vector& durations, const Vector& beta, const Vector& gradient_tau) {
  return -durations.cwiseQuotient(beta).cwiseProduct(gradient_tau);
}

}  // namespace multiphase
