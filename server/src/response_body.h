// Response bodies that cpp-httplib sends as stored.
//
// Debian's cpp-httplib (0.11, a compiled library) compresses every set_content body of a
// text type (text/*, application/json, …) when the client accepts it, brotli at quality 11
// before gzip: 125 ms for a 12 kB page and seconds of CPU for a multi-megabyte
// capture_region result or the Plotly bundle — per request, and a lever for denial of
// service. A content provider with a known length is sent as it is, so every body of this
// server goes through SetBody. The body is shared, not copied, with the provider.
//
// Thread-safety: the provider only reads the shared, immutable body.
#ifndef PKBARRIER_SERVER_RESPONSE_BODY_H_
#define PKBARRIER_SERVER_RESPONSE_BODY_H_

#include <memory>
#include <string>
#include <string_view>

namespace httplib {
struct Response;
}  // namespace httplib

namespace pkbarrier::server {

void SetBody(httplib::Response& res, std::shared_ptr<const std::string> body, const std::string& content_type);
void SetBody(httplib::Response& res, std::string body, const std::string& content_type);
// `body` must outlive the response (static storage: the embedded dashboard assets).
void SetStaticBody(httplib::Response& res, std::string_view body, const std::string& content_type);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_RESPONSE_BODY_H_
