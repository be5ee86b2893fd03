// Value lists (value_list.h).
#include "value_list.h"

#include <cmath>
#include <utility>

#include "pkbarrier/api/json_output.h"

namespace pkbarrier::api {

using nlohmann::json;
using namespace request_reader;

std::vector<double> ValueList::Values() const {
  if (!is_range) return values;
  std::vector<double> out(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    out[static_cast<std::size_t>(i)] = min + (max - min) * static_cast<double>(i) / static_cast<double>(count - 1);
  }
  out.back() = max;
  return out;
}

bool ReadValueList(Checker& c, const json& v, const std::string& ptr, const ListRule& rule, ValueList* out) {
  if (v.is_array()) {
    if (v.empty() || v.size() > static_cast<std::size_t>(rule.max_count)) {
      c.Add(ptr, "must hold 1 to " + std::to_string(rule.max_count) + " values (this one holds " +
                     std::to_string(v.size()) + ")");
      return false;
    }
    ValueList list;
    bool ok = true;
    for (std::size_t i = 0; i < v.size(); ++i) {
      double d = 0.0;
      if (CheckNumber(c, v[i], AppendPointer(ptr, std::to_string(i)), rule.element, &d)) {
        list.values.push_back(d);
      } else {
        ok = false;
      }
    }
    if (ok) *out = std::move(list);
    return ok;
  }
  if (v.is_object()) {
    Object o(v, ptr, &c);
    ValueList range;
    range.is_range = true;
    bool ok = ReadNumber(o, "min", rule.element, &range.min, true);
    ok = ReadNumber(o, "max", rule.element, &range.max, true) && ok;
    ok = ReadInteger(o, "count", 2, rule.max_count, &range.count, true) && ok;
    o.RejectUnknown();
    if (!ok) return false;
    if (!(range.min < range.max)) {
      c.Add(o.Ptr("min"), "min must be < max", v.at("min"));
      return false;
    }
    *out = range;
    return true;
  }
  c.Add(ptr,
        "must be an array of 1 to " + std::to_string(rule.max_count) + " numbers or {\"min\": a, \"max\": b, \"count\": n} "
        "with a < b and 2 <= n <= " + std::to_string(rule.max_count),
        v);
  return false;
}

NumberRule NuRule() {
  return {"must be a finite number within [-" + Num(kMaxAbsNu) + ", " + Num(kMaxAbsNu) + "]",
          [](double v) { return std::abs(v) <= kMaxAbsNu; }};
}

ValueList DefaultNuRange() {
  ValueList v;
  v.is_range = true;
  v.min = -3.0;
  v.max = 0.4;
  v.count = 69;
  return v;
}

json ValueListJson(const ValueList& v, const std::string& what) {
  if (v.is_range) {
    return {{"min", FiniteNumber(v.min, what + "/min")}, {"max", FiniteNumber(v.max, what + "/max")}, {"count", v.count}};
  }
  json out = json::array();
  for (double d : v.values) out.push_back(FiniteNumber(d, what));
  return out;
}

}  // namespace pkbarrier::api
