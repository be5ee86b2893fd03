// What the durable (SQLite) and the distributed (Redis) result caches share about the
// intermediates they keep beside a result (issue 13): the blob (api/intermediate_codec.h)
// written when a result with intermediates is cached, and its decoding when an analysis
// depends on it, with a blob that does not decode logged and treated as absent (the
// dependency is then computed again: never a wrong intermediate used, never a crash).
// Stateless; thread-safe.
#ifndef PKBARRIER_SERVER_STORE_STORED_INTERMEDIATES_H_
#define PKBARRIER_SERVER_STORE_STORED_INTERMEDIATES_H_

#include <optional>
#include <string>
#include <string_view>

#include <spdlog/logger.h>

#include "pkbarrier/api/intermediates.h"

namespace pkbarrier::server::store {

// The slots of a stored blob of the result `hash`; nullopt, and an error logged
// ("intermediate_unreadable"), when the blob does not decode: the caller removes it.
std::optional<api::AnalysisIntermediates> DecodeStoredIntermediates(std::string_view blob, const std::string& hash,
                                                                    spdlog::logger& logger);

// The store half of a cache's intermediates look-up, shared by the durable and the
// distributed cache (the memory tier before it, and the hit/miss counting, are each cache's
// own): fetch() returns the stored blob of `hash` (nullopt when there is none), erase()
// removes a blob that does not decode, and a StoreFailure that either throws goes to
// on_failure (the caller logs it; the dependency is then computed again). The decoded
// intermediates, or nullopt. Thread-safe as fetch and erase are.
template <class StoreFailure, class Fetch, class Erase, class OnFailure>
std::optional<api::AnalysisIntermediates> FetchStoredIntermediates(const std::string& hash, spdlog::logger& logger,
                                                                   Fetch fetch, Erase erase, OnFailure on_failure) {
  std::optional<api::AnalysisIntermediates> decoded;
  try {
    if (const std::optional<std::string> blob = fetch()) {
      decoded = DecodeStoredIntermediates(*blob, hash, logger);
      if (!decoded) erase();
    }
  } catch (const StoreFailure& e) {
    on_failure(e);
  }
  return decoded;
}

// Logs that the intermediates of `hash` were not stored ("intermediate_not_stored", a
// warning: the result itself is; an analysis that depends on it computes them again).
void LogIntermediatesNotStored(spdlog::logger& logger, const std::string& hash, const std::string& reason);

}  // namespace pkbarrier::server::store

#endif  // PKBARRIER_SERVER_STORE_STORED_INTERMEDIATES_H_
