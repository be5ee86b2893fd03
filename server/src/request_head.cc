#include "request_head.h"

#include <algorithm>
#include <cctype>

namespace pkbarrier::server {
namespace {

constexpr std::string_view kEndOfHead = "\r\n\r\n";

// RFC 9110 §5.6.2: tchar.
bool IsTokenChar(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (std::isalnum(u)) return true;
  return std::string_view("!#$%&'*+-.^_`|~").find(c) != std::string_view::npos;
}

bool IsToken(std::string_view s) { return !s.empty() && std::all_of(s.begin(), s.end(), IsTokenChar); }

bool EqualsIgnoringCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Whether the comma-separated list `value` has the token `item` (case-insensitive).
bool ListHas(std::string_view value, std::string_view item) {
  while (!value.empty()) {
    const std::size_t comma = value.find(',');
    if (EqualsIgnoringCase(Trim(value.substr(0, comma)), item)) return true;
    if (comma == std::string_view::npos) break;
    value.remove_prefix(comma + 1);
  }
  return false;
}

// The methods of RFC 9110 §9 and PATCH: the ones cpp-httplib parses. Any other is 501.
bool IsKnownMethod(std::string_view m) {
  for (std::string_view known : {"GET", "HEAD", "POST", "PUT", "DELETE", "CONNECT", "OPTIONS", "TRACE", "PATCH"}) {
    if (m == known) return true;
  }
  return false;
}

RequestFrame Refused(RequestFrame frame, HeadError error) {
  frame.status = RequestFrame::Status::kRefused;
  frame.error = error;
  return frame;
}

// Parses "method SP target SP HTTP/x.y" into `frame` (method and target even when the
// version is refused).
HeadError ParseRequestLine(std::string_view line, RequestFrame* frame) {
  const std::size_t sp1 = line.find(' ');
  const std::size_t sp2 = sp1 == std::string_view::npos ? sp1 : line.find(' ', sp1 + 1);
  if (sp2 == std::string_view::npos || line.find(' ', sp2 + 1) != std::string_view::npos) {
    return HeadError::kMalformedRequestLine;
  }
  const std::string_view method = line.substr(0, sp1), target = line.substr(sp1 + 1, sp2 - sp1 - 1),
                         version = line.substr(sp2 + 1);
  if (!IsToken(method) || target.empty()) return HeadError::kMalformedRequestLine;
  for (char c : target) {
    if (static_cast<unsigned char>(c) <= 0x20 || c == 0x7f) return HeadError::kMalformedRequestLine;
  }
  frame->method = std::string(method);
  frame->target = std::string(target);
  if (version.size() != 8 || version.substr(0, 5) != "HTTP/" || !std::isdigit(static_cast<unsigned char>(version[5])) ||
      version[6] != '.' || !std::isdigit(static_cast<unsigned char>(version[7]))) {
    return HeadError::kMalformedRequestLine;
  }
  if (version != "HTTP/1.1" && version != "HTTP/1.0") return HeadError::kVersionNotSupported;
  if (!IsKnownMethod(method)) return HeadError::kUnknownMethod;
  return HeadError::kNone;
}

}  // namespace

std::size_t LeadingEmptyLines(std::string_view buffer) {
  std::size_t n = 0;
  while (buffer.substr(n, 2) == "\r\n") n += 2;
  return n;
}

RequestFrame FrameRequest(std::string_view buffer, const HeadLimits& limits, std::size_t scanned) {
  RequestFrame frame;
  const std::size_t line_end = buffer.find('\n');
  if (line_end == std::string_view::npos) {
    if (buffer.size() >= limits.max_request_line_bytes) return Refused(frame, HeadError::kRequestLineTooLong);
    return frame;
  }
  if (line_end + 1 > limits.max_request_line_bytes) return Refused(frame, HeadError::kRequestLineTooLong);
  if (line_end == 0 || buffer[line_end - 1] != '\r') return Refused(frame, HeadError::kBareLineFeed);
  if (const HeadError e = ParseRequestLine(buffer.substr(0, line_end - 1), &frame); e != HeadError::kNone) {
    return Refused(frame, e);
  }
  // The end of the head: searched only in what earlier calls had not seen (a head that
  // arrives a byte at a time is scanned once), with the overlap of the terminator.
  const std::size_t from = std::max(line_end - 1, scanned >= 3 ? scanned - 3 : 0);
  const std::size_t end = buffer.find(kEndOfHead, from);
  if (end == std::string_view::npos) {
    if (buffer.size() > limits.max_head_bytes) return Refused(frame, HeadError::kHeadTooLarge);
    return frame;
  }
  frame.head_bytes = end + kEndOfHead.size();
  if (frame.head_bytes > limits.max_head_bytes) return Refused(frame, HeadError::kHeadTooLarge);

  const bool http10 = buffer.substr(line_end - 9, 8) == "HTTP/1.0";
  bool has_length = false, keep_alive = false, close = false, chunked = false;
  std::size_t fields = 0;
  for (std::size_t at = line_end + 1; at < frame.head_bytes - 2;) {
    const std::size_t eol = buffer.find('\n', at);
    if (eol == at || buffer[eol - 1] != '\r') return Refused(frame, HeadError::kBareLineFeed);
    const std::string_view line = buffer.substr(at, eol - 1 - at);
    const std::size_t line_begin = at;
    at = eol + 1;
    if (++fields > limits.max_header_fields) return Refused(frame, HeadError::kTooManyHeaderFields);
    if (line.empty()) return Refused(frame, HeadError::kMalformedHeaderField);
    if (line.front() == ' ' || line.front() == '\t') return Refused(frame, HeadError::kObsoleteLineFolding);
    const std::size_t colon = line.find(':');
    if (colon == std::string_view::npos || !IsToken(line.substr(0, colon))) {
      return Refused(frame, HeadError::kMalformedHeaderField);
    }
    const std::string_view name = line.substr(0, colon), value = Trim(line.substr(colon + 1));
    for (char c : value) {
      if (c == '\0' || c == '\r' || c == '\n') return Refused(frame, HeadError::kMalformedHeaderField);
    }
    if (EqualsIgnoringCase(name, "Content-Length")) {
      // 1*DIGIT; a list of equal values counts as one (RFC 9112 §6.3), differing ones refuse.
      std::string_view rest = value;
      while (true) {
        const std::size_t comma = rest.find(',');
        const std::string_view item = Trim(rest.substr(0, comma));
        if (item.empty() || item.size() > 18 ||
            !std::all_of(item.begin(), item.end(), [](char c) { return c >= '0' && c <= '9'; })) {
          return Refused(frame, HeadError::kBadContentLength);
        }
        const std::size_t n = std::stoull(std::string(item));
        if (has_length && n != frame.body_bytes) return Refused(frame, HeadError::kBadContentLength);
        frame.body_bytes = n;
        has_length = true;
        if (comma == std::string_view::npos) break;
        rest.remove_prefix(comma + 1);
      }
    } else if (EqualsIgnoringCase(name, "Transfer-Encoding")) {
      chunked = true;
    } else if (EqualsIgnoringCase(name, "Connection")) {
      if (ListHas(value, "close")) close = true;
      if (ListHas(value, "keep-alive")) keep_alive = true;
    } else if (EqualsIgnoringCase(name, "Expect") && EqualsIgnoringCase(value, "100-continue") &&
               !frame.expects_continue) {
      frame.expects_continue = true;
      frame.expect_begin = line_begin;
      frame.expect_bytes = at - line_begin;
    }
  }
  // HTTP/1.0 closes unless asked to keep alive; Connection: close always wins.
  frame.close_after = close || (http10 && !keep_alive);
  frame.status = RequestFrame::Status::kComplete;
  frame.body_unread = chunked || frame.body_bytes > limits.max_body_bytes;
  if (frame.body_unread) frame.close_after = true;
  return frame;
}

}  // namespace pkbarrier::server
