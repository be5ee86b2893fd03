#include "pkbarrier/api/json_document.h"

#include <set>
#include <string>

namespace pkbarrier::api {
namespace {

using nlohmann::json;

// Thrown from the parser callback to stop parsing at the first too-deep container
// (nlohmann's parser does not catch exceptions from the callback).
struct TooDeep {
  std::string pointer;
};

// Tracks the JSON Pointer of the value being parsed, the keys seen in each open object
// and the nesting depth. One per parse: the parse is reentrant.
class ParseTracker {
 public:
  ParseTracker(int max_depth, ViolationCollector* duplicates) : max_depth_(max_depth), duplicates_(duplicates) {}

  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start: {
        std::string pointer = NextChildPointer();
        if (static_cast<int>(frames_.size()) + 1 > max_depth_) throw TooDeep{pointer};
        frames_.push_back(Frame{event == json::parse_event_t::array_start, std::move(pointer), {}, {}, 0});
        break;
      }
      case json::parse_event_t::key: {
        Frame& f = frames_.back();
        f.pending_key = parsed.get<std::string>();
        if (!f.keys.insert(f.pending_key).second) {
          duplicates_->Add(AppendPointer(f.pointer, f.pending_key),
                           "duplicate key (each key may appear only once per object)");
        }
        break;
      }
      case json::parse_event_t::value:
        NextChildPointer();  // advances the array index
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames_.pop_back();
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool is_array;
    std::string pointer;
    std::set<std::string> keys;
    std::string pending_key;
    std::size_t next_index;
  };

  std::string NextChildPointer() {
    if (frames_.empty()) return "";
    Frame& f = frames_.back();
    if (f.is_array) return AppendPointer(f.pointer, std::to_string(f.next_index++));
    return AppendPointer(f.pointer, f.pending_key);
  }

  int max_depth_;
  ViolationCollector* duplicates_;  // capped: a body may repeat a key any number of times
  std::vector<Frame> frames_;
};

// nlohmann's messages start with "[json.exception.parse_error.101] "; drop that, and
// make the rest printable (the lexer echoes raw input bytes, which may be invalid UTF-8).
std::string CleanMessage(const std::string& what) {
  std::string s = what;
  if (!s.empty() && s[0] == '[') {
    const std::size_t end = s.find("] ");
    if (end != std::string::npos) s = s.substr(end + 2);
  }
  std::string out;
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7F) {
      static constexpr char kHex[] = "0123456789ABCDEF";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 0xF];
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace

Expected<json, std::vector<Violation>> ParseJsonDocument(std::string_view body, const Limits& limits) {
  if (body.size() > limits.max_body_bytes) {
    return MakeUnexpected(std::vector<Violation>{
        {"",
         "request body is too large: at most " + std::to_string(limits.max_body_bytes) +
             " bytes are accepted",
         json(body.size())}});
  }
  // nlohmann's lexer takes a NUL byte for the end of the input (for C strings): the text
  // after it would be ignored and a truncated request analysed. No JSON text has a raw
  // NUL (inside strings it must be escaped), so the whole body is refused.
  if (const std::size_t nul = body.find('\0'); nul != std::string_view::npos) {
    return MakeUnexpected(std::vector<Violation>{
        {"", "malformed JSON: a NUL byte at offset " + std::to_string(nul) + " (JSON text never contains one)",
         nullptr}});
  }
  std::vector<Violation> duplicates;
  ViolationCollector collector(&duplicates);
  ParseTracker tracker(limits.max_depth, &collector);
  json document;
  try {
    document = json::parse(body.begin(), body.end(),
                           [&tracker](int depth, json::parse_event_t event, json& parsed) {
                             return tracker(depth, event, parsed);
                           });
  } catch (const TooDeep& e) {
    return MakeUnexpected(std::vector<Violation>{
        {e.pointer,
         "nesting deeper than " + std::to_string(limits.max_depth) +
             " levels of arrays and objects is not accepted",
         nullptr}});
  } catch (const json::out_of_range& e) {
    return MakeUnexpected(
        std::vector<Violation>{{"", "number out of range: " + CleanMessage(e.what()), nullptr}});
  } catch (const json::exception& e) {
    return MakeUnexpected(
        std::vector<Violation>{{"", "malformed JSON: " + CleanMessage(e.what()), nullptr}});
  }
  if (collector.total() > 0) {
    collector.Finish();
    return MakeUnexpected(std::move(duplicates));
  }
  return document;
}

}  // namespace pkbarrier::api
