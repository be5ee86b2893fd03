#include "job_queue.h"

namespace pkbarrier::server {

bool InMemoryJobQueue::TryPush(const std::vector<std::string>& jobs) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (closed_ || jobs_.size() + jobs.size() > capacity_) return false;
    for (const std::string& j : jobs) jobs_.push_back(j);
  }
  cv_.notify_all();
  return true;
}

bool InMemoryJobQueue::Requeue(const std::vector<std::string>& jobs) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (closed_) return false;
    for (const std::string& j : jobs) jobs_.push_back(j);
  }
  cv_.notify_all();
  return true;
}

std::optional<std::string> InMemoryJobQueue::Pop() {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return closed_ || !jobs_.empty(); });
  if (jobs_.empty()) return std::nullopt;
  std::string job = std::move(jobs_.front());
  jobs_.pop_front();
  return job;
}

void InMemoryJobQueue::Close() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
  }
  cv_.notify_all();
}

std::size_t InMemoryJobQueue::Size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return jobs_.size();
}

}  // namespace pkbarrier::server
