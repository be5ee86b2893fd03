// Configuration of `pkbarrier serve`: environment variables (PKB_*) overridden by flags,
// read by CLI11 (config.cc declares each flag once: description, unit, default, range,
// variable). ServerConfig is a plain value type; the functions are reentrant but read the
// process environment.
#ifndef PKBARRIER_SERVER_CONFIG_H_
#define PKBARRIER_SERVER_CONFIG_H_

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/cost.h"
#include "pkbarrier/api/expected.h"

namespace CLI {
class App;
}  // namespace CLI

namespace pkbarrier::server {

// The budget of a request (api/cost.h; api/README.md "Budgets and the cost model"), in MB
// (10^6 bytes) and reference CPU-seconds: a request predicted over it is refused (413 for
// the result size, 422 for memory and work), and an operation whose real use passes it
// fails with the over-budget problem. Flags of `pkbarrier serve` and `pkbarrier analyze`.
struct BudgetConfig {
  // The compact result document of one request (PKB_MAX_RESULT_MB, --max-result-mb).
  double max_result_mb = api::Budget{}.max_output_bytes / 1e6;
  // The memory one run may add (PKB_MAX_MEMORY_MB); N workers may use N times this at once.
  // A batch's kept requests count against it too.
  double max_memory_mb = api::Budget{}.max_memory_bytes / 1e6;
  // The work of one run, reference CPU-seconds (PKB_MAX_WORK_S).
  double max_work_s = api::Budget{}.max_work_s;
  // Summed over a batch's items (serve only: PKB_MAX_BATCH_RESULT_MB, PKB_MAX_BATCH_WORK_S).
  double max_batch_result_mb = api::Budget{}.max_batch_output_bytes / 1e6;
  double max_batch_work_s = api::Budget{}.max_batch_work_s;

  api::Budget ToBudget() const;
};

// Adds the budget's flags to `app`, bound to *budget: those of one request, and with
// `with_batch` those of a batch (serve). Each flag has its unit, default, range and
// environment variable.
void AddBudgetFlags(CLI::App& app, BudgetConfig* budget, bool with_batch);

struct ServerConfig {
  // Address to bind (PKB_HOST, --host). 0.0.0.0 to accept connections from other hosts.
  std::string host = "127.0.0.1";
  // TCP port (PKB_PORT, --port); 0 picks a free port (read back after bind and logged).
  int port = 8080;
  // Numerical worker threads (PKB_WORKERS, --workers); 0 = the number of cores, except
  // for `serve` with --store: none (an API-only node; `pkbarrier worker` runs the workers).
  int workers = 0;
  // HTTP worker threads (PKB_HTTP_THREADS, --http-threads): each answers one request at
  // a time; connections between requests hold none. Long-polls and event streams hold one
  // each, and at most half of them may be held that way.
  int http_threads = 64;
  // Queued (not yet running) operations (PKB_QUEUE_CAPACITY); beyond it POST answers 429.
  // A batch needs room for all of its new items at once.
  std::size_t queue_capacity = 1024;
  // Largest request body, bytes (PKB_MAX_BODY_BYTES): 413 beyond it.
  std::size_t max_body_bytes = std::size_t{1} << 20;
  // Seconds a finished operation stays readable (PKB_OPERATION_TTL_S).
  double operation_ttl_s = 3600.0;
  // Longest run of one operation, seconds (PKB_DEADLINE_S); then it is cancelled and
  // fails with a deadline problem.
  double deadline_s = 300.0;
  // Result cache budget, bytes of result JSON (PKB_CACHE_BYTES).
  std::size_t cache_bytes = std::size_t{256} << 20;
  // The durable store's directory (PKB_DATA_DIR): operations and results in
  // DATA_DIR/pkbarrier.db (SQLite, WAL), kept across restarts; created when missing,
  // relative to the working directory. Empty: everything in memory, lost on exit.
  std::string data_dir = "pkbarrier-data";
  // Bound on the result bodies kept there, MB (PKB_DATA_MAX_MB): read results are evicted
  // least recently read first beyond it; results not read yet are never evicted, and new
  // work is refused (429 results-unfetched) while they fill it.
  double data_max_mb = 4096.0;
  // The distributed store (PKB_STORE, --store): redis://[USER:PASSWORD@]HOST:PORT[/DB]. With
  // it, the queue, operations, batches and results live in Redis, shared by every API and
  // worker process on it (store/redis_cluster.h), and --data-dir is not used. Empty: the
  // embedded store (--data-dir).
  std::string store;
  // With --store: how long a job's worker may stay silent before another worker takes the
  // job over, seconds (PKB_LEASE_S); renewed every third of it while the job runs.
  double lease_s = 15.0;
  // `pkbarrier worker` (not a flag): numerical workers and /livez, /readyz, /metrics only.
  bool worker_role = false;
  // On SIGTERM/SIGINT: seconds running operations may take to finish before they are
  // cancelled (PKB_GRACE_S).
  double grace_s = 20.0;
  // Idle keep-alive connections are closed after this many seconds (PKB_KEEP_ALIVE_S).
  // An idle connection holds no HTTP thread (connection_reactor.h), and at
  // max_connections the oldest idle one is closed to make room.
  int keep_alive_s = 30;
  // Open client connections at most (PKB_MAX_CONNECTIONS); beyond it, with none idle,
  // a new connection is answered 503 at once and closed. Lowered at start to what the
  // process's file descriptor limit allows.
  std::size_t max_connections = 1024;
  // A request's head and body must arrive within this many seconds of its first byte,
  // and a new connection's first request within as many of the accept
  // (PKB_REQUEST_TIMEOUT_S): 408 and close otherwise.
  double request_timeout_s = 10.0;
  // Largest request head (request line and header fields), bytes (PKB_MAX_HEADER_BYTES),
  // and most header fields (PKB_MAX_HEADER_FIELDS): 431 beyond either.
  std::size_t max_header_bytes = 65536;
  std::size_t max_header_fields = 100;
  // Bearer tokens and their scopes (PKB_TOKENS_FILE, --tokens-file; access_tokens.h has
  // the format), with those of the environment variable PKB_TOKENS (read by the serve
  // command, never a flag: no token on a command line). Empty, and PKB_TOKENS unset: no
  // authentication.
  std::string tokens_file;
  // Serve on an address other hosts may reach (not 127.0.0.0/8, ::1, localhost) without
  // tokens (PKB_INSECURE, --insecure): refused at startup unless this is set (logged as a
  // warning).
  bool insecure = false;
  // spdlog level name (PKB_LOG_LEVEL, --log-level): trace, debug, info, warn, error, off.
  std::string log_level = "info";
  // What a request and a batch may cost (--max-result-mb, ...; BudgetConfig).
  BudgetConfig budget;

  int EffectiveWorkers() const;
  // --store with its password replaced by "***" (for logs).
  std::string RedactedStore() const;
  api::Budget RequestBudget() const { return budget.ToBudget(); }
  nlohmann::json ToJson() const;
};

// What the command line of `pkbarrier serve` says: the configuration, or that --help
// (or -h) was asked for.
struct ServeCommandLine {
  ServerConfig config;
  bool help = false;
};

// Reads the environment variables (PKB_*) and then `args` (`--name value` or
// `--name=value`); a flag wins over its variable. Each value is checked against its range.
// The error is a message that names the flag or the variable: an unknown flag, a missing
// value, or a value that is not a number or out of range.
api::Expected<ServeCommandLine, std::string> ParseServeCommandLine(const std::vector<std::string>& args);

// `pkbarrier serve --help`: every flag with its description, unit, default, range and
// environment variable.
std::string ServeUsage();

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_CONFIG_H_
