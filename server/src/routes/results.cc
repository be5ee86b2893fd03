// GET /v1/results/{hash}: a cached result, content-addressed (strong ETag, immutable,
// 304 on If-None-Match).
#include "response_body.h"
#include "routes/handlers.h"
// After the headers that include Eigen: <resolv.h> (via httplib.h) defines the macro _res.
#include <httplib.h>

namespace pkbarrier::server {

void GetResult(const RouteContext& ctx, const httplib::Request& req, httplib::Response& res) {
  const std::string hash = req.matches[1];
  if (!IsResultHash(hash)) {
    SendProblem(res, problems::NotAResultHash());
    return;
  }
  auto result = ctx.service().ReadResult(hash);
  if (!result) {
    SendProblem(res, problems::NoSuchResult());
    return;
  }
  const std::string etag = "\"" + hash + "\"";
  res.set_header("ETag", etag);
  res.set_header("Cache-Control", "public, max-age=31536000, immutable");
  const std::string inm = req.get_header_value("If-None-Match");
  if (!inm.empty() && (inm == "*" || inm.find(etag) != std::string::npos)) {
    res.status = 304;
    return;
  }
  SetBody(res, std::shared_ptr<const std::string>(result, &result->body), kJson);  // shared, not copied
}

}  // namespace pkbarrier::server
