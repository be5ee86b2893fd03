// The result cache when the service has a data directory (issue 13): results in the
// durable store (sqlite_store.h), the in-memory LRU (result_cache.h) in front of it for
// the bodies being read. A result an operation produced is written to the store, held for
// its first reader; the store keeps it across restarts and never evicts it before that
// read, so the memory tier may evict it at once. After a restart a result is read back
// from the store (its body and typed status).
//
// The core objects behind a result (its intermediates: end points, a dispersal result, a
// value function) are stored too, as one blob beside it (stored_intermediates.h), when it
// is cached (Put and PutHeld), so that an analysis that depends on them after a restart
// reuses them (GetIntermediates) instead of computing them again. They are the first the
// store's bound evicts (sqlite_store.h), and a blob that cannot be stored or read back is
// logged and computed again when needed. A decoded blob is not kept in the memory tier:
// each dependent analysis reads and decodes it (the default 5-D grid's 4.8 MB blob: 3–14 ms
// to decode, bench/RESULTS.md).
//
// Admission (AnalysisService::Submit) compares the store's held bytes with the store's
// bound (HeldLimitBytes). A store that cannot take a result (disk full, the held results
// at its bound) leaves it held in memory, where it lives as long as the process, and
// reports it (CannotStore()); the service then refuses new work with 503 for a while and
// tries again.
//
// The intermediates' rendered documents (Put) stay in memory only (their blobs do not).
//
// The store's recency of a result (its eviction order) is its first read's time: later
// reads are served from memory, or from the store without a write.
//
// Thread-safe: the LRU and the store each have their own mutex; unread_ has its own.
#ifndef PKBARRIER_SERVER_STORE_DURABLE_RESULT_CACHE_H_
#define PKBARRIER_SERVER_STORE_DURABLE_RESULT_CACHE_H_

#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_set>

#include <spdlog/logger.h>

#include "result_cache.h"
#include "store/sqlite_store.h"

namespace pkbarrier::server::store {

class DurableResultCache : public ResultCache {
 public:
  // `memory_bytes`: the LRU's bound (--cache-bytes). Borrows `store` and `logger`.
  DurableResultCache(std::size_t memory_bytes, SqliteStore& store, spdlog::logger& logger);

  std::shared_ptr<const CachedResult> Get(const std::string& hash) override;
  std::shared_ptr<const CachedResult> Peek(const std::string& hash) const override;
  std::shared_ptr<const CachedResult> Read(const std::string& hash) override;
  void Put(const std::string& hash, std::shared_ptr<const CachedResult> result) override;
  void PutHeld(const std::string& hash, std::shared_ptr<const CachedResult> result,
               std::chrono::steady_clock::time_point hold_until) override;
  std::size_t Bytes() const override;  // in memory
  // Held in the store, and held in memory because the store could not take them.
  std::size_t HeldBytes() const override;
  // The store's bound (unbounded: the largest size_t).
  std::size_t HeldLimitBytes() const override;
  std::size_t Entries() const override { return memory_.Entries(); }
  std::size_t Hits() const override { return hits_.load(); }
  std::size_t Misses() const override { return misses_.load(); }
  // From memory, or decoded from the store's blob (a hit: the slot was found).
  api::AnalysisIntermediates GetIntermediates(const std::string& hash, api::IntermediateSlot slot) override;
  // As GetIntermediates, not counted.
  api::AnalysisIntermediates ReadIntermediates(const std::string& hash, api::IntermediateSlot slot) override;

  // For 5 s after a result could not be stored (the Retry-After of the 503): then the
  // next result tries the store again.
  bool CannotStore() const override;

 private:
  // The stored result `hash` as a cache entry (put into the memory tier), or nullptr.
  std::shared_ptr<const CachedResult> Load(const std::string& hash) const;

  // The intermediates of `hash` decoded from the store's blob; nullopt when there is none, it
  // cannot be read (logged) or does not decode (logged, and the blob removed).
  std::optional<api::AnalysisIntermediates> StoredIntermediates(const std::string& hash);

  // Writes the blob of `result`'s intermediates, if it has any (a failure is logged).
  void StoreIntermediates(const std::string& hash, const CachedResult& result);

  // Marks `hash` read in the store if it is still held there (its first read).
  void FirstRead(const std::string& hash);

  mutable LruResultCache memory_;
  SqliteStore& store_;
  spdlog::logger& logger_;
  // Results held in the store that were put or loaded by this process and not read yet:
  // only their first read writes to the store (later reads do not move its recency).
  mutable std::mutex unread_mu_;
  mutable std::unordered_set<std::string> unread_;
  std::atomic<std::size_t> hits_{0}, misses_{0};
  // When the last failed write happened (steady ns since epoch; 0: none since the last success).
  std::atomic<std::int64_t> store_failed_at_ns_{0};
};

}  // namespace pkbarrier::server::store

#endif  // PKBARRIER_SERVER_STORE_DURABLE_RESULT_CACHE_H_
