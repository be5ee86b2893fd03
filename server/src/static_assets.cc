#include "static_assets.h"

#include "response_body.h"

#include <httplib.h>

#include <algorithm>
#include <string>

namespace pkbarrier::server {

const StaticAsset* FindStaticAsset(std::string_view name) {
  for (const StaticAsset& a : StaticAssets()) {
    if (a.name == name) return &a;
  }
  return nullptr;
}

namespace {

// Whether an If-None-Match list names `etag` (or is "*").
bool NoneMatchHits(const std::string& header, std::string_view etag) {
  if (header.empty()) return false;
  std::size_t i = 0;
  while (i < header.size()) {
    while (i < header.size() && (header[i] == ' ' || header[i] == ',' || header[i] == '\t')) ++i;
    std::size_t j = header.find(',', i);
    if (j == std::string::npos) j = header.size();
    std::string_view token(header.data() + i, j - i);
    while (!token.empty() && (token.back() == ' ' || token.back() == '\t')) token.remove_suffix(1);
    if (token.rfind("W/", 0) == 0) token.remove_prefix(2);
    if (token == "*" || token == etag) return true;
    i = j + 1;
  }
  return false;
}

// Whether Accept-Encoding accepts gzip (named without q=0).
bool AcceptsGzip(const std::string& header) {
  std::size_t i = 0;
  while (i < header.size()) {
    std::size_t j = header.find(',', i);
    if (j == std::string::npos) j = header.size();
    std::string token = header.substr(i, j - i);
    token.erase(std::remove_if(token.begin(), token.end(), [](char c) { return c == ' ' || c == '\t'; }), token.end());
    if (token == "gzip" || token == "*") return true;
    if (token.rfind("gzip;", 0) == 0) return token.find("q=0") == std::string::npos || token.find("q=0.") != std::string::npos;
    i = j + 1;
  }
  return false;
}

}  // namespace

void ServeStaticAsset(const httplib::Request& req, httplib::Response& res, const StaticAsset& original) {
  // A file embedded in gzip form too (name + ".gz") goes out compressed to a client that
  // takes gzip, with its own ETag (another representation).
  const StaticAsset* compressed = FindStaticAsset(std::string(original.name) + ".gz");
  const bool gzip = compressed != nullptr && AcceptsGzip(req.get_header_value("Accept-Encoding"));
  if (compressed != nullptr) res.set_header("Vary", "Accept-Encoding");
  if (gzip) res.set_header("Content-Encoding", "gzip");
  const StaticAsset& asset = gzip ? *compressed : original;
  res.set_header("ETag", std::string(asset.etag));
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  if (original.content_type.rfind("text/html", 0) == 0) {
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
                   "connect-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'");
  }
  if (NoneMatchHits(req.get_header_value("If-None-Match"), asset.etag)) {
    res.status = 304;
    return;
  }
  res.status = 200;
  // As stored (response_body.h): cpp-httplib would brotli-compress a text body at quality 11
  // on every request; the gzip copy above is the compressed form.
  SetStaticBody(res, asset.body, std::string(original.content_type));
}

}  // namespace pkbarrier::server
