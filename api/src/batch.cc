#include "pkbarrier/api/batch.h"

#include <map>
#include <utility>

#include "pkbarrier/api/validation.h"

namespace pkbarrier::api {
namespace {

using Json = nlohmann::json;

std::string Dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

struct Expansion {
  std::vector<Json> items;
  std::vector<Violation> violations;
};

// The cartesian product of the sweep's axes applied to `base`, or the sweep's violations.
void ExpandSweep(const Json& body, Expansion* out) {
  std::vector<Violation>& violations = out->violations;
  const Json& base = body.contains("base") ? body["base"] : Json();
  const Json& sweep = body.contains("sweep") ? body["sweep"] : Json();
  if (!base.is_object()) violations.push_back({"/base", "must be an analysis request object", nullptr});
  if (!sweep.is_object() || sweep.empty()) {
    violations.push_back({"/sweep", "must be an object mapping JSON Pointers to arrays of values", nullptr});
  }
  if (!violations.empty()) return;
  std::vector<std::pair<Json::json_pointer, Json>> axes;
  std::size_t total = 1;
  for (const auto& [pointer, values] : sweep.items()) {
    const std::string field = AppendPointer("/sweep", pointer);
    Json::json_pointer p;
    try {
      p = Json::json_pointer(pointer);
    } catch (const std::exception&) {
      violations.push_back({field, "must be a JSON Pointer such as /game/pursuer/speed_ft_s", nullptr});
      continue;
    }
    if (pointer.empty()) {
      violations.push_back({field, "must point into the request, not replace it", nullptr});
      continue;
    }
    if (!values.is_array() || values.empty()) {
      violations.push_back({field, "must be a non-empty array of values", nullptr});
      continue;
    }
    total *= values.size();
    if (total > kMaxBatchItems) {
      violations.push_back({"/sweep", "the cartesian product must have at most 1000 items", nullptr});
      break;
    }
    axes.emplace_back(p, values);
  }
  if (!violations.empty()) return;
  std::vector<std::size_t> index(axes.size(), 0);
  for (std::size_t n = 0; n < total; ++n) {
    Json item = base;
    bool ok = true;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      try {
        item[axes[a].first] = axes[a].second[index[a]];
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok) {
      violations.push_back({"/sweep", "a pointer does not lead into an object of the request", nullptr});
      return;
    }
    out->items.push_back(std::move(item));
    for (std::size_t a = axes.size(); a-- > 0;) {  // last axis fastest
      if (++index[a] < axes[a].second.size()) break;
      index[a] = 0;
    }
  }
}

// The items and the body's own violations. An unknown member does not stop the items
// from being found (and, by ValidateBatch, checked).
Expansion Expand(const Json& body) {
  Expansion out;
  if (!body.is_object()) {
    out.violations.push_back(
        {"", "must be an object {\"items\": [...]} or {\"base\": {...}, \"sweep\": {...}}", nullptr});
    return out;
  }
  for (const auto& [key, value] : body.items()) {
    if (key != "items" && key != "base" && key != "sweep") out.violations.push_back({"/" + key, "unknown field", nullptr});
  }
  const bool has_items = body.contains("items");
  const bool has_sweep = body.contains("base") || body.contains("sweep");
  if (has_items == has_sweep) {
    out.violations.push_back({"", "exactly one of \"items\" or \"base\" + \"sweep\" is required", nullptr});
  } else if (has_items) {
    const Json& list = body["items"];
    if (!list.is_array() || list.empty() || list.size() > kMaxBatchItems) {
      out.violations.push_back({"/items", "must be an array of 1 to 1000 analysis requests", nullptr});
    } else {
      for (const auto& item : list) out.items.push_back(item);
    }
  } else {
    ExpandSweep(body, &out);
  }
  return out;
}

}  // namespace

Expected<std::vector<Json>, std::vector<Violation>> ExpandBatch(const Json& body) {
  Expansion e = Expand(body);
  if (!e.violations.empty()) return MakeUnexpected(std::move(e.violations));
  return std::move(e.items);
}

Expected<std::vector<std::shared_ptr<const ResolvedAnalysis>>, std::vector<Violation>> ValidateBatch(const Json& body) {
  Expansion e = Expand(body);
  std::vector<Violation>& violations = e.violations;
  std::vector<std::shared_ptr<const ResolvedAnalysis>> requests;
  for (std::size_t i = 0; i < e.items.size() && violations.size() < kMaxBatchViolations; ++i) {
    // The one place where a batch item is validated as an analysis request.
    auto r = ValidateAnalysisRequest(e.items[i]);
    if (!r) {
      for (Violation v : r.error()) {
        v.field = "/items/" + std::to_string(i) + v.field;
        violations.push_back(std::move(v));
      }
    } else {
      requests.push_back(std::move(r.value()));
    }
  }
  if (!violations.empty()) {
    if (violations.size() > kMaxBatchViolations) violations.resize(kMaxBatchViolations);
    return MakeUnexpected(std::move(violations));
  }
  return requests;
}

std::string RenderBatch(const std::string& id, const std::string& create_time, const std::vector<BatchItemView>& views) {
  Json items = Json::array();
  std::map<std::string, int> counts = {{"queued", 0}, {"running", 0}, {"succeeded", 0}, {"failed", 0}, {"cancelled", 0}};
  int not_ok = 0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const BatchItemView& v = views[i];
    Json j = {{"index", i}, {"result_hash", v.result_hash}, {"state", v.state}};
    if (v.operation) j["operation"] = *v.operation;
    if (v.progress) j["progress"] = *v.progress;
    if (v.error) j["error"] = *v.error;
    if (!v.status.empty()) {
      j["status"] = v.status;
      if (v.status != "ok") ++not_ok;
    }
    ++counts[v.state];
    items.push_back(std::move(j));
  }
  const int total = static_cast<int>(views.size());
  const bool done = counts["queued"] + counts["running"] == 0;
  std::string state;
  if (!done) {
    state = counts["running"] + counts["succeeded"] + counts["failed"] + counts["cancelled"] > 0 ? "running" : "queued";
  } else if (counts["succeeded"] == total) {
    state = "succeeded";
  } else if (counts["succeeded"] == 0) {
    state = "failed";
  } else {
    state = "partially_succeeded";
  }
  Json j = {{"name", "batches/" + id},
            {"create_time", create_time},
            {"done", done},
            {"state", state},
            {"counts", {{"total", total}, {"not_ok_results", not_ok}}},
            {"items", std::move(items)}};
  for (const auto& [k, v] : counts) j["counts"][k] = v;
  return Dump(j);
}

std::string RenderBatchResultLine(std::size_t index, const std::string& result_hash,
                                  const std::optional<std::string>& operation, const std::string& state,
                                  const std::string* result, const Json* error) {
  std::string line = "{\"index\":" + std::to_string(index) + ",\"result_hash\":\"" + result_hash + "\"";
  if (operation) line += ",\"operation\":\"" + *operation + "\"";
  line += ",\"state\":\"" + state + "\"";
  if (result) {
    line += ",\"result\":" + *result;
  } else if (error) {
    line += ",\"error\":" + Dump(*error);
  }
  return line + "}";
}

}  // namespace pkbarrier::api
