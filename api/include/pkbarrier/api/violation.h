// One violated rule of a request: the field (a JSON Pointer, RFC 6901), the rule as a
// human sentence, and the offending value (null when the field is missing). The same
// list is shown by the CLI (one line each on stderr) and served by the HTTP API in the
// "errors" member of a problem+json document (problem.h).
#ifndef PKBARRIER_API_VIOLATION_H_
#define PKBARRIER_API_VIOLATION_H_

#include <cstddef>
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

// The value a violation echoes: `value` itself, or null when it is too large to echo (a
// string over 1000 bytes, or an array/object of more than 64 values in all): a rejected
// body must not cost a copy of itself per violation.
nlohmann::json EchoedValue(const nlohmann::json& value);

// A rejected request or batch lists at most this many violations, and then one more that
// says how many were not listed: 1 to kMaxViolations + 1 in all.
inline constexpr std::size_t kMaxViolations = 100;

// Collects the violations of one request or batch into *out, at most kMaxViolations of them
// (the rest are only counted); Finish() appends the line that says how many were not
// listed. Every path that reports violations (parsing, validation, batches) adds them
// through one of these, so no path can exceed the cap. Not thread-safe: one per request.
class ViolationCollector {
 public:
  explicit ViolationCollector(std::vector<Violation>* out) : out_(out) {}
  void Add(std::string field, std::string rule, const nlohmann::json& value = nullptr) {
    ++total_;
    if (out_->size() < kMaxViolations) out_->push_back({std::move(field), std::move(rule), EchoedValue(value)});
  }
  void Add(Violation v) { Add(std::move(v.field), std::move(v.rule), v.value); }
  // Appends "N more violations not listed" when more than kMaxViolations were added. Call
  // once, after the last Add.
  void Finish() {
    if (total_ > kMaxViolations) {
      out_->push_back({"", std::to_string(total_ - kMaxViolations) + " more violations not listed", nullptr});
    }
  }
  // Violations added so far (listed or not); full() once no more are listed.
  std::size_t total() const { return total_; }
  bool full() const { return total_ >= kMaxViolations; }

 private:
  std::vector<Violation>* out_;
  std::size_t total_ = 0;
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
