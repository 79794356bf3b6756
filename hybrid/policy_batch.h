// A batch of policy runs on event-based dynamics, each named by one key: which feedback design,
// on which nominal cycle, in which scenario, at which scale. A study adds its runs, the batch
// runs them on threads (SimulatePolicies) and hands the results back by key, so that no study
// keeps its own nest of maps or its own order of runs.
#ifndef MULTIPHASE_HYBRID_POLICY_BATCH_H_
#define MULTIPHASE_HYBRID_POLICY_BATCH_H_

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "hybrid/event_simulator.h"

namespace multiphase {

struct RunKey {
  std::string design;    // the feedback design (e.g. "one_cycle")
  std::string nominal;   // the nominal cycle it was designed on (e.g. "complete_timeopt")
  std::string scenario;  // what the run does (e.g. "multicycle", "push")
  double scale = 1.0;    // the scenario's scale (e.g. of the feedback, or of the pushes)

  bool operator<(const RunKey& other) const;
  bool operator==(const RunKey& other) const;
  std::string ToString() const;  // "design/nominal/scenario@scale"
};

using PolicyBatchResults = std::map<RunKey, SimulationResult>;

class PolicyBatch {
 public:
  // Adds a run. Throws std::invalid_argument on a key already in the batch or a scale that is
  // not finite.
  void Add(const RunKey& key, PolicyRun run);

  // The keys in the order they were added (the order the runs start in).
  const std::vector<RunKey>& keys() const { return keys_; }
  int size() const { return static_cast<int>(keys_.size()); }

  // Runs every run on `system`, `threads` at a time (SimulatePolicies: each run as it would run
  // alone, whatever the threads); the results by key.
  PolicyBatchResults Simulate(const std::shared_ptr<const HybridSystem>& system, int threads) const;

 private:
  std::vector<RunKey> keys_;
  std::vector<PolicyRun> runs_;
};

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_POLICY_BATCH_H_
