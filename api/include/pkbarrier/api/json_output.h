// Writing results: every number written must be finite. nlohmann-json writes NaN and
// ±Inf as null without complaint (nlohmann/json#70), which would turn a numerical bug
// into a plausible-looking result; these helpers make it an InternalError instead.
#ifndef PKBARRIER_API_JSON_OUTPUT_H_
#define PKBARRIER_API_JSON_OUTPUT_H_

#include <string>
#include <string_view>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace pkbarrier::api {

// `value` as a JSON number. Throws NonFiniteNumberError (naming `what`) if not finite.
nlohmann::json FiniteNumber(double value, std::string_view what);
// A 4-vector as a JSON array of 4 finite numbers.
nlohmann::json FiniteArray(const Eigen::Vector4d& v, std::string_view what);
// A 6-vector (the variable-velocity state or costate) as 6 finite numbers.
nlohmann::json FiniteArray(const Eigen::Matrix<double, 6, 1>& v, std::string_view what);

// Throws NonFiniteNumberError with the JSON Pointer of the first non-finite number in
// `document` (iterative: no recursion-depth limit).
void RequireFinite(const nlohmann::json& document);

// RequireFinite, then dump with `indent` (−1: compact). Strings that are not valid
// UTF-8 are written with U+FFFD replacements instead of throwing.
std::string DumpJson(const nlohmann::json& document, int indent = 2);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_JSON_OUTPUT_H_
