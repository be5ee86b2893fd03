// The JSON of an operation (operation_json.h).
#include "routes/operation_json.h"

#include <chrono>
#include <cstdio>
#include <ctime>

#include "problems.h"

namespace pkbarrier::server {

std::string FormatTime(WallClock::time_point t) {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count();
  const std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms % 1000));
  return out;
}

nlohmann::json OperationMetadataJson(const Operation& op, const OperationSnapshot& s) {
  nlohmann::json m = {{"state", OperationStateToString(s.state)},
                      {"progress", s.progress},
                      {"kind", op.kind()},
                      {"create_time", FormatTime(s.create_time)},
                      {"result_hash", op.result_hash()}};
  if (s.result_status) m["result_status"] = StatusToString(*s.result_status);
  if (s.started) m["start_time"] = FormatTime(s.start_time);
  if (s.done()) m["end_time"] = FormatTime(s.end_time);
  if (!op.request_id().empty()) m["request_id"] = op.request_id();
  return m;
}

std::string OperationJsonText(const Operation& op, const OperationSnapshot& s, const CachedResult* result,
                              ResultView view) {
  nlohmann::json j = {{"name", "operations/" + op.id()}, {"done", s.done()}, {"metadata", OperationMetadataJson(op, s)}};
  const bool succeeded = s.state == OperationState::kSucceeded;
  if (s.done() && s.error) j["error"] = problems::OperationProblem(*s.error).document;
  if (succeeded && view == ResultView::kEmbedded && result == nullptr) {
    j["error"] = problems::ResultEvicted(op.result_hash()).document;
  }
  std::string text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (succeeded && view == ResultView::kEmbedded && result != nullptr) {
    text.pop_back();  // '}'
    text += ",\"response\":";
    text += result->body;
    text += '}';
  }
  return text;
}

}  // namespace pkbarrier::server
