#include "pkbarrier/api/problem.h"

namespace pkbarrier::api {

nlohmann::json ValidationProblem(const std::vector<Violation>& violations, int http_status) {
  nlohmann::json errors = nlohmann::json::array();
  for (const Violation& v : violations) errors.push_back(ViolationToJson(v));
  std::string detail = std::to_string(violations.size()) +
                       (violations.size() == 1 ? " violation" : " violations");
  if (!violations.empty()) detail += ": " + FormatViolation(violations.front());
  if (violations.size() > 1) detail += " (and more, see errors)";
  return {{"type", kValidationProblemType},
          {"title", "Invalid request"},
          {"status", http_status},
          {"detail", detail},
          {"errors", errors}};
}

nlohmann::json InternalProblem(const std::string& detail) {
  return {{"type", kInternalProblemType},
          {"title", "Internal error"},
          {"status", 500},
          {"detail", detail}};
}

}  // namespace pkbarrier::api
