// Results by content hash (SHA-256 of the canonical request + schema + code version).
// A small interface so a later step can persist it. Implementations are thread-safe;
// entries are immutable and shared (a reader keeps its copy alive after eviction).
//
// A result an operation produced is held for its first reader (PutHeld): it is not evicted
// before a client reads it (Read) or its hold lapses (the operation's time to live), so an
// accepted operation never loses its result to the cache while its client is on its way.
// Held results count against the byte bound but are never evicted for it; what keeps them
// within it is admission (AnalysisService::Submit refuses new work, 429, while held results
// and the predicted results of the operations in flight would pass three quarters of it).
#ifndef PKBARRIER_SERVER_RESULT_CACHE_H_
#define PKBARRIER_SERVER_RESULT_CACHE_H_

#include <chrono>
#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "pkbarrier/api/intermediates.h"
#include "pkbarrier/api/resolved_analysis.h"
#include "pkbarrier/status.h"

namespace pkbarrier::server {

struct CachedResult {
  std::string body;  // the compact result JSON
  // Its outcome, typed (the document's "status" and "message" were written from these).
  Status status = Status::kOk;
  std::string message;
  // The core objects behind the body, for analyses that depend on this one (a partition
  // reuses a cached dispersal result and end-point set instead of recomputing them).
  api::AnalysisIntermediates intermediates;

  // What the entry holds in memory, for the cache's byte bound: the body and an estimate
  // of the core objects (dominated by their trajectory samples and end points).
  std::size_t Bytes() const;
};

// The room a submission's result would need in the cache, when there is none
// (AnalysisService::Submit's refusal, the 429 results-unfetched problem): bytes.
struct ResultRoom {
  std::size_t held_bytes = 0;       // finished results that no client has read yet
  std::size_t reserved_bytes = 0;   // the predicted results of the computations in flight
  std::size_t predicted_bytes = 0;  // this submission's predicted result(s)
  std::size_t held_limit_bytes = 0;  // what the three together may take: 3/4 of cache_bytes
  std::size_t cache_bytes = 0;       // the cache's bound (--cache-bytes)
};

class ResultCache {
 public:
  virtual ~ResultCache() = default;
  // nullptr on a miss. Counts a hit or a miss.
  virtual std::shared_ptr<const CachedResult> Get(const std::string& hash) = 0;
  // Looks without counting or touching recency.
  virtual std::shared_ptr<const CachedResult> Peek(const std::string& hash) const = 0;
  // A reader's look-up (GET of a result or an operation): refreshes recency, so that a
  // result that is read stays cached, but is not counted as a hit or a miss (those count
  // submissions and dependencies).
  virtual std::shared_ptr<const CachedResult> Read(const std::string& hash) = 0;
  // Put for reuse only (the intermediates a later analysis may take): evictable at once.
  virtual void Put(const std::string& hash, std::shared_ptr<const CachedResult> result) = 0;
  // Put held for its first reader until `hold_until` (see above). A result larger than the
  // whole bound is not kept, held or not.
  virtual void PutHeld(const std::string& hash, std::shared_ptr<const CachedResult> result,
                       std::chrono::steady_clock::time_point hold_until) = 0;
  // All the bytes kept (held or not), and those of the held results whose hold has not
  // lapsed.
  virtual std::size_t Bytes() const = 0;
  virtual std::size_t HeldBytes() const = 0;
  // What held results (with the results in flight) may take before admission refuses new
  // work: three quarters of the bound in memory, the last quarter kept for results already
  // read (a result clients read again and again stays); the store's bound when durable.
  virtual std::size_t HeldLimitBytes() const = 0;
  // Whether results cannot be kept as they should now (the durable store is full or
  // unwritable): admission then refuses new work (503 store-unavailable). In memory: never.
  virtual bool CannotStore() const { return false; }
  virtual std::size_t Entries() const = 0;
  virtual std::size_t Hits() const = 0;
  virtual std::size_t Misses() const = 0;

  // The intermediate `slot` of the result `hash`, for an analysis that depends on it
  // (AnalysisService::RunOne): empty when there is none. Counts a hit when the result is
  // found (Get). The durable and the distributed caches also look in their store, where
  // the intermediates are kept as blobs (api/intermediate_codec.h) beside the result, so
  // that a restarted process or another machine reuses them.
  virtual api::AnalysisIntermediates GetIntermediates(const std::string& hash, api::IntermediateSlot slot) {
    const auto found = Get(hash);
    return found ? found->intermediates.Pick(slot) : api::AnalysisIntermediates{};
  }
  // The same look-up for a reader (an export of a result's value function, GET
  // /v1/results/{hash}/values.nc): neither a hit nor a miss (those count the analyses'
  // dependencies) and no change of recency or hold (the reader read the result already).
  virtual api::AnalysisIntermediates ReadIntermediates(const std::string& hash, api::IntermediateSlot slot) {
    const auto found = Peek(hash);
    return found ? found->intermediates.Pick(slot) : api::AnalysisIntermediates{};
  }
};

// LRU bounded by the bytes of the entries (CachedResult::Bytes; an entry larger than the
// bound is not kept), with the held results outside the LRU order until their first read
// or the end of their hold.
class LruResultCache : public ResultCache {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;
  explicit LruResultCache(std::size_t max_bytes) : max_bytes_(max_bytes) {}
  std::shared_ptr<const CachedResult> Get(const std::string& hash) override;
  std::shared_ptr<const CachedResult> Peek(const std::string& hash) const override;
  std::shared_ptr<const CachedResult> Read(const std::string& hash) override;
  void Put(const std::string& hash, std::shared_ptr<const CachedResult> result) override;
  void PutHeld(const std::string& hash, std::shared_ptr<const CachedResult> result, TimePoint hold_until) override;
  std::size_t Bytes() const override;
  std::size_t HeldBytes() const override;
  std::size_t HeldLimitBytes() const override { return max_bytes_ / 4 * 3; }
  std::size_t Entries() const override;
  std::size_t Hits() const override;
  std::size_t Misses() const override;

 private:
  using Entry = std::pair<std::string, std::shared_ptr<const CachedResult>>;
  struct Held {
    std::shared_ptr<const CachedResult> result;
    TimePoint until;
  };
  // The entry of `hash` (held or in the LRU), or nullptr; a hit moves an LRU entry to the
  // front when `touch`.
  std::shared_ptr<const CachedResult> FindLocked(const std::string& hash, bool touch) const;
  void EraseLocked(const std::string& hash);
  // Moves the held entries whose hold ended before `now` into the LRU, as its oldest.
  void LapseHoldsLocked(TimePoint now) const;
  // Evicts the oldest LRU entries (never `keep`) until `incoming` more bytes fit.
  void EvictLocked(std::size_t incoming, const std::string& keep) const;
  void Insert(const std::string& hash, std::shared_ptr<const CachedResult> result, const TimePoint* hold_until);

  const std::size_t max_bytes_;
  // The lapse of a hold and the eviction it allows happen on any call, const ones too.
  mutable std::mutex mu_;
  mutable std::list<Entry> lru_;  // front: most recent
  mutable std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  mutable std::unordered_map<std::string, Held> held_;
  mutable std::size_t bytes_ = 0, held_bytes_ = 0;
  std::size_t hits_ = 0, misses_ = 0;
};

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_RESULT_CACHE_H_
