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

// Logs that the intermediates of `hash` were not stored ("intermediate_not_stored", a
// warning: the result itself is; an analysis that depends on it computes them again).
void LogIntermediatesNotStored(spdlog::logger& logger, const std::string& hash, const std::string& reason);

}  // namespace pkbarrier::server::store

#endif  // PKBARRIER_SERVER_STORE_STORED_INTERMEDIATES_H_
