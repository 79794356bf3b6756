#include "hybrid/policy_batch.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "core/validation.h"

namespace multiphase {

bool RunKey::operator<(const RunKey& other) const {
  return std::tie(design, nominal, scenario, scale) <
         std::tie(other.design, other.nominal, other.scenario, other.scale);
}

bool RunKey::operator==(const RunKey& other) const {
  return std::tie(design, nominal, scenario, scale) ==
         std::tie(other.design, other.nominal, other.scenario, other.scale);
}

std::string RunKey::ToString() const {
  return design + "/" + nominal + "/" + scenario + "@" + FormatNumber(scale);
}

void PolicyBatch::Add(const RunKey& key, PolicyRun run) {
  if (!std::isfinite(key.scale)) {
    throw std::invalid_argument("PolicyBatch: run " + key.ToString() + ": scale must be finite");
  }
  if (std::find(keys_.begin(), keys_.end(), key) != keys_.end()) {
    throw std::invalid_argument("PolicyBatch: run " + key.ToString() +
                                " is already in the batch: expected each key once");
  }
  keys_.push_back(key);
  runs_.push_back(std::move(run));
}

PolicyBatchResults PolicyBatch::Simulate(const std::shared_ptr<const HybridSystem>& system,
                                         int threads) const {
  std::vector<SimulationResult> results = SimulatePolicies(system, runs_, threads);
  PolicyBatchResults by_key;
  for (std::size_t i = 0; i < results.size(); ++i) by_key[keys_[i]] = std::move(results[i]);
  return by_key;
}

}  // namespace multiphase
