// The rule texts and checks of option rows (option_table.h).
#include "option_table.h"

#include <algorithm>
#include <cmath>

namespace pkbarrier::api::options {

using request_reader::Num;

std::string Bounds::NumberText() const {
  const bool lo_finite = std::isfinite(lo), hi_finite = std::isfinite(hi);
  if (lo_finite && hi_finite) {
    return "must be a finite number within " + std::string(lo_open ? "(" : "[") + Num(lo) + ", " + Num(hi) +
           (hi_open ? ")" : "]");
  }
  if (lo_finite) return "must be a finite number " + std::string(lo_open ? "> " : ">= ") + Num(lo);
  if (hi_finite) return "must be a finite number " + std::string(hi_open ? "< " : "<= ") + Num(hi);
  return "must be a finite number";
}

bool CheckValue(request_reader::Checker& c, const nlohmann::json& v, const std::string& pointer, OptionType type,
                const Bounds& bounds, const std::string& rule, const std::vector<std::string>& choices) {
  switch (type) {
    case OptionType::kNumber: {
      double d = 0.0;
      return request_reader::CheckNumber(c, v, pointer, RuleOf(bounds, rule), &d);
    }
    case OptionType::kInteger: {
      long i = 0;
      return request_reader::CheckInteger(c, v, pointer, static_cast<long>(bounds.lo), static_cast<long>(bounds.hi), &i);
    }
    case OptionType::kBoolean:
      if (v.is_boolean()) return true;
      break;
    case OptionType::kChoice:
      if (v.is_string() && std::find(choices.begin(), choices.end(), v.get<std::string>()) != choices.end()) return true;
      break;
  }
  c.Add(pointer, rule, v);
  return false;
}

}  // namespace pkbarrier::api::options
