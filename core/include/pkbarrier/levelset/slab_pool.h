// A fixed set of std::threads that runs "for each slab" jobs for the level-set solver.
//
// Determinism: work is split into slabs by the caller, independently of the thread count;
// a slab's result must depend only on its index (per-slab reductions are stored by slab and
// combined by the caller in slab order). Which thread runs a slab varies, so 1 and N threads
// give bit-identical results.
//
// Ownership: the pool owns its threads (joined in the destructor). Run() must be called
// from one thread at a time (the owner); the job runs on the caller and threads()−1 workers.
// The job must not throw (an exception in a worker would terminate the program).
#ifndef PKBARRIER_LEVELSET_SLAB_POOL_H_
#define PKBARRIER_LEVELSET_SLAB_POOL_H_

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace pkbarrier::levelset {

class SlabPool {
 public:
  // job(slab, thread): thread in [0, threads()) selects per-thread scratch.
  using Job = std::function<void(std::size_t slab, int thread)>;

  // threads ≥ 1 (throws std::invalid_argument otherwise); 1 runs everything on the caller.
  explicit SlabPool(int threads);
  ~SlabPool();
  SlabPool(const SlabPool&) = delete;
  SlabPool& operator=(const SlabPool&) = delete;

  int threads() const { return threads_; }
  // Runs job for every slab in [0, slabs) and returns when all are done. Allocates nothing.
  void Run(std::size_t slabs, const Job& job);

 private:
  void Work(int thread);
  void Drain(int thread);

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const Job* job_ = nullptr;
  std::size_t slabs_ = 0;
  std::atomic<std::size_t> next_{0};
  unsigned long generation_ = 0;
  int busy_ = 0;
  bool stop_ = false;
};

}  // namespace pkbarrier::levelset

#endif  // PKBARRIER_LEVELSET_SLAB_POOL_H_
