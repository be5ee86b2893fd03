#include "response_body.h"

#include <algorithm>

// Eigen before httplib (<resolv.h> defines _res; see http_server.h). Nothing here uses Eigen.
#include <httplib.h>

namespace pkbarrier::server {
namespace {

// Serves [data, data + size) from `owner`'s storage (owner may be null for static storage).
void SetProvider(httplib::Response& res, std::shared_ptr<const void> owner, const char* data, std::size_t size,
                 const std::string& content_type) {
  if (size == 0) {
    res.set_content("", content_type);  // nothing to compress
    return;
  }
  res.set_content_provider(size, content_type,
                           [owner = std::move(owner), data, size](std::size_t offset, std::size_t length,
                                                                  httplib::DataSink& sink) {
                             if (offset >= size) return false;
                             return sink.write(data + offset, std::min(length, size - offset));
                           });
}

}  // namespace

void SetBody(httplib::Response& res, std::shared_ptr<const std::string> body, const std::string& content_type) {
  const char* data = body->data();
  const std::size_t size = body->size();
  SetProvider(res, std::move(body), data, size, content_type);
}

void SetBody(httplib::Response& res, std::string body, const std::string& content_type) {
  SetBody(res, std::make_shared<const std::string>(std::move(body)), content_type);
}

void SetStaticBody(httplib::Response& res, std::string_view body, const std::string& content_type) {
  SetProvider(res, nullptr, body.data(), body.size(), content_type);
}

}  // namespace pkbarrier::server
