// The canonical form of a validated request (ResolvedAnalysis::canonical()). Internal to
// pkbarrier::api.
#ifndef PKBARRIER_API_SRC_CANONICAL_H_
#define PKBARRIER_API_SRC_CANONICAL_H_

#include <nlohmann/json.hpp>

#include "pkbarrier/api/request.h"

namespace pkbarrier::api {

// Every default filled in, keys sorted (nlohmann's object order), only the fields that
// apply to `kind`. Re-reading it gives the same request.
nlohmann::json Canonicalize(const AnalysisRequest& request);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_SRC_CANONICAL_H_
