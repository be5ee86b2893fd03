#include "serve_command.h"

#include <pthread.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <memory>
#include <iostream>
#include <random>
#include <thread>

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "access_tokens.h"
#include "analysis_service.h"
#include "store/durable_result_cache.h"
#include "store/operation_journal.h"
#include "store/cluster_result_cache.h"
#include "store/redis_cluster.h"
#include "store/sqlite_store.h"
#include "config.h"
#include "exit_codes.h"
#include "http_server.h"
#include "pkbarrier/api/version.h"

#if __has_include("pkbarrier/api/openapi.h")
#include "pkbarrier/api/openapi.h"
#define PKB_HAVE_OPENAPI 1
#endif

namespace pkbarrier::server {

std::shared_ptr<spdlog::logger> MakeJsonLogger(const std::string& name, const std::string& level) {
  auto logger = std::make_shared<spdlog::logger>(name, std::make_shared<spdlog::sinks::stderr_sink_mt>());
  logger->set_pattern("{\"time\":\"%Y-%m-%dT%H:%M:%S.%eZ\",\"level\":\"%l\",\"log\":%v}", spdlog::pattern_time_type::utc);
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::info);
  return logger;
}

namespace {

// Descriptors kept for what is not a counted connection: lingering closes
// (connection_reactor.h: at most 256), the listening socket, logs, pipes.
constexpr rlim_t kReservedDescriptors = 320;

// Raises the soft limit on open files to the hard one and returns how many connections
// it leaves room for.
std::size_t ConnectionsTheDescriptorLimitAllows() {
  rlimit limit{};
  if (::getrlimit(RLIMIT_NOFILE, &limit) != 0) return 1024;
  if (limit.rlim_cur < limit.rlim_max) {
    limit.rlim_cur = limit.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &limit);
    ::getrlimit(RLIMIT_NOFILE, &limit);
  }
  return limit.rlim_cur > 2 * kReservedDescriptors ? static_cast<std::size_t>(limit.rlim_cur - kReservedDescriptors)
                                                   : static_cast<std::size_t>(limit.rlim_cur / 2);
}

// A consumer name no other process shares: host, pid and a random suffix.
std::string ConsumerName() {
  char host[256] = {};
  if (::gethostname(host, sizeof host - 1) != 0) std::snprintf(host, sizeof host, "host");
  std::random_device random;
  char suffix[9];
  std::snprintf(suffix, sizeof suffix, "%08x", random());
  return std::string(host) + ":" + std::to_string(::getpid()) + ":" + suffix;
}

int RunNode(ServerConfig config, const char* command);

}  // namespace

int RunServeCommand(const std::vector<std::string>& args) {
  const auto line = ParseServeCommandLine(args);
  if (!line) {
    std::cerr << "pkbarrier serve: " << line.error() << "\n(pkbarrier serve --help lists the flags)\n";
    return cli::kExitBadInput;
  }
  if (line.value().help) {
    std::cout << ServeUsage() << "\n" << cli::kServeExitCodes;
    return cli::kExitOk;
  }
  return RunNode(line.value().config, "serve");
}

int RunWorkerCommand(const std::vector<std::string>& args) {
  // Its own default port (a worker often runs beside an API node); --port or PKB_PORT wins.
  std::vector<std::string> with_defaults = args;
  const bool port_given = std::getenv("PKB_PORT") != nullptr ||
                          std::any_of(args.begin(), args.end(),
                                      [](const std::string& a) { return a == "--port" || a.rfind("--port=", 0) == 0; });
  if (!port_given) with_defaults.insert(with_defaults.begin(), {"--port", "8081"});
  const auto line = ParseServeCommandLine(with_defaults);
  if (!line) {
    std::cerr << "pkbarrier worker: " << line.error() << "\n(pkbarrier worker --help lists the flags)\n";
    return cli::kExitBadInput;
  }
  if (line.value().help) {
    std::cout << "pkbarrier worker --store redis://HOST:PORT [flags]: numerical workers that take their jobs from\n"
                 "Redis, with /livez, /readyz and /metrics on --port (default 8081) and no other endpoint.\n"
                 "The flags are those of `pkbarrier serve`:\n\n"
              << ServeUsage() << "\n" << cli::kServeExitCodes;
    return cli::kExitOk;
  }
  ServerConfig config = line.value().config;
  if (config.store.empty()) {
    std::cerr << "pkbarrier worker: --store redis://HOST:PORT is required (a worker takes its jobs from Redis)\n";
    return cli::kExitBadInput;
  }
  config.worker_role = true;
  return RunNode(config, "worker");
}

namespace {

// serve and worker: the service on its store, the HTTP server (a worker's answers the
// probes and metrics only), signals.
int RunNode(ServerConfig config, const char* command) {
  const std::string name = std::string("pkbarrier ") + command;
  // Access tokens: from --tokens-file and PKB_TOKENS; no token text in any message.
  const char* tokens_env = std::getenv("PKB_TOKENS");
  auto tokens = AccessTokens::Load(config.tokens_file, tokens_env ? tokens_env : "");
  if (!tokens) {
    std::cerr << name << ": " << tokens.error()
              << "\n(each line is `SCOPES TOKEN`: scopes read,submit; a token of at least " << kMinTokenLength
              << " visible characters)\n";
    return cli::kExitBadInput;
  }
  const bool reachable_from_other_hosts = !IsLoopbackHost(config.host);
  if (reachable_from_other_hosts && tokens.value().empty() && !config.insecure) {
    std::cerr << name << ": refusing to serve on " << config.host
              << " (reachable from other hosts) without access tokens: configure --tokens-file PATH or PKB_TOKENS, "
                 "or pass --insecure to serve everyone without authentication\n";
    return cli::kExitBadInput;
  }
  // Block the termination signals in every thread; one thread waits for them.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  auto logger = MakeJsonLogger("pkbarrier", config.log_level);
  if (reachable_from_other_hosts && tokens.value().empty()) {
    logger->warn(nlohmann::json{{"event", "insecure"}, {"host", config.host},
                                {"detail", "--insecure: serving an address other hosts may reach without access "
                                           "tokens; anyone who reaches it may read, submit and cancel"}}
                     .dump());
  }
  if (const std::size_t allowed = ConnectionsTheDescriptorLimitAllows(); config.max_connections > allowed) {
    logger->warn(nlohmann::json{{"event", "max_connections_lowered"}, {"asked", config.max_connections},
                                {"allowed_by_descriptor_limit", allowed}}
                     .dump());
    config.max_connections = allowed;
  }
  // The durable store (--data-dir): opened before anything is served, so that a directory
  // that cannot be used is an error at startup, not a loss later.
  std::unique_ptr<store::SqliteStore> durable;
  std::unique_ptr<store::OperationJournal> journal;
  // The distributed store (--store): reached before anything is served, so that a Redis
  // that does not answer or refuses the password is an error at startup.
  std::unique_ptr<store::RedisCluster> cluster;
  if (!config.store.empty()) {
    const auto address = store::ParseRedisUrl(config.store);
    if (!address) {
      std::cerr << name << ": " << address.error() << "\n";
      return cli::kExitBadInput;
    }
    store::RedisCluster::Options cluster_options;
    cluster_options.operation_ttl_s = config.operation_ttl_s;
    cluster_options.result_ttl_s = config.operation_ttl_s;
    cluster_options.queue_capacity = config.queue_capacity;
    cluster = std::make_unique<store::RedisCluster>(address.value(), cluster_options);
    try {
      cluster->Open();
    } catch (const store::RedisError& e) {
      const bool auth = e.kind() == store::RedisError::Kind::kAuth;
      logger->error(nlohmann::json{{"event", auth ? "store_auth_failed" : "store_unreachable"},
                                   {"store", address.value().Redacted()}, {"error", e.what()}}
                        .dump());
      std::cerr << name << ": " << e.what()
                << (auth ? "\n" : "\n(start Redis there, or correct --store redis://HOST:PORT)\n");
      return auth ? cli::kExitRedisAuth : cli::kExitRedisUnreachable;
    }
  }
  if (!cluster && !config.data_dir.empty()) {
    const std::filesystem::path dir(config.data_dir);
    const std::filesystem::path file = dir / "pkbarrier.db";
    try {
      std::error_code error;
      std::filesystem::create_directories(dir, error);
      if (error) throw std::runtime_error("cannot create the directory " + dir.string() + ": " + error.message());
      store::SqliteStore::Options store_options;
      store_options.max_bytes = static_cast<std::uint64_t>(config.data_max_mb * 1e6);
      durable = std::make_unique<store::SqliteStore>(file.string(), store_options);
      journal = std::make_unique<store::OperationJournal>(*durable);
    } catch (const std::exception& e) {
      logger->error(nlohmann::json{{"event", "store_open_failed"}, {"data_dir", config.data_dir}, {"error", e.what()}}
                        .dump());
      std::cerr << name << ": cannot use the data directory " << config.data_dir << ": " << e.what()
                << "\n(choose another --data-dir, free some space, or --data-dir '' to keep everything in memory)\n";
      return cli::kExitStoreUnavailable;
    }
  }
  Metrics metrics;
  ServiceOptions options;
  options.workers = config.EffectiveWorkers();
  options.queue_capacity = config.queue_capacity;
  options.operation_ttl_s = config.operation_ttl_s;
  options.deadline_s = config.deadline_s;
  options.cache_bytes = config.cache_bytes;
  options.budget = config.RequestBudget();
  options.logger = logger;
  options.journal = journal.get();
  options.cluster = cluster.get();
  options.consumer = ConsumerName();
  options.lease_s = config.lease_s;
  std::unique_ptr<ResultCache> cache;
  if (cluster) {
    cache = std::make_unique<store::ClusterResultCache>(config.cache_bytes, *cluster, *logger);
  } else if (durable) {
    cache = std::make_unique<store::DurableResultCache>(config.cache_bytes, *durable, *logger);
  } else {
    cache = std::make_unique<LruResultCache>(config.cache_bytes);
  }
  AnalysisService service(options, &metrics, std::make_unique<InMemoryJobQueue>(config.queue_capacity),
                          std::make_unique<InMemoryOperationStore>(), std::move(cache));
  try {
    service.RecoverOperations();
  } catch (const std::exception& e) {
    logger->error(nlohmann::json{{"event", "store_recovery_failed"}, {"error", e.what()}}.dump());
    std::cerr << name << ": cannot read the operations back from " << config.data_dir << ": " << e.what()
              << "\n";
    return cli::kExitStoreUnavailable;
  }
  RegisterServiceMetrics(&metrics, service);
  metrics.SetBuildInfo(api::kCodeVersion, api::kSchemaVersion);
#ifdef PKB_HAVE_OPENAPI
  OpenApiProvider openapi = [] { return pkbarrier::api::OpenApiDocument(); };
#else
  OpenApiProvider openapi = nullptr;
#endif
  const std::size_t token_count = tokens.value().size();
  HttpServer http(config, &service, &metrics, logger, openapi, std::move(tokens.value()));
  const int port = http.Bind();
  if (port < 0) {
    logger->error(nlohmann::json{{"event", "bind_failed"}, {"host", config.host}, {"port", config.port},
                                 {"error", http.bind_error()}}
                      .dump());
    std::cerr << name << ": cannot listen on " << config.host << ":" << config.port << ": " << http.bind_error()
              << "\n(another process, perhaps another pkbarrier serve, may be listening there; choose another --port)\n";
    return cli::kExitCannotListen;
  }
  nlohmann::json effective = config.ToJson();
  effective["bound_port"] = port;
  effective["access_tokens"] = token_count;  // how many, never which
  effective["role"] = command;
  if (cluster) effective["consumer"] = options.consumer;
  logger->info(nlohmann::json{{"event", "starting"}, {"version", api::kCodeVersion}, {"config", effective}}.dump());

  std::atomic<bool> listening_done{false};
  std::thread signal_thread([&] {
    const timespec slice{0, 100 * 1000 * 1000};
    while (!listening_done) {
      const int sig = sigtimedwait(&signals, nullptr, &slice);
      if (sig == SIGTERM || sig == SIGINT) {
        logger->info(nlohmann::json{{"event", "signal"}, {"signal", sig == SIGTERM ? "SIGTERM" : "SIGINT"}}.dump());
        service.BeginDrain();
        service.Shutdown(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config.grace_s)));
        http.Stop();
        return;
      }
    }
  });
  const bool ok = http.Listen();
  listening_done = true;
  signal_thread.join();
  service.Shutdown(Clock::duration::zero());
  logger->info(nlohmann::json{{"event", "stopped"}, {"clean", ok}}.dump());
  return 0;
}

}  // namespace

}  // namespace pkbarrier::server
