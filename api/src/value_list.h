// ν lists and contour lists: an explicit array or an evenly spaced range {min, max,
// count}, read with their rules and written canonically. Internal to pkbarrier::api.
#ifndef PKBARRIER_API_SRC_VALUE_LIST_H_
#define PKBARRIER_API_SRC_VALUE_LIST_H_

#include <string>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/request.h"
#include "request_reader.h"

namespace pkbarrier::api {

struct ListRule {
  int max_count = kMaxNuValues;
  request_reader::NumberRule element;  // for list elements and range ends
};

// Reads a list or a range at `ptr` into *out (unchanged on a violation); false after
// reporting one.
bool ReadValueList(request_reader::Checker& c, const nlohmann::json& v, const std::string& ptr, const ListRule& rule,
                   ValueList* out);
// A ν value: finite, |ν| ≤ kMaxAbsNu.
request_reader::NumberRule NuRule();
// The thesis's ν range {min −3, max 0.4, count 69} (core's DefaultBandNus as a range).
ValueList DefaultNuRange();
// The canonical form: the range object or the array; `what` names the field for the
// finiteness check.
nlohmann::json ValueListJson(const ValueList& v, const std::string& what);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_SRC_VALUE_LIST_H_
