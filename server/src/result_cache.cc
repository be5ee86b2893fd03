#include "result_cache.h"

namespace pkbarrier::server {

std::shared_ptr<const CachedResult> LruResultCache::Get(const std::string& hash) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = index_.find(hash);
  if (it == index_.end()) {
    ++misses_;
    return nullptr;
  }
  ++hits_;
  lru_.splice(lru_.begin(), lru_, it->second);
  return it->second->second;
}

std::size_t CachedResult::Bytes() const { return body.size() + intermediates.Bytes(); }

std::shared_ptr<const CachedResult> LruResultCache::Peek(const std::string& hash) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = index_.find(hash);
  return it == index_.end() ? nullptr : it->second->second;
}

std::shared_ptr<const CachedResult> LruResultCache::Read(const std::string& hash) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = index_.find(hash);
  if (it == index_.end()) return nullptr;
  lru_.splice(lru_.begin(), lru_, it->second);
  return it->second->second;
}

void LruResultCache::Put(const std::string& hash, std::shared_ptr<const CachedResult> result) {
  const std::size_t size = result->Bytes();
  if (size > max_bytes_) return;
  std::lock_guard<std::mutex> lock(mu_);
  auto it = index_.find(hash);
  if (it != index_.end()) {
    bytes_ -= it->second->second->Bytes();
    lru_.erase(it->second);
    index_.erase(it);
  }
  while (!lru_.empty() && bytes_ + size > max_bytes_) {
    bytes_ -= lru_.back().second->Bytes();
    index_.erase(lru_.back().first);
    lru_.pop_back();
  }
  lru_.emplace_front(hash, std::move(result));
  index_[hash] = lru_.begin();
  bytes_ += size;
}

std::size_t LruResultCache::Bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return bytes_;
}
std::size_t LruResultCache::Entries() const {
  std::lock_guard<std::mutex> lock(mu_);
  return index_.size();
}
std::size_t LruResultCache::Hits() const {
  std::lock_guard<std::mutex> lock(mu_);
  return hits_;
}
std::size_t LruResultCache::Misses() const {
  std::lock_guard<std::mutex> lock(mu_);
  return misses_;
}

}  // namespace pkbarrier::server
