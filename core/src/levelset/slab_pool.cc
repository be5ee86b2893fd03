#include "pkbarrier/levelset/slab_pool.h"

#include <stdexcept>
#include <string>

namespace pkbarrier::levelset {

SlabPool::SlabPool(int threads) : threads_(threads) {
  if (threads < 1) throw std::invalid_argument("SlabPool: threads must be >= 1 (got " + std::to_string(threads) + ")");
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { Work(t); });
}

SlabPool::~SlabPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& w : workers_) w.join();
}

void SlabPool::Drain(int thread) {
  for (;;) {
    const std::size_t slab = next_.fetch_add(1, std::memory_order_relaxed);
    if (slab >= slabs_) return;
    (*job_)(slab, thread);
  }
}

void SlabPool::Work(int thread) {
  unsigned long seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    Drain(thread);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--busy_ == 0) done_.notify_one();
    }
  }
}

void SlabPool::Run(std::size_t slabs, const Job& job) {
  if (workers_.empty()) {
    for (std::size_t s = 0; s < slabs; ++s) job(s, 0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &job;
    slabs_ = slabs;
    next_.store(0, std::memory_order_relaxed);
    busy_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  start_.notify_all();
  Drain(0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [&] { return busy_ == 0; });
  job_ = nullptr;
}

}  // namespace pkbarrier::levelset
