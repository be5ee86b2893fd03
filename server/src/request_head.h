// Framing of the HTTP/1.1 requests that arrive on a connection (RFC 9112 §2–§6): where the
// head of the request at the front of a buffer ends, whether the server accepts it, and
// how long its body is. The connection reactor (connection_reactor.h) frames every request
// before cpp-httplib parses it, so that httplib is handed exactly one complete request at
// a time: pipelined requests are answered in order, a head has size and count limits, and
// a request that never completes is answered by its deadline instead of holding a thread.
//
// What is refused here (typed; the HTTP layer renders the problem, problems.h):
//  - a request line longer than the limit (414), a head larger than the limit or with
//    more header fields than allowed (431);
//  - an unknown method (501: cpp-httplib would answer a bare 400), an HTTP version other
//    than 1.0 and 1.1 (505);
//  - malformed syntax (400): a request line that is not `method SP target SP HTTP/x.y`, a
//    bare LF, obsolete line folding, a field name that is not a token or has whitespace
//    before its colon, a Content-Length that is not a number or several that differ (a
//    request-smuggling vector).
// A body with Transfer-Encoding, or a Content-Length over the body limit, is not framed:
// httplib's pre-routing hook answers it (411 / 413) without reading it, and the connection
// closes after that answer.
//
// Pure functions of their arguments: safe from any thread.
#ifndef PKBARRIER_SERVER_REQUEST_HEAD_H_
#define PKBARRIER_SERVER_REQUEST_HEAD_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace pkbarrier::server {

struct HeadLimits {
  std::size_t max_request_line_bytes = 8192;  // the request line, CRLF included
  std::size_t max_head_bytes = 65536;         // request line and header fields
  std::size_t max_header_fields = 100;
  std::size_t max_body_bytes = std::size_t{1} << 20;
};

// Why a head is refused.
enum class HeadError {
  kNone,
  kRequestLineTooLong,      // 414
  kHeadTooLarge,            // 431: bytes
  kTooManyHeaderFields,     // 431: count
  kUnknownMethod,           // 501
  kVersionNotSupported,     // 505
  kMalformedRequestLine,    // 400
  kBareLineFeed,            // 400
  kObsoleteLineFolding,     // 400
  kMalformedHeaderField,    // 400
  kBadContentLength,        // 400
};

struct RequestFrame {
  enum class Status { kIncomplete, kComplete, kRefused };
  Status status = Status::kIncomplete;
  HeadError error = HeadError::kNone;
  // Set as far as the request line was read (for the log of a refusal).
  std::string method, target;
  std::size_t head_bytes = 0;   // through the blank line
  std::size_t body_bytes = 0;   // the Content-Length (0 without one)
  // Transfer-Encoding, or a Content-Length over the limit: the body is left unread (and
  // the connection closed after the answer).
  bool body_unread = false;
  // Connection: close, or HTTP/1.0 without Connection: keep-alive.
  bool close_after = false;
  // An `Expect: 100-continue` field, at [expect_begin, expect_begin + expect_bytes) of the
  // head (the reactor answers the expectation itself and removes the field).
  bool expects_continue = false;
  std::size_t expect_begin = 0, expect_bytes = 0;

  // The bytes of the request as framed: the head, and the body unless it is left unread.
  std::size_t framed_bytes() const { return head_bytes + (body_unread ? 0 : body_bytes); }
};

// Frames the request at the front of `buffer` (which starts at its request line).
// `scanned` is how many bytes of the buffer an earlier call already found to hold no
// end of head (0 at first): it makes a head that trickles in cost linear time. Returns
// kIncomplete while the head has not ended and no limit is exceeded.
RequestFrame FrameRequest(std::string_view buffer, const HeadLimits& limits, std::size_t scanned = 0);

// The length of the empty lines (CRLF) that may precede a request line (RFC 9112 §2.2).
std::size_t LeadingEmptyLines(std::string_view buffer);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_REQUEST_HEAD_H_
