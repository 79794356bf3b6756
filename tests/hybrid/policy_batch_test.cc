// A batch's keys: in the order added, each once, and each result the run added under its key
// (runs of different lengths tell them apart), whatever the threads.
#include "hybrid/policy_batch.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "tests/hybrid/bounce_problem.h"
#include "tests/test_support.h"

namespace multiphase {
namespace {

TEST(PolicyBatch, FilesEachResultUnderItsKey) {
  // One phase of the bounce, on a system with the bounce alone (the event simulator needs a
  // guard on every transition).
  HybridProblem problem = testing::BounceProblem(1, 20);
  auto system = std::make_shared<HybridSystem>();
  system->AddMode("flight", std::make_shared<testing::VerticalFlight>(testing::kGravity));
  system->AddTransition(problem.system->transitions[1]);
  problem.system = system;
  Trajectory nominal;
  nominal.phases.resize(1);
  nominal.phases[0].x.assign(21, problem.initial_state);
  nominal.phases[0].u.assign(20, Vector::Zero(1));
  const Policy open_loop(problem, nominal, {std::vector<Matrix>(20, Matrix::Zero(1, 2))}, {});

  PolicyBatch batch;
  const std::vector<RunKey> keys = {{"b", "cycle", "run", 1.0},
                                    {"a", "cycle", "run", 1.0},
                                    {"a", "cycle", "run", 0.5},
                                    {"a", "other", "push", 1.0}};
  for (std::size_t i = 0; i < keys.size(); ++i) {
    PolicyRun run;
    run.options.max_time = 0.1 * static_cast<double>(i + 1);
    run.x0 = problem.initial_state;
    run.policy = open_loop;
    batch.Add(keys[i], run);
  }
  EXPECT_EQ(batch.keys(), keys);
  EXPECT_EQ(batch.size(), 4);
  EXPECT_THROW(batch.Add(keys[2], PolicyRun{}), std::invalid_argument);
  EXPECT_THROW(batch.Add({"a", "cycle", "run", NAN}, PolicyRun{}), std::invalid_argument);
  EXPECT_EQ(keys[2].ToString(), "a/cycle/run@0.5");

  for (const int threads : {1, 2}) {
    const PolicyBatchResults results = batch.Simulate(problem.system, threads);
    ASSERT_EQ(results.size(), keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i) {
      EXPECT_NEAR(results.at(keys[i]).final_time, 0.1 * static_cast<double>(i + 1), 1e-12)
          << keys[i].ToString() << ", threads " << threads;
    }
  }
}

}  // namespace
}  // namespace multiphase
