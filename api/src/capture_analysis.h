// The result documents of the level-set kinds capture_region and simulate (contract v1,
// api/README.md). Internal to pkbarrier::api; called by analysis.cc.
#ifndef PKBARRIER_API_SRC_CAPTURE_ANALYSIS_H_
#define PKBARRIER_API_SRC_CAPTURE_ANALYSIS_H_

#include <nlohmann/json.hpp>

#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/request.h"
#include "pkbarrier/run_context.h"

namespace pkbarrier::api {

// Writes status, message and the kind's payload into *out (which already holds the common
// fields). The value function comes from given.capture_region when set (it must be the
// one of CaptureRegionRequestFor(r)); *produced (may be null) receives the one used.
void RunCaptureRegion(const AnalysisRequest& r, const RunContext& run, const AnalysisIntermediates& given,
                      AnalysisIntermediates* produced, nlohmann::json* out);
void RunSimulate(const AnalysisRequest& r, const RunContext& run, const AnalysisIntermediates& given,
                 AnalysisIntermediates* produced, nlohmann::json* out);

// The resolved game block of the level-set kinds: speeds, turn rates and the target.
nlohmann::json LevelSetGameJson(const GameRequest& game, double altitude_ft);

// RFC 4648 base64 of bytes.
std::string Base64(const unsigned char* data, std::size_t size);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_SRC_CAPTURE_ANALYSIS_H_
