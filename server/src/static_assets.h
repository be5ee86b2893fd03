// The dashboard (web/) and Plotly.js, embedded into the binary at build time by
// web/embed_assets.cmake, so that `pkbarrier serve` needs no files and no network.
// Thread-safety: the table is built once (thread-safe static) and then only read.
#pragma once

#include <string_view>
#include <vector>

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace pkbarrier::server {

struct StaticAsset {
  std::string_view name;          // as served under /web/, e.g. "app.js" ("index.html" is also "/")
  std::string_view content_type;  // with charset for text
  std::string_view etag;          // strong, quoted: the first 128 bits of the file's SHA-256
  std::string_view body;          // the file's bytes (static storage)
};

// Every embedded file (generated source).
const std::vector<StaticAsset>& StaticAssets();

// The asset called `name`, or nullptr.
const StaticAsset* FindStaticAsset(std::string_view name);

// Answers GET/HEAD with `asset`: 200 with the body, or 304 when If-None-Match names its
// ETag. Cache-Control no-cache (revalidate: a new build serves new files at the same
// paths), X-Content-Type-Options nosniff, and a Content-Security-Policy that allows only
// this origin (Plotly needs inline styles and data:/blob: images for its PNG/SVG export).
void ServeStaticAsset(const httplib::Request& req, httplib::Response& res, const StaticAsset& asset);

}  // namespace pkbarrier::server
