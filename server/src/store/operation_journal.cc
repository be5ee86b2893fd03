#include "store/operation_journal.h"

#include <chrono>
#include <map>
#include <utility>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/validation.h"

namespace pkbarrier::server::store {
namespace {

using nlohmann::json;

struct ReasonName {
  OperationError::Reason reason;
  const char* name;
};
constexpr ReasonName kReasons[] = {
    {OperationError::Reason::kCancelledBeforeStart, "cancelled_before_start"},
    {OperationError::Reason::kCancelledByClient, "cancelled_by_client"},
    {OperationError::Reason::kDeadline, "deadline"},
    {OperationError::Reason::kShutdown, "shutdown"},
    {OperationError::Reason::kInternal, "internal"},
    {OperationError::Reason::kOverBudget, "over_budget"},
};
constexpr api::Resource kResources[] = {api::Resource::kOutput, api::Resource::kMemory, api::Resource::kWork};


// The mutable part of an operation's record from its snapshot.
OperationRecord ProgressOf(const OperationSnapshot& s) {
  OperationRecord r;
  r.state = s.state;
  r.progress = s.progress;
  if (s.started) r.start_time_ms = ToEpochMs(s.start_time);
  if (s.done()) r.end_time_ms = ToEpochMs(s.end_time);
  r.result_status = s.result_status;
  if (s.error) r.error_json = OperationErrorToJson(*s.error);
  return r;
}

OperationSnapshot SnapshotOf(const OperationRecord& r) {
  OperationSnapshot s;
  s.state = r.state;
  s.progress = r.progress;
  s.create_time = FromEpochMs(r.create_time_ms);
  s.started = r.start_time_ms.has_value();
  if (r.start_time_ms) s.start_time = FromEpochMs(*r.start_time_ms);
  if (r.end_time_ms) s.end_time = FromEpochMs(*r.end_time_ms);
  s.result_status = r.result_status;
  if (r.error_json) s.error = OperationErrorFromJson(*r.error_json);
  s.version = 1;
  return s;
}

}  // namespace

std::int64_t ToEpochMs(WallClock::time_point t) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
}
WallClock::time_point FromEpochMs(std::int64_t ms) {
  return WallClock::time_point(std::chrono::duration_cast<WallClock::duration>(std::chrono::milliseconds(ms)));
}

std::string OperationErrorToJson(const OperationError& error) {
  json j = {{"deadline_s", error.deadline_s}, {"request_id", error.request_id}};
  for (const ReasonName& r : kReasons) {
    if (r.reason == error.reason) j["reason"] = r.name;
  }
  if (error.over_budget) {
    const api::OverBudget& o = *error.over_budget;
    j["over_budget"] = {{"resource", api::ResourceToString(o.resource)},
                        {"figure", o.figure},
                        {"budget", o.budget},
                        {"measured", o.measured},
                        {"batch", o.batch},
                        {"fields", o.fields},
                        {"basis", o.basis}};
  }
  return j.dump();
}

OperationError OperationErrorFromJson(const std::string& text) {
  OperationError error;  // kInternal unless the text says otherwise
  const json j = json::parse(text, nullptr, false);
  if (!j.is_object()) return error;
  const std::string reason = j.value("reason", "");
  for (const ReasonName& r : kReasons) {
    if (reason == r.name) error.reason = r.reason;
  }
  error.deadline_s = j.value("deadline_s", 0.0);
  error.request_id = j.value("request_id", "");
  if (const auto o = j.find("over_budget"); o != j.end() && o->is_object()) {
    api::OverBudget over;
    const std::string resource = o->value("resource", "");
    for (api::Resource r : kResources) {
      if (resource == api::ResourceToString(r)) over.resource = r;
    }
    over.figure = o->value("figure", 0.0);
    over.budget = o->value("budget", 0.0);
    over.measured = o->value("measured", false);
    over.batch = o->value("batch", false);
    over.fields = o->value("fields", std::vector<std::string>{});
    over.basis = o->value("basis", "");
    error.over_budget = std::move(over);
  }
  return error;
}

std::string OperationSnapshotToJson(const OperationSnapshot& s) {
  json j = {{"state", OperationStateToString(s.state)}, {"progress", s.progress}, {"create_ms", ToEpochMs(s.create_time)}};
  if (s.started) j["start_ms"] = ToEpochMs(s.start_time);
  if (s.done()) j["end_ms"] = ToEpochMs(s.end_time);
  if (s.result_status) j["result_status"] = StatusToString(*s.result_status);
  if (s.error) j["error"] = json::parse(OperationErrorToJson(*s.error));
  return j.dump();
}

OperationSnapshot OperationSnapshotFromJson(const std::string& text) {
  OperationSnapshot s;
  const json j = json::parse(text, nullptr, false);
  constexpr OperationState kStates[] = {OperationState::kQueued, OperationState::kRunning, OperationState::kSucceeded,
                                        OperationState::kFailed, OperationState::kCancelled};
  bool known = false;
  if (j.is_object()) {
    const std::string state = j.value("state", "");
    for (OperationState st : kStates) {
      if (state == OperationStateToString(st)) {
        s.state = st;
        known = true;
      }
    }
  }
  if (!known) {
    s.state = OperationState::kFailed;
    s.error = OperationError{};
    s.end_time = WallClock::now();
    return s;
  }
  s.progress = j.value("progress", 0.0);
  s.create_time = FromEpochMs(j.value("create_ms", std::int64_t{0}));
  s.started = j.contains("start_ms");
  if (s.started) s.start_time = FromEpochMs(j.value("start_ms", std::int64_t{0}));
  if (j.contains("end_ms")) s.end_time = FromEpochMs(j.value("end_ms", std::int64_t{0}));
  if (j.contains("result_status")) {
    Status status = Status::kOk;
    if (StringToStatus(j.value("result_status", ""), &status)) s.result_status = status;
  }
  if (const auto e = j.find("error"); e != j.end()) s.error = OperationErrorFromJson(e->dump());
  if (s.done() && s.state != OperationState::kSucceeded && !s.error) s.error = OperationError{};
  s.version = 1;
  return s;
}

void OperationJournal::Accepted(const Operation& op) {
  const OperationSnapshot s = op.Snapshot();
  OperationRecord r = ProgressOf(s);
  r.id = op.id();
  r.sequence = op.sequence();
  r.computation_id = op.computation()->id();
  r.result_hash = op.result_hash();
  r.kind = op.kind();
  r.request_id = op.request_id();
  r.owner = op.owner();
  r.request_json = op.computation()->analysis().canonical().dump();
  r.create_time_ms = ToEpochMs(s.create_time);
  store_.PutOperation(r);
}

void OperationJournal::Forget(const Operation& op) noexcept {
  try {
    store_.EraseOperation(op.id());
  } catch (...) {  // the row stays: after a restart it runs (at-least-once), nothing is lost
  }
}

void OperationJournal::ComputationChanged(const Computation& computation) {
  store_.UpdateComputation(computation.id(), ProgressOf(computation.Snapshot()));
}

void OperationJournal::OperationChanged(const Operation& op) {
  OperationRecord r = ProgressOf(op.Snapshot());
  r.id = op.id();
  store_.UpdateOperation(r);
}

std::size_t OperationJournal::ExpireDoneBefore(WallClock::time_point before) {
  return store_.EraseOperationsDoneBefore(ToEpochMs(before));
}

OperationJournal::Recovery OperationJournal::Recover() {
  Recovery out;
  out.max_sequence = store_.MaxSequence();
  std::map<std::string, std::shared_ptr<Computation>> unfinished;  // stored computation id → fresh one
  constexpr std::size_t kPage = 1000;
  std::uint64_t after = 0;
  for (;;) {
    const std::vector<OperationRecord> page = store_.ListOperations(after, kPage);
    for (const OperationRecord& r : page) {
      after = r.sequence;
      auto analysis = api::ValidateAnalysisRequest(json::parse(r.request_json, nullptr, false));
      if (!analysis) {
        out.dropped.push_back(r.id);
        continue;
      }
      const OperationSnapshot stored = SnapshotOf(r);
      std::shared_ptr<Computation> computation;
      if (stored.done()) {
        computation = std::make_shared<Computation>(r.computation_id, analysis.value(), r.request_id, stored);
      } else {
        auto& fresh = unfinished[r.computation_id];
        if (!fresh) {
          fresh = std::make_shared<Computation>(r.computation_id, analysis.value(), r.request_id);
          out.to_queue.push_back(fresh);
        }
        fresh->TryAttach();
        computation = fresh;
      }
      out.operations.push_back(
          std::make_shared<Operation>(r.id, r.sequence, computation, r.request_id, FromEpochMs(r.create_time_ms), r.owner));
    }
    if (page.size() < kPage) break;
  }
  return out;
}

}  // namespace pkbarrier::server::store
