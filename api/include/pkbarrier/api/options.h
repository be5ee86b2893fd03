// The options of the request contract as data: each option set (aircraft, integration,
// search, band, scheme, …) is one table in api/src/option_tables.cc whose rows — JSON
// name, type, bounds, choices, default — drive reading, the canonical form and this
// description, which tests/api/openapi_test.cc compares with the OpenAPI schema.
// Plain values; DocumentedOptionTables() is thread-safe.
#ifndef PKBARRIER_API_OPTIONS_H_
#define PKBARRIER_API_OPTIONS_H_

#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/request.h"

namespace pkbarrier::api::options {

// The interval a number (or integer) must lie in; infinite ends are open-ended.
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  bool Contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
  // The rule of a number: "must be a finite number within (lo, hi]", "… > lo", "… >= lo".
  std::string NumberText() const;
};
inline Bounds Closed(double lo, double hi) { return {lo, hi, false, false}; }
inline Bounds OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }
inline Bounds Open(double lo, double hi) { return {lo, hi, true, true}; }
inline Bounds Above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, true}; }
inline Bounds AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, true}; }

enum class OptionType { kNumber, kInteger, kBoolean, kChoice };

// One row of a table, without its struct type.
struct OptionInfo {
  std::string name;
  OptionType type = OptionType::kNumber;
  Bounds bounds;                     // number, integer
  std::vector<std::string> choices;  // choice
  bool required = false;
  nlohmann::json default_value;      // the table's default; null for a required row
};

// A table with the OpenAPI schema object it is documented by (a JSON Pointer into the
// document, e.g. "/components/schemas/Integration") and the model it applies to (a table
// that differs by model is listed once per model; the schema then documents the union).
struct DocumentedOptions {
  std::string schema_pointer;
  VelocityModel model = VelocityModel::kConstant;
  std::vector<OptionInfo> rows;
};
std::vector<DocumentedOptions> DocumentedOptionTables();

}  // namespace pkbarrier::api::options

#endif  // PKBARRIER_API_OPTIONS_H_
