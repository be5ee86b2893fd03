// The result cache with the distributed store (issue 13, `--store redis://…`): results in
// Redis by content hash (redis_cluster.h: pkb:result:{hash}), shared by every API and
// worker process, the in-memory LRU (result_cache.h) in front of it. A worker writes the
// result it computed to Redis before its computation is published as succeeded (the
// service calls Store(); PutHeld writes at once and remembers a write that failed), so a
// client that sees the operation done on any API process can read the result there.
//
// Redis keeps results for the result TTL (--operation-ttl-s), renewed by each read; the
// memory tier here is only a read cache, so nothing is held in it (HeldBytes is 0; the
// service's admission by held bytes is the single-process mechanism, and a full Redis
// refuses writes instead: 503).
//
// The intermediates' rendered documents (Put) are written to Redis too, so a dependency's
// document is shared; so are the core objects behind a result (its end points, dispersal
// result or value function), as one blob beside it (pkb:intermediate:{hash},
// stored_intermediates.h), so that a partition on another machine reuses the dispersal
// result this one computed (GetIntermediates). A blob that cannot be written or read back
// is logged, and the analysis that needs it computes it again.
//
// Failures: Get and Peek answer a miss when Redis cannot be reached (the caller then
// tries Redis again through another call, which fails with a 503); Read (a client's read)
// and Store throw store::RedisError.
//
// Thread-safe.
#ifndef PKBARRIER_SERVER_STORE_CLUSTER_RESULT_CACHE_H_
#define PKBARRIER_SERVER_STORE_CLUSTER_RESULT_CACHE_H_

#include <atomic>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include <spdlog/logger.h>

#include "result_cache.h"
#include "store/redis_cluster.h"

namespace pkbarrier::server::store {

class ClusterResultCache : public ResultCache {
 public:
  // `memory_bytes`: the LRU's bound (--cache-bytes). Borrows `cluster` and `logger`.
  ClusterResultCache(std::size_t memory_bytes, RedisCluster& cluster, spdlog::logger& logger);

  std::shared_ptr<const CachedResult> Get(const std::string& hash) override;
  std::shared_ptr<const CachedResult> Peek(const std::string& hash) const override;
  std::shared_ptr<const CachedResult> Read(const std::string& hash) override;
  void Put(const std::string& hash, std::shared_ptr<const CachedResult> result) override;
  void PutHeld(const std::string& hash, std::shared_ptr<const CachedResult> result,
               std::chrono::steady_clock::time_point hold_until) override;
  // Writes `hash`'s result to Redis if an earlier write of it failed. Throws RedisError.
  void Store(const std::string& hash);
  std::size_t Bytes() const override { return memory_.Bytes(); }
  std::size_t HeldBytes() const override { return 0; }
  std::size_t HeldLimitBytes() const override { return std::numeric_limits<std::size_t>::max(); }
  std::size_t Entries() const override { return memory_.Entries(); }
  std::size_t Hits() const override { return hits_.load(); }
  std::size_t Misses() const override { return misses_.load(); }
  // From memory, or decoded from Redis's blob (a hit: the slot was found; Redis
  // unreachable: a miss).
  api::AnalysisIntermediates GetIntermediates(const std::string& hash, api::IntermediateSlot slot) override;
  // As GetIntermediates, not counted.
  api::AnalysisIntermediates ReadIntermediates(const std::string& hash, api::IntermediateSlot slot) override;

 private:
  // The result `hash` from Redis (put into the memory tier), or nullptr. Throws RedisError.
  std::shared_ptr<const CachedResult> Load(const std::string& hash) const;
  void Write(const std::string& hash, const CachedResult& result);  // throws RedisError
  // Writes the blob of `result`'s intermediates, if it has any (a failure is logged).
  void WriteIntermediates(const std::string& hash, const CachedResult& result);
  // The intermediates of `hash` decoded from Redis's blob; nullopt when there is none, Redis
  // cannot be reached (logged) or it does not decode (logged, and the blob removed).
  std::optional<api::AnalysisIntermediates> SharedIntermediates(const std::string& hash);

  mutable LruResultCache memory_;
  RedisCluster& cluster_;
  spdlog::logger& logger_;
  std::mutex unstored_mu_;
  // Results whose write to Redis failed, by hash, until Store() writes them.
  std::unordered_map<std::string, std::shared_ptr<const CachedResult>> unstored_;
  mutable std::atomic<std::size_t> hits_{0}, misses_{0};
};

}  // namespace pkbarrier::server::store

#endif  // PKBARRIER_SERVER_STORE_CLUSTER_RESULT_CACHE_H_
