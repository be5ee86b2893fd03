// `pkbarrier serve [flags]`: the HTTP service. Configuration: config.h (PKB_* environment
// variables, flags win). Logs JSON lines on stderr. SIGTERM/SIGINT drain the service
// (readiness 503, new work 503, running operations get grace_s to finish, then are
// cancelled), stop the server and return 0.
#ifndef PKBARRIER_SERVER_SERVE_COMMAND_H_
#define PKBARRIER_SERVER_SERVE_COMMAND_H_

#include <memory>
#include <string>
#include <vector>

#include <spdlog/logger.h>

namespace pkbarrier::server {

int RunServeCommand(const std::vector<std::string>& args);
// `pkbarrier worker --store redis://… [flags]`: numerical workers that take their jobs
// from Redis (the distributed store), with /livez, /readyz and /metrics on --port (default
// 8081) and no other endpoint. The flags are serve's.
int RunWorkerCommand(const std::vector<std::string>& args);

// A logger writing one JSON object per line on stderr:
// {"time": "...", "level": "info", "log": {<the message, itself a JSON object>}}.
std::shared_ptr<spdlog::logger> MakeJsonLogger(const std::string& name, const std::string& level);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_SERVE_COMMAND_H_
