// The building blocks of request validation, shared by the readers of the analysis kinds
// (request.cc, capture_request.cc): a violation collector, an object reader that reports
// unknown keys, and number/integer rules whose text is the rule stated in the violation.
// Internal to pkbarrier::api (not installed). Not thread-safe per instance: one Checker per
// request being validated.
#ifndef PKBARRIER_API_SRC_REQUEST_READER_H_
#define PKBARRIER_API_SRC_REQUEST_READER_H_

#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/violation.h"

namespace pkbarrier::api::request_reader {

using nlohmann::json;

inline std::string Num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// Collects violations, at most kMaxViolations of them (plus one saying how many more).
using Checker = ViolationCollector;

// A JSON number as the request holds it: −0.0 is read as 0 (x + 0.0 is +0.0 for x = −0.0),
// so that "-0.0" and "0" are one request, with one canonical form and one hash. Every
// number the readers take goes through here.
inline double ReadDouble(const json& v) { return v.get<double>() + 0.0; }

// An object being read: Get() marks keys as known; RejectUnknown() reports the others.
class Object {
 public:
  Object(const json& value, std::string pointer, Checker* checker)
      : value_(value), pointer_(std::move(pointer)), checker_(checker) {}

  const json* Get(const std::string& key) {
    known_.insert(key);
    auto it = value_.find(key);
    return it == value_.end() ? nullptr : &*it;
  }
  bool Has(const std::string& key) const { return value_.contains(key); }
  // Marks `key` known without reading it (handled elsewhere, or rejected specifically).
  void Skip(const std::string& key) { known_.insert(key); }
  std::string Ptr(const std::string& key) const { return AppendPointer(pointer_, key); }
  const std::string& pointer() const { return pointer_; }
  const json& value() const { return value_; }
  Checker& checker() { return *checker_; }

  // Reports every key not read. Keys in `noted` get "unknown field (<note>)": fields that
  // exist elsewhere in the contract but not here.
  void RejectUnknown(const std::string& note = "", const std::set<std::string>& noted = {}) {
    for (auto it = value_.begin(); it != value_.end(); ++it) {
      if (known_.count(it.key()) == 0) {
        const bool explain = !note.empty() && noted.count(it.key()) > 0;
        checker_->Add(Ptr(it.key()), explain ? "unknown field (" + note + ")" : "unknown field", it.value());
      }
    }
  }

 private:
  const json& value_;
  std::string pointer_;
  Checker* checker_;
  std::set<std::string> known_;
};

// A rule on a finite number: the sentence and the predicate.
struct NumberRule {
  std::string text;
  std::function<bool(double)> ok;
};

inline NumberRule Positive() { return {"must be a finite number > 0", [](double v) { return v > 0.0; }}; }
inline NumberRule OpenClosed(double lo, double hi) {
  return {"must be a finite number within (" + Num(lo) + ", " + Num(hi) + "]",
          [lo, hi](double v) { return v > lo && v <= hi; }};
}
inline NumberRule Open(double lo, double hi) {
  return {"must be a finite number within (" + Num(lo) + ", " + Num(hi) + ")",
          [lo, hi](double v) { return v > lo && v < hi; }};
}
inline NumberRule Closed(double lo, double hi) {
  return {"must be a finite number within [" + Num(lo) + ", " + Num(hi) + "]",
          [lo, hi](double v) { return v >= lo && v <= hi; }};
}

// Checks a present value against a number rule; reports and returns false otherwise.
inline bool CheckNumber(Checker& c, const json& v, const std::string& ptr, const NumberRule& rule, double* out) {
  if (!v.is_number()) {
    c.Add(ptr, rule.text, v);
    return false;
  }
  const double d = ReadDouble(v);
  if (!std::isfinite(d) || !rule.ok(d)) {
    c.Add(ptr, rule.text, v);
    return false;
  }
  *out = d;
  return true;
}

// Reads an optional (or required) number field into *out (left at its default when absent).
inline bool ReadNumber(Object& o, const std::string& key, const NumberRule& rule, double* out,
                bool required = false) {
  const json* v = o.Get(key);
  if (!v) {
    if (required) o.checker().Add(o.Ptr(key), "is required (" + rule.text + ")");
    return !required;
  }
  return CheckNumber(o.checker(), *v, o.Ptr(key), rule, out);
}

inline bool CheckInteger(Checker& c, const json& v, const std::string& ptr, long lo, long hi, long* out) {
  const std::string rule = "must be an integer within [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  double d = 0.0;
  if (v.is_number_integer() || v.is_number_unsigned()) {
    if (v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(hi)) {
      c.Add(ptr, rule, v);
      return false;
    }
    const long long i = v.get<long long>();
    if (i < lo || i > hi) {
      c.Add(ptr, rule, v);
      return false;
    }
    *out = static_cast<long>(i);
    return true;
  }
  if (v.is_number_float()) {
    d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && d >= static_cast<double>(lo) && d <= static_cast<double>(hi)) {
      *out = static_cast<long>(d);
      return true;
    }
  }
  c.Add(ptr, rule, v);
  return false;
}

template <typename Int>
bool ReadInteger(Object& o, const std::string& key, long lo, long hi, Int* out, bool required = false) {
  const json* v = o.Get(key);
  if (!v) {
    if (required) {
      o.checker().Add(o.Ptr(key), "is required (an integer within [" + std::to_string(lo) + ", " +
                                      std::to_string(hi) + "])");
    }
    return !required;
  }
  long value = 0;
  if (!CheckInteger(o.checker(), *v, o.Ptr(key), lo, hi, &value)) return false;
  *out = static_cast<Int>(value);
  return true;
}

// Returns the object at `key`, or nullptr (reporting a violation if it is present but not an object).
inline const json* GetObject(Object& o, const std::string& key, bool required = false) {
  const json* v = o.Get(key);
  if (!v) {
    if (required) o.checker().Add(o.Ptr(key), "is required (an object)");
    return nullptr;
  }
  if (!v->is_object()) {
    o.checker().Add(o.Ptr(key), "must be an object", *v);
    return nullptr;
  }
  return v;
}

// Reads an optional string field that must be one of `names` into *out (left unchanged
// when absent). Returns false after reporting a violation.
inline bool ReadChoice(Object& o, const std::string& key, const std::vector<std::string>& names,
                       std::string* out) {
  const json* v = o.Get(key);
  if (!v) return true;
  if (v->is_string()) {
    for (const std::string& name : names) {
      if (*v == name) {
        *out = name;
        return true;
      }
    }
  }
  std::string rule = "must be one of:";
  for (std::size_t i = 0; i < names.size(); ++i) rule += (i ? ", " : " ") + names[i];
  o.checker().Add(o.Ptr(key), rule, *v);
  return false;
}

}  // namespace pkbarrier::api::request_reader

#endif  // PKBARRIER_API_SRC_REQUEST_READER_H_
