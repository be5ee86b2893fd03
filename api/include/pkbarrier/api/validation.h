// Reading and validating an analysis request (contract v1, api/README.md): every violation
// is collected (not just the first), each naming its field (a JSON Pointer) and its rule.
// A request that passes is resolved once into a ResolvedAnalysis whose game satisfies every
// precondition of the core calls the runner makes (core throws std::invalid_argument
// otherwise: a validation bug, see analysis.h). Admission adds the budget: a request whose
// predicted cost passes it is refused too.
//
// Reentrant and thread-safe (no globals): server worker and HTTP threads may call these freely.
#ifndef PKBARRIER_API_VALIDATION_H_
#define PKBARRIER_API_VALIDATION_H_

#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/cost.h"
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

// Why a request is refused before anything runs: its fields broke their rules (the
// violations; a validation problem, 400), or every field passed and the predicted cost
// (cost.h) passed the budget (over_budget; an over-budget problem, 413/422).
struct Refusal {
  std::vector<Violation> violations;      // empty when over_budget is set
  std::optional<OverBudget> over_budget;
};
using AdmissionResult = Expected<std::shared_ptr<const ResolvedAnalysis>, Refusal>;

// Validation, then the cost model against `budget`: what the CLI and the server run.
AdmissionResult AdmitAnalysisRequest(std::string_view body, const Limits& limits, const Budget& budget);
AdmissionResult AdmitAnalysisRequest(const nlohmann::json& document, const Budget& budget);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_VALIDATION_H_
