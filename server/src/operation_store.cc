#include "operation_store.h"

namespace pkbarrier::server {

void InMemoryOperationStore::Put(std::shared_ptr<Operation> op) {
  std::lock_guard<std::mutex> lock(mu_);
  by_sequence_[op->sequence()] = op;
  by_id_[op->id()] = std::move(op);
}

std::shared_ptr<Operation> InMemoryOperationStore::Get(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = by_id_.find(id);
  return it == by_id_.end() ? nullptr : it->second;
}

void InMemoryOperationStore::Erase(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = by_id_.find(id);
  if (it == by_id_.end()) return;
  by_sequence_.erase(it->second->sequence());
  by_id_.erase(it);
}

std::vector<std::shared_ptr<Operation>> InMemoryOperationStore::List(std::uint64_t after,
                                                                     std::size_t limit) const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<std::shared_ptr<Operation>> out;
  for (auto it = by_sequence_.upper_bound(after); it != by_sequence_.end() && out.size() < limit; ++it) {
    out.push_back(it->second);
  }
  return out;
}

std::size_t InMemoryOperationStore::Expire(Clock::duration ttl) {
  const Clock::time_point now = Clock::now();
  std::lock_guard<std::mutex> lock(mu_);
  std::size_t n = 0;
  for (auto it = by_sequence_.begin(); it != by_sequence_.end();) {
    const auto done_at = it->second->done_at();
    if (done_at && now - *done_at >= ttl) {
      by_id_.erase(it->second->id());
      it = by_sequence_.erase(it);
      ++n;
    } else {
      ++it;
    }
  }
  return n;
}

std::size_t InMemoryOperationStore::Size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return by_id_.size();
}

}  // namespace pkbarrier::server
