#include "config.h"

#include <cmath>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <thread>

#include <CLI/CLI.hpp>

namespace pkbarrier::server {
namespace {

constexpr char kName[] = "pkbarrier serve";

// A flag bound to a field: its unit (shown as the value's name), description, default
// (the field's value when added), range or set, and environment variable. A floating-point
// flag must be finite: CLI::Range lets NaN through (every comparison with it is false).
template <typename T>
CLI::Option* Flag(CLI::App& app, const std::string& name, T* field, const char* unit, const std::string& description,
                  const char* env) {
  CLI::Option* option =
      app.add_option("--" + name, *field, description)->type_name(unit)->envname(env)->capture_default_str();
  if constexpr (std::is_floating_point_v<T>) {
    option->check(CLI::Validator(
        [](std::string& text) {
          char* end = nullptr;
          const double value = std::strtod(text.c_str(), &end);
          return std::isfinite(value) ? std::string() : "must be a finite number (got " + text + ")";
        },
        "", "FINITE"));
  }
  return option;
}

// Every flag of `pkbarrier serve`, in one place; the environment variables are those of
// earlier versions. Ranges: CLI::Range (inclusive).
void AddFlags(CLI::App& app, ServerConfig* c) {
  Flag(app, "host", &c->host, "ADDRESS", "address to bind; 0.0.0.0 accepts connections from other hosts", "PKB_HOST")
      ->check(CLI::Validator([](std::string& s) { return s.empty() ? std::string("must not be empty") : std::string(); },
                             "", "NONEMPTY"));
  Flag(app, "port", &c->port, "PORT", "TCP port; 0 picks a free one (logged after bind)", "PKB_PORT")
      ->check(CLI::Range(0, 65535));
  Flag(app, "workers", &c->workers, "THREADS",
       "numerical worker threads; 0: one per core (serve with --store: none, an API-only node)", "PKB_WORKERS")
      ->check(CLI::Range(0, 1024));
  Flag(app, "http-threads", &c->http_threads, "THREADS",
       "HTTP worker threads; each answers one request at a time, long-polls and streams hold at most half of them",
       "PKB_HTTP_THREADS")
      ->check(CLI::Range(2, 1024));
  Flag(app, "queue-capacity", &c->queue_capacity, "OPERATIONS",
       "queued (not yet running) operations; beyond it submissions answer 429", "PKB_QUEUE_CAPACITY")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  Flag(app, "max-body-bytes", &c->max_body_bytes, "BYTES", "largest request body; 413 beyond it", "PKB_MAX_BODY_BYTES")
      ->check(CLI::Range(std::size_t{1024}, std::size_t{1} << 30));
  Flag(app, "operation-ttl-s", &c->operation_ttl_s, "SECONDS", "how long a finished operation stays readable",
       "PKB_OPERATION_TTL_S")
      ->check(CLI::Range(0.0, 1e7));
  Flag(app, "deadline-s", &c->deadline_s, "SECONDS", "longest run of one operation; then it fails with a deadline problem",
       "PKB_DEADLINE_S")
      ->check(CLI::Range(0.001, 1e6));
  Flag(app, "cache-bytes", &c->cache_bytes, "BYTES", "result cache budget (result JSON and core objects)",
       "PKB_CACHE_BYTES")
      ->check(CLI::Range(std::size_t{0}, std::size_t{1} << 40));
  Flag(app, "data-dir", &c->data_dir, "DIR",
       "directory of the durable store (pkbarrier.db, SQLite): operations and results survive a restart; '' keeps "
       "everything in memory",
       "PKB_DATA_DIR");
  Flag(app, "data-max-mb", &c->data_max_mb, "MB",
       "bound on the result bodies kept in the data directory; read results beyond it are evicted, least recently "
       "read first",
       "PKB_DATA_MAX_MB")
      ->check(CLI::Range(1.0, 1e9));
  Flag(app, "store", &c->store, "URL",
       "the distributed store, redis://[USER:PASSWORD@]HOST:PORT[/DB]: queue, operations and results in Redis, "
       "shared by many API and worker processes (--data-dir is then not used); '' keeps the embedded store",
       "PKB_STORE")
      ->check(CLI::Validator(
          [](std::string& s) {
            return s.empty() || s.rfind("redis://", 0) == 0 ? std::string()
                                                             : std::string("must start with redis://");
          },
          "", "REDIS_URL"));
  Flag(app, "lease-s", &c->lease_s, "SECONDS",
       "with --store: a job whose worker is silent this long is taken over by another worker", "PKB_LEASE_S")
      ->check(CLI::Range(0.5, 3600.0));
  Flag(app, "grace-s", &c->grace_s, "SECONDS",
       "on SIGTERM/SIGINT, how long running operations may take to finish before they are cancelled", "PKB_GRACE_S")
      ->check(CLI::Range(0.0, 3600.0));
  Flag(app, "keep-alive-s", &c->keep_alive_s, "SECONDS", "idle keep-alive connections are closed after this",
       "PKB_KEEP_ALIVE_S")
      ->check(CLI::Range(1, 3600));
  Flag(app, "max-connections", &c->max_connections, "CONNECTIONS",
       "open client connections at most; beyond it, with none idle, a new one is refused at once (503)",
       "PKB_MAX_CONNECTIONS")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}));
  Flag(app, "request-timeout-s", &c->request_timeout_s, "SECONDS",
       "a request's head and body must arrive within this of its first byte (408 otherwise)", "PKB_REQUEST_TIMEOUT_S")
      ->check(CLI::Range(0.1, 3600.0));
  Flag(app, "max-header-bytes", &c->max_header_bytes, "BYTES", "largest request head (request line and fields); 431 beyond it",
       "PKB_MAX_HEADER_BYTES")
      ->check(CLI::Range(std::size_t{1024}, std::size_t{1} << 24));
  Flag(app, "max-header-fields", &c->max_header_fields, "FIELDS", "most header fields in a request; 431 beyond it",
       "PKB_MAX_HEADER_FIELDS")
      ->check(CLI::Range(std::size_t{1}, std::size_t{10000}));
  Flag(app, "tokens-file", &c->tokens_file, "PATH",
       "bearer tokens, one `SCOPES TOKEN` a line (scopes read,submit); with them (or PKB_TOKENS, the same lines "
       "separated by ';') every request but /livez, /readyz, OPTIONS and the dashboard needs one",
       "PKB_TOKENS_FILE");
  app.add_flag("--insecure", c->insecure,
               "serve on an address other hosts may reach (not loopback) without tokens; refused otherwise")
      ->envname("PKB_INSECURE")
      ->capture_default_str();
  Flag(app, "log-level", &c->log_level, "LEVEL", "the log level (JSON lines on stderr)", "PKB_LOG_LEVEL")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  AddBudgetFlags(app, &c->budget, true);
}

std::unique_ptr<CLI::App> MakeApp(ServerConfig* config) {
  auto app = std::make_unique<CLI::App>(
      "Runs the HTTP service. Each flag may also be set by its environment variable (Env:); a flag wins.", kName);
  app->get_formatter()->column_width(40);
  AddFlags(*app, config);
  app->footer("On SIGTERM/SIGINT the service drains: readiness and new work answer 503, running\n"
              "operations get --grace-s to finish, then are cancelled, and the process exits 0.");
  return app;
}

// CLI11 names the flag of a bad value; when that value came from the flag's environment
// variable, say so.
std::string Explain(const CLI::App& app, const std::vector<std::string>& args, const CLI::ParseError& e) {
  std::string message = e.what();
  for (const CLI::Option* opt : app.get_options()) {
    const std::string flag = opt->get_name();
    if (opt->get_envname().empty() || message.rfind(flag + ":", 0) != 0) continue;
    bool given = false;
    for (const std::string& a : args) given = given || a == flag || a.rfind(flag + "=", 0) == 0;
    const char* value = std::getenv(opt->get_envname().c_str());
    if (!given && value != nullptr) {
      message = "invalid value for " + opt->get_envname() + "='" + value + "': " + message;
    }
  }
  return message;
}

}  // namespace

void AddBudgetFlags(CLI::App& app, BudgetConfig* b, bool with_batch) {
  Flag(app, "max-result-mb", &b->max_result_mb, "MB",
       "largest predicted result document of one request (10^6 bytes); beyond it 413 over-budget", "PKB_MAX_RESULT_MB")
      ->check(CLI::Range(0.001, 1e6));
  Flag(app, "max-memory-mb", &b->max_memory_mb, "MB",
       "most memory one run (or a batch's kept requests) may add (10^6 bytes); beyond it 422 over-budget",
       "PKB_MAX_MEMORY_MB")
      ->check(CLI::Range(1.0, 1e7));
  Flag(app, "max-work-s", &b->max_work_s, "CPU-SECONDS",
       "most predicted work of one run, in CPU-seconds of the reference machine; beyond it 422 over-budget",
       "PKB_MAX_WORK_S")
      ->check(CLI::Range(0.001, 1e9));
  if (!with_batch) return;
  Flag(app, "max-batch-result-mb", &b->max_batch_result_mb, "MB",
       "largest sum of a batch's predicted result documents (10^6 bytes); beyond it 413 over-budget",
       "PKB_MAX_BATCH_RESULT_MB")
      ->check(CLI::Range(0.001, 1e7));
  Flag(app, "max-batch-work-s", &b->max_batch_work_s, "CPU-SECONDS",
       "most predicted work of a batch's items together, in reference CPU-seconds; beyond it 422 over-budget",
       "PKB_MAX_BATCH_WORK_S")
      ->check(CLI::Range(0.001, 1e10));
}

api::Budget BudgetConfig::ToBudget() const {
  api::Budget b;
  b.max_output_bytes = max_result_mb * 1e6;
  b.max_memory_bytes = max_memory_mb * 1e6;
  b.max_work_s = max_work_s;
  b.max_batch_output_bytes = max_batch_result_mb * 1e6;
  b.max_batch_work_s = max_batch_work_s;
  return b;
}

int ServerConfig::EffectiveWorkers() const {
  if (workers > 0) return workers;
  if (!store.empty() && !worker_role) return 0;  // an API-only node
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

std::string ServerConfig::RedactedStore() const {
  // redis://user:secret@host → redis://user:***@host: no password in a log line.
  const auto scheme = store.find("://");
  const auto at = store.rfind('@');
  if (scheme == std::string::npos || at == std::string::npos || at < scheme) return store;
  const auto colon = store.find(':', scheme + 3);
  if (colon == std::string::npos || colon > at) return "redis://***@" + store.substr(at + 1);
  return store.substr(0, colon + 1) + "***" + store.substr(at);
}

nlohmann::json ServerConfig::ToJson() const {
  return {{"host", host},
          {"port", port},
          {"workers", EffectiveWorkers()},
          {"http_threads", http_threads},
          {"queue_capacity", queue_capacity},
          {"max_body_bytes", max_body_bytes},
          {"operation_ttl_s", operation_ttl_s},
          {"deadline_s", deadline_s},
          {"cache_bytes", cache_bytes},
          {"data_dir", data_dir},
          {"data_max_mb", data_max_mb},
          {"store", RedactedStore()},
          {"lease_s", lease_s},
          {"grace_s", grace_s},
          {"keep_alive_s", keep_alive_s},
          {"max_connections", max_connections},
          {"request_timeout_s", request_timeout_s},
          {"max_header_bytes", max_header_bytes},
          {"max_header_fields", max_header_fields},
          {"tokens_file", tokens_file},
          {"insecure", insecure},
          {"log_level", log_level},
          {"max_result_mb", budget.max_result_mb},
          {"max_memory_mb", budget.max_memory_mb},
          {"max_work_s", budget.max_work_s},
          {"max_batch_result_mb", budget.max_batch_result_mb},
          {"max_batch_work_s", budget.max_batch_work_s}};
}

api::Expected<ServeCommandLine, std::string> ParseServeCommandLine(const std::vector<std::string>& args) {
  ServeCommandLine line;
  auto app = MakeApp(&line.config);
  try {
    app->parse(std::vector<std::string>(args.rbegin(), args.rend()));  // CLI11 takes them reversed
  } catch (const CLI::CallForHelp&) {
    line.help = true;
  } catch (const CLI::ParseError& e) {
    return api::MakeUnexpected(Explain(*app, args, e));
  }
  return line;
}

std::string ServeUsage() {
  ServerConfig defaults;
  return MakeApp(&defaults)->help();
}

}  // namespace pkbarrier::server
