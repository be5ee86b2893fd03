// Results by content hash (SHA-256 of the canonical request + schema + code version).
// A small interface so a later step can persist it. Implementations are thread-safe;
// entries are immutable and shared (a reader keeps its copy alive after eviction).
#ifndef PKBARRIER_SERVER_RESULT_CACHE_H_
#define PKBARRIER_SERVER_RESULT_CACHE_H_

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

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
  virtual void Put(const std::string& hash, std::shared_ptr<const CachedResult> result) = 0;
  virtual std::size_t Bytes() const = 0;
  virtual std::size_t Entries() const = 0;
  virtual std::size_t Hits() const = 0;
  virtual std::size_t Misses() const = 0;
};

// LRU bounded by the bytes of the result bodies (a body larger than the budget is not kept).
class LruResultCache : public ResultCache {
 public:
  explicit LruResultCache(std::size_t max_bytes) : max_bytes_(max_bytes) {}
  std::shared_ptr<const CachedResult> Get(const std::string& hash) override;
  std::shared_ptr<const CachedResult> Peek(const std::string& hash) const override;
  std::shared_ptr<const CachedResult> Read(const std::string& hash) override;
  void Put(const std::string& hash, std::shared_ptr<const CachedResult> result) override;
  std::size_t Bytes() const override;
  std::size_t Entries() const override;
  std::size_t Hits() const override;
  std::size_t Misses() const override;

 private:
  using Entry = std::pair<std::string, std::shared_ptr<const CachedResult>>;
  const std::size_t max_bytes_;
  mutable std::mutex mu_;
  std::list<Entry> lru_;  // front: most recent
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  std::size_t bytes_ = 0, hits_ = 0, misses_ = 0;
};

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_RESULT_CACHE_H_
