#include "config.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <thread>

namespace pkbarrier::server {
namespace {

struct Setting {
  const char* flag;  // without "--"
  const char* env;
  std::function<bool(const std::string&)> set;  // false: invalid value
};

bool ParseLong(const std::string& text, long min, long max, long* out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0' || v < min || v > max) return false;
  *out = v;
  return true;
}

bool ParseDouble(const std::string& text, double min, double max, double* out) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || *end != '\0' || !std::isfinite(v) || v < min || v > max) return false;
  *out = v;
  return true;
}

std::vector<Setting> Settings(ServerConfig* c) {
  auto int_setting = [](int* field, long min, long max) {
    return [field, min, max](const std::string& s) {
      long v = 0;
      if (!ParseLong(s, min, max, &v)) return false;
      *field = static_cast<int>(v);
      return true;
    };
  };
  auto size_setting = [](std::size_t* field, long min, long max) {
    return [field, min, max](const std::string& s) {
      long v = 0;
      if (!ParseLong(s, min, max, &v)) return false;
      *field = static_cast<std::size_t>(v);
      return true;
    };
  };
  auto double_setting = [](double* field, double min, double max) {
    return [field, min, max](const std::string& s) { return ParseDouble(s, min, max, field); };
  };
  return {
      {"host", "PKB_HOST",
       [c](const std::string& s) {
         if (s.empty()) return false;
         c->host = s;
         return true;
       }},
      {"port", "PKB_PORT", int_setting(&c->port, 0, 65535)},
      {"workers", "PKB_WORKERS", int_setting(&c->workers, 0, 1024)},
      {"http-threads", "PKB_HTTP_THREADS", int_setting(&c->http_threads, 2, 1024)},
      {"queue-capacity", "PKB_QUEUE_CAPACITY", size_setting(&c->queue_capacity, 1, 1000000)},
      {"max-body-bytes", "PKB_MAX_BODY_BYTES", size_setting(&c->max_body_bytes, 1024, 1L << 30)},
      {"operation-ttl-s", "PKB_OPERATION_TTL_S", double_setting(&c->operation_ttl_s, 0.0, 1e7)},
      {"deadline-s", "PKB_DEADLINE_S", double_setting(&c->deadline_s, 0.001, 1e6)},
      {"cache-bytes", "PKB_CACHE_BYTES", size_setting(&c->cache_bytes, 0, 1L << 40)},
      {"grace-s", "PKB_GRACE_S", double_setting(&c->grace_s, 0.0, 3600.0)},
      {"keep-alive-s", "PKB_KEEP_ALIVE_S", int_setting(&c->keep_alive_s, 1, 3600)},
      {"log-level", "PKB_LOG_LEVEL",
       [c](const std::string& s) {
         static const char* const kLevels[] = {"trace", "debug", "info", "warn", "error", "critical", "off"};
         for (const char* l : kLevels) {
           if (s == l) {
             c->log_level = s;
             return true;
           }
         }
         return false;
       }},
  };
}

}  // namespace

int ServerConfig::EffectiveWorkers() const {
  if (workers > 0) return workers;
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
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
          {"grace_s", grace_s},
          {"keep_alive_s", keep_alive_s},
          {"log_level", log_level}};
}

std::string ServerConfigUsage() {
  ServerConfig defaults;
  std::string text =
      "usage: pkbarrier serve [--FLAG VALUE | --FLAG=VALUE]...\n"
      "Each flag may also be set by its environment variable; flags win.\n";
  for (const Setting& s : Settings(&defaults)) {
    text += std::string("  --") + s.flag + "  (" + s.env + ")\n";
  }
  return text;
}

std::optional<std::string> ParseServerConfig(const std::vector<std::string>& args,
                                             const std::function<const char*(const char*)>& getenv,
                                             ServerConfig* config) {
  const std::vector<Setting> settings = Settings(config);
  for (const Setting& s : settings) {
    const char* value = getenv ? getenv(s.env) : nullptr;
    if (value != nullptr && !s.set(value)) {
      return std::string("invalid value for ") + s.env + ": '" + value + "'";
    }
  }
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg.rfind("--", 0) != 0) return "unexpected argument '" + arg + "'";
    std::string name = arg.substr(2), value;
    const std::size_t eq = name.find('=');
    bool has_value = false;
    if (eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    const Setting* found = nullptr;
    for (const Setting& s : settings) {
      if (name == s.flag) found = &s;
    }
    if (found == nullptr) return "unknown flag '--" + name + "'";
    if (!has_value) {
      if (i + 1 >= args.size()) return "flag '--" + name + "' needs a value";
      value = args[++i];
    }
    if (!found->set(value)) return "invalid value for --" + name + ": '" + value + "'";
  }
  return std::nullopt;
}

}  // namespace pkbarrier::server
