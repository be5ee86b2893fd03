// One violated rule of a request: the field (a JSON Pointer, RFC 6901), the rule as a
// human sentence, and the offending value (null when the field is missing). The same
// list is shown by the CLI (one line each on stderr) and served by the HTTP API in the
// "errors" member of a problem+json document (problem.h).
#ifndef PKBARRIER_API_VIOLATION_H_
#define PKBARRIER_API_VIOLATION_H_

#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace pkbarrier::api {

struct Violation {
  std::string field;     // JSON Pointer: "" is the whole document, "/game/pursuer/speed_ft_s"
  std::string rule;      // e.g. "must be a finite number > 0"
  nlohmann::json value;  // the offending value; null when missing or not representable
};

// {"field": ..., "rule": ..., "value": ...}
nlohmann::json ViolationToJson(const Violation& violation);

// "/game/pursuer/speed_ft_s: must be a finite number > 0 (got -850)"; the whole document
// is named "(document)". Long values are abbreviated; the text is valid UTF-8.
std::string FormatViolation(const Violation& violation);

// Appends one reference token to a JSON Pointer, escaping '~' and '/' (RFC 6901 §3).
std::string AppendPointer(std::string_view pointer, std::string_view token);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_VIOLATION_H_
