// The OpenAPI 3.1 document of the HTTP service: every route, parameter, response and
// schema (requests, results, operations, batches, problems). Its source is
// api/openapi/openapi.json, linted by tools/lint_openapi.sh (Redocly CLI) and checked by
// tests/api/openapi_test.cc; the build embeds it (api/openapi/embed_openapi.cmake), so
// the server serves it at GET /openapi.json without reading a file.
#ifndef PKBARRIER_API_OPENAPI_H_
#define PKBARRIER_API_OPENAPI_H_

#include <string_view>

namespace pkbarrier::api {

// The document as UTF-8 JSON text (pretty-printed, as checked in). The view stays valid
// for the life of the program; thread-safe.
std::string_view OpenApiDocument();

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_OPENAPI_H_
