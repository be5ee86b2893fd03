#include "pkbarrier/api/batch.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <utility>

#include "pkbarrier/api/summary.h"
#include "pkbarrier/api/validation.h"

namespace pkbarrier::api {
namespace {

using Json = nlohmann::json;

std::string Dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

// Receives the batch's items in order, one at a time; false stops the walk.
using ItemVisitor = std::function<bool(std::size_t index, const Json& item)>;

// A sweep's axes, checked: the JSON Pointers and their values (a list as given, a range
// expanded).
struct Axis {
  std::string key;  // the pointer as the body spells it
  Json::json_pointer pointer;
  Json values;  // a non-empty array
};

// The decimal places of `x`: the fewest (≤ 15) after which it is its own decimal rounding,
// or -1 when there are more.
int DecimalPlaces(double x) {
  double scale = 1.0;
  for (int d = 0; d <= 15; ++d, scale *= 10.0) {
    if (std::round(x * scale) / scale == x) return d;
  }
  return -1;
}

// The values of a range {"from", "to", "step"} (api/README.md "Batches"): from + k·step for
// k = 0 … n − 1, n = floor((to − from)/step + 1e-9) + 1 (so `to` is included when it lies on
// the grid, to a relative 1e-9 of a step, and never passed: a last value past it is `to`), each
// rounded to the decimal places of from and step (0.1 + 2 × 0.1 is 0.3); integers when from
// and step are. Values must increase (a step below from's precision is refused at …/step).
// False after reporting why to `c` (fields under `field`).
bool ExpandRange(const Json& range, const std::string& field, ViolationCollector& c, Json* values) {
  const std::size_t before = c.total();
  for (const auto& [key, value] : range.items()) {
    if (key != "from" && key != "to" && key != "step") c.Add(AppendPointer(field, key), "unknown field (a range has from, to, step)");
  }
  for (const char* key : {"from", "to", "step"}) {
    if (!range.contains(key)) {
      c.Add(AppendPointer(field, key), "is required: a range is {\"from\": number, \"to\": number, \"step\": number}");
    } else if (!range[key].is_number()) {
      c.Add(AppendPointer(field, key), "must be a number", range[key]);
    }
  }
  if (c.total() > before) return false;
  const double from = range["from"].get<double>(), to = range["to"].get<double>(), step = range["step"].get<double>();
  if (!(step > 0.0)) {
    c.Add(AppendPointer(field, "step"), "must be > 0", range["step"]);
  } else if (to < from) {
    c.Add(AppendPointer(field, "to"), "must be >= from (" + range["from"].dump() + ")", range["to"]);
  }
  if (c.total() > before) return false;
  const double span = (to - from) / step + 1e-9;
  if (!(span < static_cast<double>(kMaxBatchItems))) {  // also an infinite quotient
    c.Add(AppendPointer(field, "step"),
          "gives more than " + std::to_string(kMaxBatchItems) + " values (the batch's cap) from " + range["from"].dump() +
              " to " + range["to"].dump(),
          range["step"]);
    return false;
  }
  const std::size_t n = static_cast<std::size_t>(std::floor(span)) + 1;
  const int from_places = DecimalPlaces(from), step_places = DecimalPlaces(step);
  const int places = from_places < 0 || step_places < 0 ? -1 : std::max(from_places, step_places);
  const double scale = places < 0 ? 1.0 : std::pow(10.0, places);
  // Integers when from and step are, and every value is exact as a double.
  const bool integers = range["from"].is_number_integer() && range["step"].is_number_integer() &&
                        std::abs(from) + static_cast<double>(n) * step < 9e15;
  *values = Json::array();
  for (std::size_t k = 0; k < n; ++k) {
    if (integers) {
      values->push_back(range["from"].get<std::int64_t>() + static_cast<std::int64_t>(k) * range["step"].get<std::int64_t>());
      continue;
    }
    double v = from + static_cast<double>(k) * step;
    // Rounded only where the decimal rounding is exact arithmetic (|v|·scale < 2^53): beyond,
    // v has no digits after the point to round, and v·scale could overflow.
    if (places >= 0 && std::abs(v) * scale < 9007199254740992.0) v = std::round(v * scale) / scale;
    v = std::min(v, to);  // the 1e-9 tolerance never takes the last value past `to`
    if (k > 0 && !(v > values->back().get<double>())) {
      c.Add(AppendPointer(field, "step"),
            "is too small for the magnitude of from: the values " + Json(values->back()).dump() + " and " +
                Json(v).dump() + " do not increase",
            range["step"]);
      return false;
    }
    values->push_back(v);
  }
  return true;
}

// The sweep's axes, or false after reporting why there are none. The product is checked
// against kMaxBatchItems before any item exists.
bool SweepAxes(const Json& body, ViolationCollector& c, std::vector<Axis>* axes) {
  const Json* base = body.contains("base") ? &body["base"] : nullptr;
  const Json* sweep = body.contains("sweep") ? &body["sweep"] : nullptr;
  const std::size_t before = c.total();
  if (!base || !base->is_object()) c.Add("/base", "must be an analysis request object");
  if (!sweep || !sweep->is_object() || sweep->empty()) {
    c.Add("/sweep", "must be an object mapping JSON Pointers to arrays of values or ranges {from, to, step}");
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
    Axis axis{pointer, p, Json::array()};
    if (values.is_object()) {
      if (!ExpandRange(values, field, c, &axis.values)) continue;
    } else if (!values.is_array() || values.empty()) {
      c.Add(field, "must be a non-empty array of values or a range {\"from\", \"to\", \"step\"}");
      continue;
    } else {
      axis.values = values;
    }
    total *= axis.values.size();
    if (total > kMaxBatchItems) {
      c.Add("/sweep", "the cartesian product must have at most " + std::to_string(kMaxBatchItems) + " items");
      break;
    }
    axes->push_back(std::move(axis));
  }
  return c.total() == before;
}

// Calls visit(n, index) for each item n of the axes' cartesian product (index: one value per
// axis), the last axis fastest; false from visit stops.
void ForEachCombination(const std::vector<Axis>& axes,
                        const std::function<bool(std::size_t, const std::vector<std::size_t>&)>& visit) {
  std::size_t total = 1;
  for (const Axis& a : axes) total *= a.values.size();
  std::vector<std::size_t> index(axes.size(), 0);
  for (std::size_t n = 0; n < total; ++n) {
    if (!visit(n, index)) return;
    for (std::size_t a = axes.size(); a-- > 0;) {  // last axis fastest
      if (++index[a] < axes[a].values.size()) break;
      index[a] = 0;
    }
  }
}

// Walks the cartesian product of the sweep's axes applied to the base (the last axis
// fastest): each item is a copy of the base with its values set, built when it is visited
// and dropped after, so that the walk holds one item at a time whatever the base's size.
void WalkSweep(const Json& body, const std::vector<Axis>& axes, ViolationCollector& c, const ItemVisitor& visit) {
  const Json& base = body["base"];
  ForEachCombination(axes, [&](std::size_t n, const std::vector<std::size_t>& index) {
    Json item = base;
    try {
      for (std::size_t a = 0; a < axes.size(); ++a) item[axes[a].pointer] = axes[a].values[index[a]];
    } catch (const std::exception&) {
      c.Add("/sweep", "a pointer does not lead into an object of the request");
      return false;
    }
    return visit(n, item);
  });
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
    Refusal violations;  // the violations come first: no over-budget with them
    violations.violations = std::move(refusal.violations);
    return MakeUnexpected(std::move(violations));
  }
  if (refusal.over_budget) return MakeUnexpected(std::move(refusal));
  return requests;
}

BatchParameters BatchParametersOf(const Json& body) {
  BatchParameters out;
  if (!body.is_object()) return out;
  if (body.contains("items")) {
    const Json& list = body["items"];
    if (list.is_array()) out.items.assign(list.size(), Json::object());
    return out;
  }
  std::vector<Violation> violations;
  ViolationCollector c(&violations);
  std::vector<Axis> axes;
  if (!SweepAxes(body, c, &axes)) return out;
  for (const Axis& a : axes) out.pointers.push_back(a.key);
  ForEachCombination(axes, [&](std::size_t, const std::vector<std::size_t>& index) {
    Json params = Json::object();
    for (std::size_t a = 0; a < axes.size(); ++a) params[axes[a].key] = axes[a].values[index[a]];
    out.items.push_back(std::move(params));
    return true;
  });
  return out;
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

namespace {

// A CSV field (RFC 4180): quoted when it holds a comma, a quote or a line end.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// A JSON value as a CSV cell: a string as it is, null as empty, the rest compact JSON
// (numbers in their shortest round-trip form).
std::string CsvCell(const Json& value) {
  if (value.is_null()) return {};
  return CsvField(value.is_string() ? value.get<std::string>() : Dump(value));
}

std::vector<std::string> SummaryColumns(const std::vector<std::string>& pointers) {
  std::vector<std::string> columns = {"item", "state", "status"};
  columns.insert(columns.end(), pointers.begin(), pointers.end());
  const std::vector<std::string>& figures = SummaryScalarFigures();
  columns.insert(columns.end(), figures.begin(), figures.end());
  return columns;
}

bool RowIsOk(const BatchSummaryRow& r) { return r.status == "ok" && r.summary.is_object(); }

}  // namespace

std::string RenderBatchSummary(const std::string& id, const std::vector<std::string>& pointers,
                               const std::vector<BatchSummaryRow>& rows) {
  Json out_rows = Json::array();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const BatchSummaryRow& r = rows[i];
    out_rows.push_back({{"item", i},
                        {"result_hash", r.result_hash},
                        {"state", r.state},
                        {"status", r.status.empty() ? Json(nullptr) : Json(r.status)},
                        {"params", r.params},
                        {"summary", RowIsOk(r) ? r.summary : Json(nullptr)}});
  }
  return Dump({{"batch", id},
               {"name", "batches/" + id},
               {"pointers", pointers},
               {"figures", SummaryScalarFigures()},
               {"columns", SummaryColumns(pointers)},
               {"rows", std::move(out_rows)}});
}

std::string RenderBatchSummaryCsv(const std::vector<std::string>& pointers, const std::vector<BatchSummaryRow>& rows) {
  std::string csv;
  const std::vector<std::string> columns = SummaryColumns(pointers);
  for (std::size_t c = 0; c < columns.size(); ++c) csv += (c ? "," : "") + CsvField(columns[c]);
  csv += "\r\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const BatchSummaryRow& r = rows[i];
    csv += std::to_string(i) + "," + CsvField(r.state) + "," + CsvField(r.status);
    for (const std::string& p : pointers) {
      const auto it = r.params.is_object() ? r.params.find(p) : r.params.end();
      csv += "," + (r.params.is_object() && it != r.params.end() ? CsvCell(*it) : std::string());
    }
    for (const std::string& f : SummaryScalarFigures()) {
      const std::optional<double> v = RowIsOk(r) ? ScalarFigure(r.summary, f) : std::nullopt;
      csv += "," + (v ? Dump(Json(*v)) : std::string());
    }
    csv += "\r\n";
  }
  return csv;
}

Json SummaryOfDocument(const std::string& document) {
  // Keeps only the top-level member "summary": every other member is skipped as it is read.
  const Json::parser_callback_t keep_summary = [](int depth, Json::parse_event_t event, Json& parsed) {
    return !(depth == 1 && event == Json::parse_event_t::key && parsed != Json("summary"));
  };
  const Json j = Json::parse(document, keep_summary, false);
  if (!j.is_object()) return nullptr;
  const auto it = j.find("summary");
  return it == j.end() ? Json(nullptr) : *it;
}

}  // namespace pkbarrier::api
