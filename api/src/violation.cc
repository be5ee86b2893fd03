#include "pkbarrier/api/violation.h"

namespace pkbarrier::api {
namespace {

constexpr std::size_t kMaxShownValueChars = 80;
constexpr std::size_t kMaxEchoedStringBytes = 1000;
constexpr std::size_t kMaxEchoedValues = 64;

// Counts the values in `v` (itself included) into *count, stopping once it passes the
// limit; false when `v` is too large to echo.
bool SmallEnough(const nlohmann::json& v, std::size_t* count) {
  if (++*count > kMaxEchoedValues) return false;
  if (v.is_string()) return v.get_ref<const std::string&>().size() <= kMaxEchoedStringBytes;
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (it.key().size() > kMaxEchoedStringBytes || !SmallEnough(it.value(), count)) return false;
    }
  } else if (v.is_array()) {
    for (const auto& e : v) {
      if (!SmallEnough(e, count)) return false;
    }
  }
  return true;
}

}  // namespace

nlohmann::json EchoedValue(const nlohmann::json& value) {
  std::size_t count = 0;
  return SmallEnough(value, &count) ? value : nlohmann::json(nullptr);
}

nlohmann::json ViolationToJson(const Violation& violation) {
  return {{"field", violation.field}, {"rule", violation.rule}, {"value", violation.value}};
}

std::string FormatViolation(const Violation& violation) {
  std::string out = violation.field.empty() ? "(document)" : violation.field;
  out += ": ";
  out += violation.rule;
  if (!violation.value.is_null()) {
    std::string shown = violation.value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    if (shown.size() > kMaxShownValueChars) {
      std::size_t cut = kMaxShownValueChars;
      // Do not cut a UTF-8 sequence in half.
      while (cut > 0 && (static_cast<unsigned char>(shown[cut]) & 0xC0) == 0x80) --cut;
      shown = shown.substr(0, cut) + "...";
    }
    out += " (got " + shown + ")";
  }
  return out;
}

std::string AppendPointer(std::string_view pointer, std::string_view token) {
  std::string out(pointer);
  out += '/';
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace pkbarrier::api
