#include "pkbarrier/api/batch.h"

#include <functional>
#include <map>
#include <optional>
#include <utility>

#include "pkbarrier/api/validation.h"

namespace pkbarrier::api {
namespace {

using Json = nlohmann::json;

std::string Dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

// Receives the batch's items in order, one at a time; false stops the walk.
using ItemVisitor = std::function<bool(std::size_t index, const Json& item)>;

// A sweep's axes, checked: the JSON Pointers and their value lists (views into the body).
struct Axis {
  Json::json_pointer pointer;
  const Json* values;
};

// The sweep's axes, or false after reporting why there are none. The product is checked
// against kMaxBatchItems before any item exists.
bool SweepAxes(const Json& body, ViolationCollector& c, std::vector<Axis>* axes) {
  const Json* base = body.contains("base") ? &body["base"] : nullptr;
  const Json* sweep = body.contains("sweep") ? &body["sweep"] : nullptr;
  const std::size_t before = c.total();
  if (!base || !base->is_object()) c.Add("/base", "must be an analysis request object");
  if (!sweep || !sweep->is_object() || sweep->empty()) {
    c.Add("/sweep", "must be an object mapping JSON Pointers to arrays of values");
  }
  if (c.total() > before) return false;
  std::size_t total = 1;
  for (const auto& [pointer, values] : sweep->items()) {
    const std::string field = AppendPointer("/sweep", pointer);
    Json::json_pointer p;
    try {
      p = Json::json_pointer(pointer);
    } catch (const std::exception&) {
      c.Add(field, "must be a JSON Pointer such as /game/pursuer/speed_ft_s");
      continue;
    }
    if (pointer.empty()) {
      c.Add(field, "must point into the request, not replace it");
      continue;
    }
    if (!values.is_array() || values.empty()) {
      c.Add(field, "must be a non-empty array of values");
      continue;
    }
    total *= values.size();
    if (total > kMaxBatchItems) {
      c.Add("/sweep", "the cartesian product must have at most " + std::to_string(kMaxBatchItems) + " items");
      break;
    }
    axes->push_back({p, &values});
  }
  return c.total() == before;
}

// Walks the cartesian product of the sweep's axes applied to the base (the last axis
// fastest): each item is a copy of the base with its values set, built when it is visited
// and dropped after, so that the walk holds one item at a time whatever the base's size.
void WalkSweep(const Json& body, const std::vector<Axis>& axes, ViolationCollector& c, const ItemVisitor& visit) {
  const Json& base = body["base"];
  std::size_t total = 1;
  for (const Axis& a : axes) total *= a.values->size();
  std::vector<std::size_t> index(axes.size(), 0);
  for (std::size_t n = 0; n < total; ++n) {
    Json item = base;
    try {
      for (std::size_t a = 0; a < axes.size(); ++a) item[axes[a].pointer] = (*axes[a].values)[index[a]];
    } catch (const std::exception&) {
      c.Add("/sweep", "a pointer does not lead into an object of the request");
      return;
    }
    if (!visit(n, item)) return;
    for (std::size_t a = axes.size(); a-- > 0;) {  // last axis fastest
      if (++index[a] < axes[a].values->size()) break;
      index[a] = 0;
    }
  }
}

// The body's own violations (into `c`) and its items (to `visit`). An unknown member does
// not stop the items from being walked (and, by ValidateBatch, checked).
void WalkBatch(const Json& body, ViolationCollector& c, const ItemVisitor& visit) {
  if (!body.is_object()) {
    c.Add("", "must be an object {\"items\": [...]} or {\"base\": {...}, \"sweep\": {...}}");
    return;
  }
  for (const auto& [key, value] : body.items()) {
    if (key != "items" && key != "base" && key != "sweep") c.Add(AppendPointer("", key), "unknown field");
  }
  const bool has_items = body.contains("items");
  const bool has_sweep = body.contains("base") || body.contains("sweep");
  if (has_items == has_sweep) {
    c.Add("", "exactly one of \"items\" or \"base\" + \"sweep\" is required");
  } else if (has_items) {
    const Json& list = body["items"];
    if (!list.is_array() || list.empty() || list.size() > kMaxBatchItems) {
      c.Add("/items", "must be an array of 1 to " + std::to_string(kMaxBatchItems) + " analysis requests");
      return;
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (!visit(i, list[i])) return;
    }
  } else {
    std::vector<Axis> axes;
    if (SweepAxes(body, c, &axes)) WalkSweep(body, axes, c, visit);
  }
}

// The refusal of a batch whose items' sum passes the batch budget.
OverBudget BatchOverBudget(Resource resource, double figure, double limit, std::size_t items) {
  OverBudget o;
  o.resource = resource;
  o.figure = figure;
  o.budget = limit;
  o.batch = true;
  o.fields = {"/items"};
  o.basis = "the sum over the first " + std::to_string(items) + " items";
  return o;
}

}  // namespace

Expected<std::vector<Json>, std::vector<Violation>> ExpandBatch(const Json& body) {
  std::vector<Violation> violations;
  ViolationCollector c(&violations);
  std::vector<Json> items;
  WalkBatch(body, c, [&items](std::size_t, const Json& item) {
    items.push_back(item);
    return true;
  });
  if (c.total() > 0) {
    c.Finish();
    return MakeUnexpected(std::move(violations));
  }
  return items;
}

Expected<std::vector<std::shared_ptr<const ResolvedAnalysis>>, Refusal> ValidateBatch(const Json& body,
                                                                                       const Budget& budget) {
  Refusal refusal;
  ViolationCollector c(&refusal.violations);
  std::vector<std::shared_ptr<const ResolvedAnalysis>> requests;
  double output = 0.0, retained = 0.0, work = 0.0;
  std::optional<std::size_t> stopped_after;  // the item at which the violation cap stopped the walk
  WalkBatch(body, c, [&](std::size_t i, const Json& item) {
    // The one place where a batch item is validated as an analysis request.
    auto r = ValidateAnalysisRequest(item);
    const std::string prefix = "/items/" + std::to_string(i);
    if (!r) {
      for (Violation& v : r.error()) c.Add(prefix + v.field, std::move(v.rule), v.value);
      if (c.total() <= kMaxViolations) return true;
      stopped_after = i;  // past the cap: the rest is not read
      return false;
    }
    if (c.total() > 0 || refusal.over_budget) return true;  // refused already: only look for violations
    const Cost cost = EstimateCost(*r.value());
    if (auto over = CheckBudget(cost, budget)) {
      for (std::string& f : over->fields) f = prefix + f;
      refusal.over_budget = std::move(over);
      requests.clear();
      return true;
    }
    output += cost.output.value;
    work += cost.work.value;
    retained += cost.request_bytes;
    // The batch keeps its resolved requests until every item has run: they count against
    // the memory budget, and so the batch never holds more than that while it is read.
    if (retained > budget.max_memory_bytes) {
      refusal.over_budget = BatchOverBudget(Resource::kMemory, retained, budget.max_memory_bytes, i + 1);
      refusal.over_budget->basis = "the resolved requests the batch keeps, " + refusal.over_budget->basis;
    } else if (output > budget.max_batch_output_bytes) {
      refusal.over_budget = BatchOverBudget(Resource::kOutput, output, budget.max_batch_output_bytes, i + 1);
    } else if (work > budget.max_batch_work_s) {
      refusal.over_budget = BatchOverBudget(Resource::kWork, work, budget.max_batch_work_s, i + 1);
    }
    if (refusal.over_budget) {
      requests.clear();
    } else {
      requests.push_back(std::move(r.value()));
    }
    return true;
  });
  if (c.total() > 0) {
    c.Finish();
    if (stopped_after) {
      refusal.violations.back().rule += " (the items after /items/" + std::to_string(*stopped_after) + " were not checked)";
    }
    refusal.over_budget.reset();  // the violations come first
    return MakeUnexpected(std::move(refusal));
  }
  if (refusal.over_budget) return MakeUnexpected(std::move(refusal));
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
