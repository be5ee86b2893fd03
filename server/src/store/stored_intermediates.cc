#include "store/stored_intermediates.h"

#include <nlohmann/json.hpp>

#include "pkbarrier/api/intermediate_codec.h"

namespace pkbarrier::server::store {

std::optional<api::AnalysisIntermediates> DecodeStoredIntermediates(std::string_view blob, const std::string& hash,
                                                                    spdlog::logger& logger) {
  api::AnalysisIntermediates decoded;
  std::string error;
  if (api::DecodeIntermediates(blob, &decoded, &error)) return decoded;
  logger.error(nlohmann::json{{"event", "intermediate_unreadable"}, {"result_hash", hash}, {"bytes", blob.size()},
                              {"error", error}}
                   .dump());
  return std::nullopt;
}

void LogIntermediatesNotStored(spdlog::logger& logger, const std::string& hash, const std::string& reason) {
  logger.warn(nlohmann::json{{"event", "intermediate_not_stored"}, {"result_hash", hash}, {"error", reason}}.dump());
}

}  // namespace pkbarrier::server::store
