#include "result_cache.h"

namespace pkbarrier::server {

std::size_t CachedResult::Bytes() const { return body.size() + intermediates.Bytes(); }

std::shared_ptr<const CachedResult> LruResultCache::FindLocked(const std::string& hash, bool touch) const {
  LapseHoldsLocked(std::chrono::steady_clock::now());
  if (auto h = held_.find(hash); h != held_.end()) return h->second.result;
  auto it = index_.find(hash);
  if (it == index_.end()) return nullptr;
  if (touch) lru_.splice(lru_.begin(), lru_, it->second);
  return it->second->second;
}

std::shared_ptr<const CachedResult> LruResultCache::Get(const std::string& hash) {
  std::lock_guard<std::mutex> lock(mu_);
  auto found = FindLocked(hash, true);
  ++(found ? hits_ : misses_);
  return found;
}

std::shared_ptr<const CachedResult> LruResultCache::Peek(const std::string& hash) const {
  std::lock_guard<std::mutex> lock(mu_);
  return FindLocked(hash, false);
}

std::shared_ptr<const CachedResult> LruResultCache::Read(const std::string& hash) {
  std::lock_guard<std::mutex> lock(mu_);
  LapseHoldsLocked(std::chrono::steady_clock::now());
  if (auto h = held_.find(hash); h != held_.end()) {
    // Its first read: from now on an ordinary entry, the most recent one.
    std::shared_ptr<const CachedResult> result = std::move(h->second.result);
    held_bytes_ -= result->Bytes();
    held_.erase(h);
    lru_.emplace_front(hash, result);
    index_[hash] = lru_.begin();
    EvictLocked(0, hash);
    return result;
  }
  return FindLocked(hash, true);
}

void LruResultCache::Put(const std::string& hash, std::shared_ptr<const CachedResult> result) {
  Insert(hash, std::move(result), nullptr);
}

void LruResultCache::PutHeld(const std::string& hash, std::shared_ptr<const CachedResult> result, TimePoint hold_until) {
  Insert(hash, std::move(result), &hold_until);
}

void LruResultCache::Insert(const std::string& hash, std::shared_ptr<const CachedResult> result,
                            const TimePoint* hold_until) {
  const std::size_t size = result->Bytes();
  if (size > max_bytes_) return;
  std::lock_guard<std::mutex> lock(mu_);
  LapseHoldsLocked(std::chrono::steady_clock::now());
  EraseLocked(hash);
  // An evictable entry that the held results leave no room for is not kept (and evicts
  // nothing); a held one always is.
  if (hold_until == nullptr && held_bytes_ + size > max_bytes_) return;
  EvictLocked(size, hash);
  if (hold_until != nullptr) {
    held_[hash] = Held{std::move(result), *hold_until};
    held_bytes_ += size;
  } else {
    lru_.emplace_front(hash, std::move(result));
    index_[hash] = lru_.begin();
  }
  bytes_ += size;
}

void LruResultCache::EraseLocked(const std::string& hash) {
  if (auto h = held_.find(hash); h != held_.end()) {
    const std::size_t size = h->second.result->Bytes();
    bytes_ -= size;
    held_bytes_ -= size;
    held_.erase(h);
  }
  if (auto it = index_.find(hash); it != index_.end()) {
    bytes_ -= it->second->second->Bytes();
    lru_.erase(it->second);
    index_.erase(it);
  }
}

void LruResultCache::LapseHoldsLocked(TimePoint now) const {
  if (held_.empty()) return;
  bool lapsed = false;
  for (auto h = held_.begin(); h != held_.end();) {
    if (h->second.until > now) {
      ++h;
      continue;
    }
    held_bytes_ -= h->second.result->Bytes();
    lru_.emplace_back(h->first, std::move(h->second.result));
    index_[h->first] = std::prev(lru_.end());
    h = held_.erase(h);
    lapsed = true;
  }
  if (lapsed) EvictLocked(0, std::string());
}

void LruResultCache::EvictLocked(std::size_t incoming, const std::string& keep) const {
  while (bytes_ + incoming > max_bytes_ && !lru_.empty() && lru_.back().first != keep) {
    bytes_ -= lru_.back().second->Bytes();
    index_.erase(lru_.back().first);
    lru_.pop_back();
  }
}

std::size_t LruResultCache::Bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return bytes_;
}
std::size_t LruResultCache::HeldBytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  LapseHoldsLocked(std::chrono::steady_clock::now());
  return held_bytes_;
}
std::size_t LruResultCache::Entries() const {
  std::lock_guard<std::mutex> lock(mu_);
  return index_.size() + held_.size();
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
