#include "static_assets.h"

#include <httplib.h>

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

}  // namespace

void ServeStaticAsset(const httplib::Request& req, httplib::Response& res, const StaticAsset& asset) {
  res.set_header("ETag", std::string(asset.etag));
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Content-Type-Options", "nosniff");
  if (asset.content_type.rfind("text/html", 0) == 0) {
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
                   "connect-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'");
  }
  if (NoneMatchHits(req.get_header_value("If-None-Match"), asset.etag)) {
    res.status = 304;
    return;
  }
  res.status = 200;
  res.set_content(asset.body.data(), asset.body.size(), std::string(asset.content_type));
}

}  // namespace pkbarrier::server
