// Reading and validating an analysis request (contract v1, api/README.md): every violation
// is collected (not just the first), each naming its field (a JSON Pointer) and its rule.
// A request that passes is resolved once into a ResolvedAnalysis whose game satisfies every
// precondition of the core calls the runner makes (core throws std::invalid_argument
// otherwise: a validation bug, see analysis.h).
//
// Reentrant and thread-safe (no globals): server worker and HTTP threads may call these freely.
#ifndef PKBARRIER_API_VALIDATION_H_
#define PKBARRIER_API_VALIDATION_H_

#include <memory>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/expected.h"
#include "pkbarrier/api/json_document.h"
#include "pkbarrier/api/resolved_analysis.h"
#include "pkbarrier/api/violation.h"

namespace pkbarrier::api {

using ValidationResult = Expected<std::shared_ptr<const ResolvedAnalysis>, std::vector<Violation>>;

// Parses and validates a request body.
ValidationResult ParseAnalysisRequest(std::string_view body, const Limits& limits);
// The same for an already parsed document (e.g. one element of a batch).
ValidationResult ValidateAnalysisRequest(const nlohmann::json& document);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_VALIDATION_H_
