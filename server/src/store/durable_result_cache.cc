#include "store/durable_result_cache.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <utility>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/intermediate_codec.h"
#include "store/stored_intermediates.h"

namespace pkbarrier::server::store {
namespace {

std::int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(WallClock::now().time_since_epoch()).count();
}

}  // namespace

DurableResultCache::DurableResultCache(std::size_t memory_bytes, SqliteStore& store, spdlog::logger& logger)
    : memory_(memory_bytes), store_(store), logger_(logger) {}

std::shared_ptr<const CachedResult> DurableResultCache::Load(const std::string& hash) const {
  std::optional<ResultRecord> record;
  try {
    record = store_.GetResult(hash);
  } catch (const StoreError& e) {
    logger_.error(nlohmann::json{{"event", "store_read_failed"}, {"result_hash", hash}, {"error", e.what()}}.dump());
    return nullptr;
  }
  if (!record) return nullptr;
  auto cached = std::make_shared<CachedResult>();
  cached->body = std::move(record->body);
  cached->status = record->status;
  cached->message = std::move(record->message);
  if (record->held) {
    std::lock_guard<std::mutex> lock(unread_mu_);
    unread_.insert(hash);
  }
  memory_.Put(hash, cached);
  return cached;
}

void DurableResultCache::FirstRead(const std::string& hash) {
  {
    std::lock_guard<std::mutex> lock(unread_mu_);
    if (unread_.erase(hash) == 0) return;
  }
  try {
    store_.MarkRead(hash, NowMs());
  } catch (const StoreError& e) {
    logger_.error(nlohmann::json{{"event", "store_write_failed"}, {"result_hash", hash}, {"error", e.what()}}.dump());
  }
}

std::shared_ptr<const CachedResult> DurableResultCache::Get(const std::string& hash) {
  auto found = memory_.Peek(hash);
  if (found) {
    memory_.Get(hash);  // recency only: Get keeps a hold (Read would end it)
  } else {
    found = Load(hash);
  }
  ++(found ? hits_ : misses_);
  return found;
}

std::shared_ptr<const CachedResult> DurableResultCache::Peek(const std::string& hash) const {
  if (auto found = memory_.Peek(hash)) return found;
  return Load(hash);
}

std::shared_ptr<const CachedResult> DurableResultCache::Read(const std::string& hash) {
  auto found = memory_.Read(hash);
  if (!found) found = Load(hash);
  if (found) FirstRead(hash);
  return found;
}

void DurableResultCache::StoreIntermediates(const std::string& hash, const CachedResult& result) {
  if (result.intermediates.Empty()) return;
  try {
    if (!store_.PutIntermediate(hash, api::EncodeIntermediates(result.intermediates), NowMs())) {
      LogIntermediatesNotStored(logger_, hash, "the store is at its bound with held results");
    }
  } catch (const StoreError& e) {
    LogIntermediatesNotStored(logger_, hash, e.what());
  }
}

std::optional<api::AnalysisIntermediates> DurableResultCache::StoredIntermediates(const std::string& hash) {
  return FetchStoredIntermediates<StoreError>(
      hash, logger_, [&] { return store_.GetIntermediate(hash, NowMs()); }, [&] { store_.EraseIntermediate(hash); },
      [&](const StoreError& e) {
        logger_.error(nlohmann::json{{"event", "store_read_failed"}, {"result_hash", hash}, {"error", e.what()}}.dump());
      });
}

api::AnalysisIntermediates DurableResultCache::GetIntermediates(const std::string& hash, api::IntermediateSlot slot) {
  if (const auto found = memory_.Peek(hash); found && found->intermediates.Has(slot)) {
    memory_.Get(hash);  // recency, keeping a hold, as Get
    ++hits_;
    return found->intermediates.Pick(slot);
  }
  const std::optional<api::AnalysisIntermediates> decoded = StoredIntermediates(hash);
  if (decoded && decoded->Has(slot)) {
    ++hits_;
    return decoded->Pick(slot);
  }
  ++misses_;
  return {};
}

api::AnalysisIntermediates DurableResultCache::ReadIntermediates(const std::string& hash, api::IntermediateSlot slot) {
  if (const auto found = memory_.Peek(hash); found && found->intermediates.Has(slot)) {
    return found->intermediates.Pick(slot);
  }
  const std::optional<api::AnalysisIntermediates> decoded = StoredIntermediates(hash);
  return decoded && decoded->Has(slot) ? decoded->Pick(slot) : api::AnalysisIntermediates{};
}

void DurableResultCache::Put(const std::string& hash, std::shared_ptr<const CachedResult> result) {
  StoreIntermediates(hash, *result);
  memory_.Put(hash, std::move(result));
}

void DurableResultCache::PutHeld(const std::string& hash, std::shared_ptr<const CachedResult> result,
                                 std::chrono::steady_clock::time_point hold_until) {
  ResultRecord record;
  record.hash = hash;
  record.body = result->body;
  record.status = result->status;
  record.message = result->message;
  record.created_ms = NowMs();
  record.held = true;
  try {
    store_.PutResult(record);  // false: stored already (the same content), its hold as it is
    store_failed_at_ns_ = 0;
    StoreIntermediates(hash, *result);
    {
      std::lock_guard<std::mutex> lock(unread_mu_);
      unread_.insert(hash);
    }
    memory_.Put(hash, std::move(result));
  } catch (const StoreError& e) {
    // Not durable: held in memory for as long as the process lives, and reported.
    store_failed_at_ns_ = std::max<std::int64_t>(1, std::chrono::steady_clock::now().time_since_epoch().count());
    logger_.error(nlohmann::json{{"event", "store_write_failed"}, {"result_hash", hash},
                                 {"kind", StoreErrorKindToString(e.kind())}, {"error", e.what()}}
                      .dump());
    memory_.PutHeld(hash, std::move(result), hold_until);
  }
}

bool DurableResultCache::CannotStore() const {
  const std::int64_t failed = store_failed_at_ns_.load();
  if (failed == 0) return false;
  const auto since = std::chrono::steady_clock::now().time_since_epoch() - std::chrono::steady_clock::duration(failed);
  return since < std::chrono::seconds(5);
}

std::size_t DurableResultCache::Bytes() const { return memory_.Bytes(); }

std::size_t DurableResultCache::HeldBytes() const {
  return static_cast<std::size_t>(store_.HeldResultBytes()) + memory_.HeldBytes();
}

std::size_t DurableResultCache::HeldLimitBytes() const {
  const std::uint64_t bound = store_.max_bytes();
  return bound == 0 ? std::numeric_limits<std::size_t>::max() : static_cast<std::size_t>(bound);
}

}  // namespace pkbarrier::server::store
