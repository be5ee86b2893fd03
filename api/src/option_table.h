// Options declared once: a table of rows (JSON name, the struct member it sets, its rule)
// drives reading a request object, writing its canonical form and the test against the
// OpenAPI schema (tests/api/openapi_test.cc). The tables themselves are in
// option_tables.{h,cc}. Internal to pkbarrier::api.
//
// A row's member is reached through an accessor, a generic lambda `[](auto& s) -> auto&`
// (Member(&S::m) makes one), so that a row may also reach into a nested core struct.
// Tables are built once (function-local statics) and read-only after: thread-safe.
#ifndef PKBARRIER_API_SRC_OPTION_TABLE_H_
#define PKBARRIER_API_SRC_OPTION_TABLE_H_

#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/options.h"
#include "request_reader.h"

namespace pkbarrier::api::options {

inline request_reader::NumberRule RuleOf(const Bounds& bounds, const std::string& text = "") {
  return {text.empty() ? bounds.NumberText() : text, [bounds](double v) { return bounds.Contains(v); }};
}

template <class S>
struct Option {
  std::string name;
  OptionType type = OptionType::kNumber;
  Bounds bounds;
  std::string rule;                  // the violation's rule text
  std::vector<std::string> choices;
  bool required = false;
  std::function<void(S*, const nlohmann::json&)> set;  // for a value that passed the rule
  std::function<nlohmann::json(const S&)> get;
};
template <class S>
using OptionTable = std::vector<Option<S>>;

template <class S, class T>
auto Member(T S::*member) {
  return [member](auto& s) -> auto& { return s.*member; };
}

// A finite number within `bounds`; `rule` replaces the generated text when not empty.
template <class S, class Access>
Option<S> Number(std::string name, Access access, Bounds bounds, std::string rule = "", bool required = false) {
  Option<S> o;
  o.name = std::move(name);
  o.type = OptionType::kNumber;
  o.bounds = bounds;
  o.rule = rule.empty() ? bounds.NumberText() : std::move(rule);
  o.required = required;
  o.set = [access](S* s, const nlohmann::json& v) {
    auto& m = access(*s);
    m = static_cast<std::remove_reference_t<decltype(m)>>(request_reader::ReadDouble(v));
  };
  o.get = [access](const S& s) { return nlohmann::json(access(s)); };
  return o;
}

// An integer within [lo, hi] (an integral float such as 5.0 is accepted too).
template <class S, class Access>
Option<S> Integer(std::string name, Access access, long lo, long hi, bool required = false) {
  Option<S> o;
  o.name = std::move(name);
  o.type = OptionType::kInteger;
  o.bounds = Closed(static_cast<double>(lo), static_cast<double>(hi));
  o.rule = "must be an integer within [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  o.required = required;
  o.set = [access](S* s, const nlohmann::json& v) {
    auto& m = access(*s);
    m = static_cast<std::remove_reference_t<decltype(m)>>(v.get<long>());
  };
  o.get = [access](const S& s) { return nlohmann::json(access(s)); };
  return o;
}

template <class S, class Access>
Option<S> Boolean(std::string name, Access access) {
  Option<S> o;
  o.name = std::move(name);
  o.type = OptionType::kBoolean;
  o.rule = "must be true or false";
  o.set = [access](S* s, const nlohmann::json& v) { access(*s) = v.get<bool>(); };
  o.get = [access](const S& s) { return nlohmann::json(static_cast<bool>(access(s))); };
  return o;
}

// One of `names`, converted by `from`/`to` (core's StringToX / XToString pair).
template <class S, class Access, class From, class To>
Option<S> Choice(std::string name, Access access, std::vector<std::string> names, From from, To to) {
  Option<S> o;
  o.name = std::move(name);
  o.type = OptionType::kChoice;
  o.rule = "must be one of:";
  for (std::size_t i = 0; i < names.size(); ++i) o.rule += (i ? ", " : " ") + names[i];
  o.choices = std::move(names);
  o.set = [access, from](S* s, const nlohmann::json& v) { from(v.get<std::string>(), &access(*s)); };
  o.get = [access, to](const S& s) { return nlohmann::json(to(access(s))); };
  return o;
}

// Checks one present value against a row's rule (reporting a violation at `pointer`);
// the value converted, or nullptr.
bool CheckValue(request_reader::Checker& c, const nlohmann::json& v, const std::string& pointer,
                OptionType type, const Bounds& bounds, const std::string& rule,
                const std::vector<std::string>& choices);

// Reads row `o` from `object` into *out (left unchanged when absent). Returns false when
// the value was rejected, or was required and missing.
template <class S>
bool ReadOption(request_reader::Object& object, const Option<S>& o, S* out) {
  const nlohmann::json* v = object.Get(o.name);
  if (!v) {
    if (o.required) object.checker().Add(object.Ptr(o.name), "is required (" + o.rule + ")");
    return !o.required;
  }
  if (!CheckValue(object.checker(), *v, object.Ptr(o.name), o.type, o.bounds, o.rule, o.choices)) return false;
  o.set(out, *v);
  return true;
}

// Every row of `table`, in order; true when none was rejected.
template <class S>
bool ReadOptions(request_reader::Object& object, const OptionTable<S>& table, S* out) {
  bool ok = true;
  for (const Option<S>& o : table) ok = ReadOption(object, o, out) && ok;
  return ok;
}

// The rows' canonical values, added to the object *out.
template <class S>
void WriteOptions(const OptionTable<S>& table, const S& s, nlohmann::json* out) {
  for (const Option<S>& o : table) (*out)[o.name] = o.get(s);
}
template <class S>
nlohmann::json WriteOptions(const OptionTable<S>& table, const S& s) {
  nlohmann::json out = nlohmann::json::object();
  WriteOptions(table, s, &out);
  return out;
}

// The names of the rows (for "unknown field (…)" notes).
template <class S>
std::vector<std::string> Names(const OptionTable<S>& table) {
  std::vector<std::string> names;
  for (const Option<S>& o : table) names.push_back(o.name);
  return names;
}

template <class S>
std::vector<OptionInfo> Describe(const OptionTable<S>& table, const S& defaults) {
  std::vector<OptionInfo> out;
  for (const Option<S>& o : table) {
    out.push_back({o.name, o.type, o.bounds, o.choices, o.required, o.required ? nlohmann::json() : o.get(defaults)});
  }
  return out;
}

}  // namespace pkbarrier::api::options

#endif  // PKBARRIER_API_SRC_OPTION_TABLE_H_
