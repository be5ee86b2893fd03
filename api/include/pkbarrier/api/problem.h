// RFC 9457 problem details documents, shared by the CLI (printed on stdout with exit
// code 2 or 3) and the HTTP server (served as application/problem+json).
#ifndef PKBARRIER_API_PROBLEM_H_
#define PKBARRIER_API_PROBLEM_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/violation.h"

namespace pkbarrier::api {

inline constexpr const char kValidationProblemType[] = "https://pkbarrier.dev/problems/validation";
inline constexpr const char kInternalProblemType[] = "https://pkbarrier.dev/problems/internal";

// {"type": kValidationProblemType, "title": "Invalid request", "status": http_status,
//  "detail": "<count> violation(s): <first violation>", "errors": [{field, rule, value}...]}.
// 400 for unparsable or invalid requests (the default).
nlohmann::json ValidationProblem(const std::vector<Violation>& violations, int http_status = 400);

// {"type": kInternalProblemType, "title": "Internal error", "status": 500, "detail": detail}.
nlohmann::json InternalProblem(const std::string& detail);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_PROBLEM_H_
