#include "store/cluster_result_cache.h"

#include <nlohmann/json.hpp>

#include "pkbarrier/api/intermediate_codec.h"
#include "store/stored_intermediates.h"

namespace pkbarrier::server::store {

ClusterResultCache::ClusterResultCache(std::size_t memory_bytes, RedisCluster& cluster, spdlog::logger& logger)
    : memory_(memory_bytes), cluster_(cluster), logger_(logger) {}

std::shared_ptr<const CachedResult> ClusterResultCache::Load(const std::string& hash) const {
  const auto stored = cluster_.GetResult(hash);
  if (!stored) return nullptr;
  auto result = std::make_shared<CachedResult>();
  result->body = stored->body;
  result->message = stored->message;
  if (!StringToStatus(stored->status, &result->status)) return nullptr;  // written by another build
  memory_.Put(hash, result);
  return result;
}

std::shared_ptr<const CachedResult> ClusterResultCache::Get(const std::string& hash) {
  if (auto hit = memory_.Get(hash)) {
    ++hits_;
    return hit;
  }
  try {
    auto loaded = Load(hash);
    ++(loaded ? hits_ : misses_);
    return loaded;
  } catch (const RedisError&) {
    ++misses_;
    return nullptr;
  }
}

std::shared_ptr<const CachedResult> ClusterResultCache::Peek(const std::string& hash) const {
  if (auto hit = memory_.Peek(hash)) return hit;
  try {
    return Load(hash);
  } catch (const RedisError&) {
    return nullptr;
  }
}

std::shared_ptr<const CachedResult> ClusterResultCache::Read(const std::string& hash) {
  if (auto hit = memory_.Read(hash)) return hit;
  return Load(hash);
}

void ClusterResultCache::Write(const std::string& hash, const CachedResult& result) {
  cluster_.PutResult(hash, {result.body, StatusToString(result.status), result.message});
}

void ClusterResultCache::WriteIntermediates(const std::string& hash, const CachedResult& result) {
  if (result.intermediates.Empty()) return;
  try {
    cluster_.PutIntermediate(hash, api::EncodeIntermediates(result.intermediates));
  } catch (const RedisError& e) {
    LogIntermediatesNotStored(logger_, hash, e.what());
  }
}

std::optional<api::AnalysisIntermediates> ClusterResultCache::SharedIntermediates(const std::string& hash) {
  return FetchStoredIntermediates<RedisError>(
      hash, logger_, [&] { return cluster_.GetIntermediate(hash); }, [&] { cluster_.EraseIntermediate(hash); },
      [&](const RedisError& e) {
        logger_.warn(nlohmann::json{{"event", "intermediate_not_read"}, {"result_hash", hash}, {"error", e.what()}}.dump());
      });
}

api::AnalysisIntermediates ClusterResultCache::GetIntermediates(const std::string& hash, api::IntermediateSlot slot) {
  if (const auto found = memory_.Get(hash); found && found->intermediates.Has(slot)) {
    ++hits_;
    return found->intermediates.Pick(slot);
  }
  const std::optional<api::AnalysisIntermediates> decoded = SharedIntermediates(hash);
  if (decoded && decoded->Has(slot)) {
    ++hits_;
    return decoded->Pick(slot);
  }
  ++misses_;
  return {};
}

api::AnalysisIntermediates ClusterResultCache::ReadIntermediates(const std::string& hash, api::IntermediateSlot slot) {
  if (const auto found = memory_.Peek(hash); found && found->intermediates.Has(slot)) {
    return found->intermediates.Pick(slot);
  }
  const std::optional<api::AnalysisIntermediates> decoded = SharedIntermediates(hash);
  return decoded && decoded->Has(slot) ? decoded->Pick(slot) : api::AnalysisIntermediates{};
}

void ClusterResultCache::Put(const std::string& hash, std::shared_ptr<const CachedResult> result) {
  memory_.Put(hash, result);
  WriteIntermediates(hash, *result);
  try {
    Write(hash, *result);
  } catch (const RedisError& e) {
    // A dependency's document: the operation that asks for it computes it again.
    logger_.warn(nlohmann::json{{"event", "result_not_shared"}, {"result_hash", hash}, {"error", e.what()}}.dump());
  }
}

void ClusterResultCache::PutHeld(const std::string& hash, std::shared_ptr<const CachedResult> result,
                                 std::chrono::steady_clock::time_point) {
  memory_.Put(hash, result);
  WriteIntermediates(hash, *result);
  try {
    Write(hash, *result);
  } catch (const RedisError&) {
    std::lock_guard<std::mutex> lock(unstored_mu_);
    unstored_[hash] = std::move(result);  // Store() writes it before the operation is published
  }
}

void ClusterResultCache::Store(const std::string& hash) {
  std::shared_ptr<const CachedResult> result;
  {
    std::lock_guard<std::mutex> lock(unstored_mu_);
    auto it = unstored_.find(hash);
    if (it == unstored_.end()) return;
    result = it->second;
  }
  Write(hash, *result);
  std::lock_guard<std::mutex> lock(unstored_mu_);
  unstored_.erase(hash);
}

}  // namespace pkbarrier::server::store
