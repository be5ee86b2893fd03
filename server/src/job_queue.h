// The queue between the HTTP threads and the numerical workers. A small interface so a
// later step can put a persistent/distributed queue behind it.
#ifndef PKBARRIER_SERVER_JOB_QUEUE_H_
#define PKBARRIER_SERVER_JOB_QUEUE_H_

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace pkbarrier::server {

// A job is the id of a queued operation. Implementations are thread-safe.
class JobQueue {
 public:
  virtual ~JobQueue() = default;
  // All or nothing: false (nothing queued) when the jobs do not all fit, or after Close().
  virtual bool TryPush(const std::vector<std::string>& jobs) = 0;
  // Jobs accepted before a restart (store/operation_journal.h): queued whatever the
  // capacity, since they were accepted once. False after Close().
  virtual bool Requeue(const std::vector<std::string>& jobs) = 0;
  // Blocks until a job is available (FIFO) or the queue is closed and empty (nullopt).
  virtual std::optional<std::string> Pop() = 0;
  // Wakes every Pop(); later TryPush() fail. Queued jobs are still handed out.
  virtual void Close() = 0;
  virtual std::size_t Size() const = 0;
  virtual std::size_t Capacity() const = 0;
};

// Bounded in-memory FIFO.
class InMemoryJobQueue : public JobQueue {
 public:
  explicit InMemoryJobQueue(std::size_t capacity) : capacity_(capacity) {}
  bool TryPush(const std::vector<std::string>& jobs) override;
  bool Requeue(const std::vector<std::string>& jobs) override;
  std::optional<std::string> Pop() override;
  void Close() override;
  std::size_t Size() const override;
  std::size_t Capacity() const override { return capacity_; }

 private:
  const std::size_t capacity_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::string> jobs_;
  bool closed_ = false;
};

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_JOB_QUEUE_H_
