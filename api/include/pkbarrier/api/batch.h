// Batches (POST /v1/batches): the request logic and the documents, without HTTP.
//
// A batch body is either {"items": [request, ...]} or {"base": request, "sweep": {JSON
// Pointer: [value, ...] | {"from", "to", "step"}, ...}}, the sweep standing for the
// cartesian product of its axes applied to the base (the last axis varies fastest; a range
// is from + k·step up to to, api/README.md "Batches"). At most kMaxBatchItems items.
//
// The batch document (GET /v1/batches/{id}) and the lines of its results stream are
// rendered here from plain views of the items, which the server fills from its
// operations and cache.
//
// Pure functions of their arguments: safe from any thread.
#ifndef PKBARRIER_API_BATCH_H_
#define PKBARRIER_API_BATCH_H_

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/expected.h"
#include "pkbarrier/api/cost.h"
#include "pkbarrier/api/resolved_analysis.h"
#include "pkbarrier/api/validation.h"
#include "pkbarrier/api/violation.h"

namespace pkbarrier::api {

inline constexpr std::size_t kMaxBatchItems = 1000;
// A batch that fails validation lists at most this many violations (and one line more that
// says how many were not listed): the cap of every request (violation.h).
inline constexpr std::size_t kMaxBatchViolations = kMaxViolations;

// The request documents `body` stands for, in item order (not validated as requests): every
// item at once, for tests and tools (ValidateBatch never holds more than one item document).
// Violations name the body's own fields: unknown members, the shape, a sweep pointer that
// is malformed or does not lead into an object, the item limit (checked on the sweep's
// product before any item is built).
Expected<std::vector<nlohmann::json>, std::vector<Violation>> ExpandBatch(const nlohmann::json& body);

// The validated, resolved request of every item, in item order, within `budget`.
// Each item is built (a sweep's: a copy of the base with its values), validated and
// dropped in turn; only its resolved request is kept, so that a batch holds one item
// document at a time whatever its base's size.
// Refused with violations: those of the body's shape followed by each item's own, prefixed
// with "/items/N" (N the item's index, a sweep's too); the walk stops at the violation cap.
// Refused over budget (when no item has a violation): an item's own prediction over the
// budget (its fields prefixed "/items/N"), or the sum over the items of the outputs
// (max_batch_output_bytes), of the work (max_batch_work_s) or of the resolved requests the
// batch keeps (max_memory_bytes); the sums are checked as the items are read, and the walk
// keeps nothing once one passes.
Expected<std::vector<std::shared_ptr<const ResolvedAnalysis>>, Refusal> ValidateBatch(const nlohmann::json& body,
                                                                                       const Budget& budget);

// The swept parameters of a batch's items: the sweep's pointers (in the order the items are
// walked: sorted as strings, the last fastest) and for each item {pointer: its value}; a
// list of items has no pointers and {} for each item. Of a body that ValidateBatch accepts
// (nothing for one that it refuses).
struct BatchParameters {
  std::vector<std::string> pointers;
  std::vector<nlohmann::json> items;
};
BatchParameters BatchParametersOf(const nlohmann::json& body);

// What the batch document says of one item.
struct BatchItemView {
  std::string result_hash;
  // queued, running, succeeded, failed, cancelled (a cache hit at submission: succeeded).
  std::string state;
  // The result's status (ok, no_solution, ...) when known; empty otherwise.
  std::string status;
  // The operation computing it ("operations/{id}") and its progress in [0, 1]; unset
  // for an item answered from the cache at submission.
  std::optional<std::string> operation;
  std::optional<double> progress;
  std::optional<nlohmann::json> error;  // the operation's problem document
};

// The batch document: {"name": "batches/{id}", "create_time", "done", "state" (queued,
// running, succeeded, failed, partially_succeeded), "counts": {"total", "not_ok_results",
// one per item state}, "items": [{"index", "result_hash", "state", ...}]} as compact text.
std::string RenderBatch(const std::string& id, const std::string& create_time, const std::vector<BatchItemView>& items);

// One line of the results stream (NDJSON, without the newline), written once the item is
// done: {"index", "result_hash", ["operation",] "state", "result" | "error"}. `result`
// is the result document's text (spliced in as it is); neither given: no such member.
std::string RenderBatchResultLine(std::size_t index, const std::string& result_hash,
                                  const std::optional<std::string>& operation, const std::string& state,
                                  const std::string* result, const nlohmann::json* error);

// One row of a batch summary (GET /v1/batches/{id}/summary): an item's state, its result's
// status and the summary of its result document.
struct BatchSummaryRow {
  std::string result_hash;
  std::string state;                                 // as BatchItemView::state
  std::string status;                                // the result's status; empty when not known
  nlohmann::json params = nlohmann::json::object();  // BatchParameters::items of the item
  nlohmann::json summary;                            // the document's summary (SummaryOfDocument); null: none
};

// The batch summary document: {"batch": id, "name": "batches/{id}", "pointers", "figures"
// (SummaryScalarFigures), "columns" (the CSV's), "rows": [{"item", "result_hash", "state",
// "status" (null when not known), "params" {pointer: value}, "summary" (the document's
// summary object when the status is ok, else null)}]} as compact text.
std::string RenderBatchSummary(const std::string& id, const std::vector<std::string>& pointers,
                               const std::vector<BatchSummaryRow>& rows);
// The same rows as RFC 4180 CSV (CRLF line ends, a header): item,state,status, one column
// per swept pointer (its value; text as it is, other JSON as compact JSON), one per scalar
// figure (SummaryScalarFigures); an empty cell for a missing value: a status not ok, a
// figure null or absent (the kind lacks it). Fields with a comma, a quote or a line end are
// quoted, their quotes doubled.
std::string RenderBatchSummaryCsv(const std::vector<std::string>& pointers, const std::vector<BatchSummaryRow>& rows);
// The `summary` member of a result document's text, without building the rest of it; null
// when the text is not a JSON object or has no summary.
nlohmann::json SummaryOfDocument(const std::string& document);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_BATCH_H_
