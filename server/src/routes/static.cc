// The dashboard (web/, static_assets.h): GET / and /web/{file}. A client of the API,
// nothing more.
#include "routes/handlers.h"
#include "static_assets.h"
// After the headers that include Eigen: <resolv.h> (via httplib.h) defines the macro _res.
#include <httplib.h>

namespace pkbarrier::server {

void DashboardIndex(const RouteContext&, const httplib::Request& req, httplib::Response& res) {
  if (const StaticAsset* a = FindStaticAsset("index.html")) ServeStaticAsset(req, res, *a);
}

void DashboardFile(const RouteContext&, const httplib::Request& req, httplib::Response& res) {
  if (const StaticAsset* a = FindStaticAsset(req.matches[1].str())) {
    ServeStaticAsset(req, res, *a);
  } else {
    SendProblem(res, problems::NoSuchDashboardFile());
  }
}

}  // namespace pkbarrier::server
