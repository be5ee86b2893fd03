// Parsing untrusted JSON text into a document, safely. nlohmann-json 3.11 throws on
// malformed text and on numbers it cannot represent (1e400), keeps the last of duplicate
// keys and accepts any nesting depth; this wrapper turns every one of those into a
// Violation instead. Reentrant: no global state.
#ifndef PKBARRIER_API_JSON_DOCUMENT_H_
#define PKBARRIER_API_JSON_DOCUMENT_H_

#include <cstddef>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/expected.h"
#include "pkbarrier/api/violation.h"

namespace pkbarrier::api {

// Limits applied before and while parsing a request body.
struct Limits {
  // Largest accepted body, bytes. 1 MiB is ample for any request (the largest, a
  // 10,000-value ν list, is ~250 kB); the CLI uses this default, the server its config.
  std::size_t max_body_bytes = std::size_t{1} << 20;
  // Deepest accepted nesting of arrays and objects (the top-level value is depth 1).
  // Valid requests need 5; 32 leaves room and stops pathological inputs early.
  int max_depth = 32;
};

// Parses `body` as one JSON value. On failure the violations name:
//  - "" with rule "request body is too large ..." (value: the size in bytes),
//  - "" with rule "malformed JSON: ..." (syntax errors, invalid UTF-8, empty input,
//    trailing garbage, a NUL byte anywhere: nlohmann would stop reading at it) or
//    "number out of range: ..." (e.g. 1e400),
//  - the pointer of the container that is too deep ("nesting deeper than ..."),
//  - the pointer of every duplicated key ("duplicate key ..."): at most kMaxViolations of
//    them, then one line saying how many more (violation.h's cap, as for validation).
Expected<nlohmann::json, std::vector<Violation>> ParseJsonDocument(std::string_view body,
                                                                   const Limits& limits);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_JSON_DOCUMENT_H_
