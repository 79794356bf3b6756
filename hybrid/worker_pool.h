// A fixed set of worker threads, started at the first parallel loop and reused by every later
// one (the linearization of each iLQR iteration), so that a loop costs a wake-up and a join
// instead of thread creation. Until then the process has no thread of the pool: a pool that
// is never needed costs nothing (glibc's malloc, for one, stays on its single-thread path).
// Run() blocks until every share is done; it is not reentrant and must be called from one
// thread at a time (each TrajectoryEvaluator owns its pool).
#ifndef MULTIPHASE_HYBRID_WORKER_POOL_H_
#define MULTIPHASE_HYBRID_WORKER_POOL_H_

#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace multiphase {

class WorkerPool {
 public:
  // threads >= 1: the calling thread and threads - 1 workers.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return size_; }

  // Calls task(t) for t = 0..count-1 (count <= size()), share 0 on the calling thread, and
  // returns when all have returned. task must not throw. No allocation after the first call
  // with count > 1 (which starts the workers).
  template <class Task>
  void Run(int count, const Task& task) {
    RunErased(
        count, [](const void* f, int t) { (*static_cast<const Task*>(f))(t); }, &task);
  }

 private:
  using Call = void (*)(const void*, int);
  void RunErased(int count, Call call, const void* task);
  void WorkerLoop(int index);

  int size_;
  std::vector<std::thread> workers_;  // started by the first RunErased with count > 1
  std::mutex mutex_;
  std::condition_variable start_, done_;
  Call call_ = nullptr;
  const void* task_ = nullptr;
  int count_ = 0;
  int pending_ = 0;
  long generation_ = 0;
  bool stop_ = false;
};

}  // namespace multiphase

#endif  // MULTIPHASE_HYBRID_WORKER_POOL_H_
