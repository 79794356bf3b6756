#include "hybrid/worker_pool.h"

#include <stdexcept>
#include <string>

namespace multiphase {

WorkerPool::WorkerPool(int threads) : size_(threads) {
  if (threads < 1) {
    throw std::invalid_argument("WorkerPool threads = " + std::to_string(threads) +
                                ": must be >= 1");
  }
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (auto& worker : workers_) worker.join();
}

void WorkerPool::RunErased(int count, Call call, const void* task) {
  if (count <= 1 || size_ == 1) {
    for (int t = 0; t < count; ++t) call(task, t);
    return;
  }
  if (workers_.empty()) {
    workers_.reserve(size_ - 1);
    for (int i = 1; i < size_; ++i) workers_.emplace_back([this, i] { WorkerLoop(i); });
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    call_ = call;
    task_ = task;
    count_ = count;
    pending_ = count - 1;
    ++generation_;
  }
  start_.notify_all();
  call(task, 0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return pending_ == 0; });
}

void WorkerPool::WorkerLoop(int index) {
  long seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    start_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    if (index >= count_) continue;
    const Call call = call_;
    const void* task = task_;
    lock.unlock();
    call(task, index);
    lock.lock();
    if (--pending_ == 0) done_.notify_one();
  }
}

}  // namespace multiphase
