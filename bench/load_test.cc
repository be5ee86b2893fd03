// Load test of `pkbarrier serve` (issue 3): N concurrent clients submit analyses
// (POST /v1/analyses, mixed kinds, mostly distinct requests plus a few identical ones) for
// a fixed time against a running server, then follow every accepted operation (202 +
// Location) until it is done.
//
// Meanwhile one more client (the "65th", --probe on by default) reads a cached result
// (GET /v1/results/{hash}, a new connection each time, as curl would) every 200 ms and
// reports its latency: what a normal client sees while the others load the server.
//
// Pass/fail: every submission must answer 200 or 202, or 429/503 carrying Retry-After
// (clients then wait that long); every 202 must carry a Location, and every operation it
// names must be found and reach done: true within --settle-s after the submissions stop
// (no lost operation). Prints totals per status code, operations accepted/completed and
// latency percentiles; exits 0 when the run passes, 1 when it does not, 2 on bad usage.
//
// usage: load_test --port P [--host 127.0.0.1] [--clients 64] [--duration-s 60]
//                  [--settle-s 180] [--seed 1] [--probe 1]
// bench/load_test.sh starts a server with a small queue and runs this.
#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace {

using Clock = std::chrono::steady_clock;

struct Options {
  std::string host = "127.0.0.1";
  int port = 0;
  int clients = 64;
  double duration_s = 60.0;
  double settle_s = 180.0;
  unsigned seed = 1;
  bool probe = true;
};

struct ClientStats {
  std::map<std::string, long> codes;          // "200", "202", "429", ..., "transport"
  std::map<std::string, long> kinds;          // submissions per analysis kind
  std::vector<double> latency_ms;             // every submission
  std::map<std::string, std::vector<double>> latency_by_code;
  std::vector<std::string> operations;        // Location of each 202 without its result
  long delivered = 0;                         // 202s done at once, their result in the body (read then)
  long joined = 0;                            // 202s naming an operation seen before by this client
  long violations = 0;                        // responses breaking the contract
  std::vector<std::string> violation_samples;
};

// One analysis request. `identical` picks from a small fixed set (single-flight / cache
// hits); otherwise the numbers are drawn so that practically every request is distinct.
std::pair<std::string, std::string> MakeRequest(std::mt19937_64& rng, bool identical) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const char* kinds[] = {"dispersal", "endpoints", "partition", "trajectories"};
  if (identical) {
    const int k = static_cast<int>(rng() % 4);
    nlohmann::json r = {{"kind", kinds[k]},
                        {"game", {{"pursuer", {{"speed_ft_s", 850}}}, {"evader", {{"speed_ft_s", 780}}}}}};
    return {kinds[k], r.dump()};
  }
  // Kinds weighted towards dispersal (the expensive, common request).
  const double pick = u(rng);
  const int k = pick < 0.4 ? 0 : pick < 0.65 ? 1 : pick < 0.85 ? 2 : 3;
  const double vp = 820.0 + 100.0 * u(rng);  // ft/s, distinct to ~1e-13
  nlohmann::json r = {{"kind", kinds[k]},
                      {"game", {{"pursuer", {{"speed_ft_s", vp}}}, {"evader", {{"speed_ft_s", 780}}}}}};
  if (k == 1) r["nu"] = {-0.5 * u(rng) - 0.01, -0.05};
  return {kinds[k], r.dump()};
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p / 100.0 * static_cast<double>(v.size())));
  return v[i];
}

void Client(const Options& opt, int index, Clock::time_point end, ClientStats* stats) {
  std::mt19937_64 rng(opt.seed * 1000003u + static_cast<unsigned>(index));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  httplib::Client client(opt.host, opt.port);
  client.set_connection_timeout(10, 0);
  client.set_read_timeout(60, 0);
  client.set_write_timeout(10, 0);
  std::map<std::string, int> seen;
  while (Clock::now() < end) {
    const bool identical = u(rng) < 0.15;
    const auto [kind, body] = MakeRequest(rng, identical);
    httplib::Headers headers = {{"X-Request-Id", "load-" + std::to_string(index)}};
    if (u(rng) < 0.2) headers.emplace("Prefer", "wait=5");  // some synchronous callers
    const auto t0 = Clock::now();
    auto res = client.Post("/v1/analyses", headers, body, "application/json");
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    ++stats->kinds[kind];
    stats->latency_ms.push_back(ms);
    if (!res) {
      ++stats->codes["transport"];
      ++stats->violations;
      if (stats->violation_samples.size() < 5) {
        stats->violation_samples.push_back("transport error " + httplib::to_string(res.error()));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    const std::string code = std::to_string(res->status);
    ++stats->codes[code];
    stats->latency_by_code[code].push_back(ms);
    auto violation = [&](const std::string& what) {
      ++stats->violations;
      if (stats->violation_samples.size() < 5) stats->violation_samples.push_back(code + ": " + what);
    };
    if (res->status == 202) {
      const std::string location = res->get_header_value("Location");
      if (location.rfind("/v1/operations/", 0) != 0) {
        violation("202 without an operation Location");
      } else if (seen[location]++ > 0) {
        ++stats->joined;
      } else if (nlohmann::json::parse(res->body, nullptr, false).contains("response")) {
        ++stats->delivered;  // its first read: the cache may evict it from now on
      } else {
        stats->operations.push_back(location);
      }
    } else if (res->status == 429 || res->status == 503) {
      const std::string retry = res->get_header_value("Retry-After");
      const double wait_s = std::atof(retry.c_str());
      if (retry.empty() || wait_s <= 0) {
        violation("without Retry-After");
      } else {
        // Honour Retry-After, with jitter so that the clients do not return in step.
        std::this_thread::sleep_for(std::chrono::duration<double>(std::min(wait_s, 5.0) * (0.5 + u(rng))));
      }
    } else if (res->status == 200) {
      // A synchronous or cached answer: the result document.
      const auto j = nlohmann::json::parse(res->body, nullptr, false);
      if (j.is_discarded() || !j.contains("status")) violation("200 without a result document");
    } else if (res->status == 422) {
      // A valid request the numerics answered with no solution (synchronously): a result.
      const auto j = nlohmann::json::parse(res->body, nullptr, false);
      if (j.is_discarded() || !j.contains("result")) violation("422 without its result");
    } else {
      violation(res->body.substr(0, 200));
    }
  }
}

struct FollowStats {
  // evicted: succeeded, but its result left the cache before it was read (an error of type
  // result-evicted instead of a response; operations hold the result's hash, not the result).
  long done = 0, succeeded = 0, evicted = 0, failed = 0, cancelled = 0, not_found = 0, unfinished = 0;
  std::vector<double> polls;
};

// Follows `ops` until each is done or `until`; long-polls with ?wait=.
void Follow(const Options& opt, const std::vector<std::string>& ops, Clock::time_point until, FollowStats* stats) {
  httplib::Client client(opt.host, opt.port);
  client.set_connection_timeout(10, 0);
  client.set_read_timeout(60, 0);
  for (const std::string& location : ops) {
    int polls = 0;
    for (;;) {
      ++polls;
      auto res = client.Get(location + "?wait=10s");
      if (res && res->status == 404) {
        ++stats->not_found;
        break;
      }
      if (res && res->status == 200) {
        const auto j = nlohmann::json::parse(res->body, nullptr, false);
        if (!j.is_discarded() && j.value("done", false)) {
          ++stats->done;
          const std::string state = j["metadata"].value("state", "");
          if (state == "succeeded" && j.contains("response")) {
            ++stats->succeeded;
          } else if (state == "succeeded" && j.contains("error") &&
                     j["error"].value("type", "") == "https://pkbarrier.dev/problems/result-evicted") {
            ++stats->evicted;
          } else if (state == "cancelled") {
            ++stats->cancelled;
          } else {
            ++stats->failed;
          }
          break;
        }
      }
      if (Clock::now() >= until) {
        ++stats->unfinished;
        break;
      }
      // A long-poll answers at once when the server's long-poll slots are taken.
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    stats->polls.push_back(polls);
  }
}

// The 65th client: puts one small result in the cache, then reads it every 200 ms on a new
// connection until `end`. Latencies in ms; a failed read counts as a transport error.
struct ProbeStats {
  std::vector<double> latency_ms;
  long errors = 0;
  std::map<std::string, long> error_kinds;  // HTTP status or transport error
};

void Probe(const Options& opt, Clock::time_point end, ProbeStats* stats) {
  const std::string body =
      R"({"kind":"endpoints","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780}},"nu":[-0.05]})";
  std::string location;
  for (int i = 0; i < 100 && location.empty() && Clock::now() < end; ++i) {
    httplib::Client client(opt.host, opt.port);
    client.set_read_timeout(60, 0);
    auto res = client.Post("/v1/analyses", {{"Prefer", "wait=30"}}, body, "application/json");
    if (res && res->status == 200) location = res->get_header_value("Content-Location");
    if (location.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  if (location.empty()) {
    ++stats->errors;
    return;
  }
  while (Clock::now() < end) {
    httplib::Client client(opt.host, opt.port);  // a new connection per read
    client.set_connection_timeout(10, 0);
    client.set_read_timeout(30, 0);
    const auto t0 = Clock::now();
    auto res = client.Get(location);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (res && res->status == 200) {
      stats->latency_ms.push_back(ms);
    } else {
      ++stats->errors;
      ++stats->error_kinds[res ? std::to_string(res->status) : httplib::to_string(res.error())];
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

bool ParseOptions(int argc, char** argv, Options* opt) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return false;
    const std::string v = argv[++i];
    if (a == "--host") {
      opt->host = v;
    } else if (a == "--port") {
      opt->port = std::atoi(v.c_str());
    } else if (a == "--clients") {
      opt->clients = std::atoi(v.c_str());
    } else if (a == "--duration-s") {
      opt->duration_s = std::atof(v.c_str());
    } else if (a == "--settle-s") {
      opt->settle_s = std::atof(v.c_str());
    } else if (a == "--seed") {
      opt->seed = static_cast<unsigned>(std::atoi(v.c_str()));
    } else if (a == "--probe") {
      opt->probe = std::atoi(v.c_str()) != 0;
    } else {
      return false;
    }
  }
  return opt->port > 0 && opt->clients > 0 && opt->duration_s > 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (!ParseOptions(argc, argv, &opt)) {
    std::fprintf(stderr,
                 "usage: load_test --port P [--host H] [--clients 64] [--duration-s 60] [--settle-s 180] [--seed 1] [--probe 1]\n");
    return 2;
  }
  std::printf("load_test: %d clients for %.0f s against %s:%d\n", opt.clients, opt.duration_s, opt.host.c_str(), opt.port);
  std::fflush(stdout);
  const auto start = Clock::now();
  const auto end = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt.duration_s));
  std::vector<ClientStats> stats(static_cast<std::size_t>(opt.clients));
  ProbeStats probe;
  {
    std::vector<std::thread> threads;
    for (int i = 0; i < opt.clients; ++i) threads.emplace_back(Client, std::cref(opt), i, end, &stats[i]);
    if (opt.probe) threads.emplace_back(Probe, std::cref(opt), end, &probe);
    for (auto& t : threads) t.join();
  }
  const double submit_s = std::chrono::duration<double>(Clock::now() - start).count();

  ClientStats all;
  for (const ClientStats& s : stats) {
    for (const auto& [k, v] : s.codes) all.codes[k] += v;
    for (const auto& [k, v] : s.kinds) all.kinds[k] += v;
    all.latency_ms.insert(all.latency_ms.end(), s.latency_ms.begin(), s.latency_ms.end());
    for (const auto& [k, v] : s.latency_by_code) {
      auto& dst = all.latency_by_code[k];
      dst.insert(dst.end(), v.begin(), v.end());
    }
    all.operations.insert(all.operations.end(), s.operations.begin(), s.operations.end());
    all.joined += s.joined;
    all.delivered += s.delivered;
    all.violations += s.violations;
    for (const auto& v : s.violation_samples) {
      if (all.violation_samples.size() < 10) all.violation_samples.push_back(v);
    }
  }
  // Distinct operations across clients (identical requests in flight share one).
  std::sort(all.operations.begin(), all.operations.end());
  const long accepted_202 = all.codes["202"];
  all.operations.erase(std::unique(all.operations.begin(), all.operations.end()), all.operations.end());

  const auto settle_start = Clock::now();
  const auto until = settle_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt.settle_s));
  const int followers = 8;
  std::vector<FollowStats> follow(followers);
  {
    std::vector<std::vector<std::string>> shares(followers);
    for (std::size_t i = 0; i < all.operations.size(); ++i) shares[i % followers].push_back(all.operations[i]);
    std::vector<std::thread> threads;
    for (int i = 0; i < followers; ++i) threads.emplace_back(Follow, std::cref(opt), std::cref(shares[i]), until, &follow[i]);
    for (auto& t : threads) t.join();
  }
  FollowStats f;
  for (const FollowStats& s : follow) {
    f.done += s.done;
    f.succeeded += s.succeeded;
    f.evicted += s.evicted;
    f.failed += s.failed;
    f.cancelled += s.cancelled;
    f.not_found += s.not_found;
    f.unfinished += s.unfinished;
  }
  const double settle_s = std::chrono::duration<double>(Clock::now() - settle_start).count();

  long total = 0;
  for (const auto& [k, v] : all.codes) total += v;
  std::printf("\nsubmissions: %ld in %.1f s (%.1f/s)\n", total, submit_s, static_cast<double>(total) / submit_s);
  std::printf("  by kind:");
  for (const auto& [k, v] : all.kinds) std::printf(" %s %ld", k.c_str(), v);
  std::printf("\n  by status:");
  for (const auto& [k, v] : all.codes) std::printf(" %s: %ld", k.c_str(), v);
  std::printf("\nlatency of submissions, ms: p50 %.1f  p90 %.1f  p99 %.1f  max %.1f\n", Percentile(all.latency_ms, 50),
              Percentile(all.latency_ms, 90), Percentile(all.latency_ms, 99), Percentile(all.latency_ms, 100));
  for (const auto& [k, v] : all.latency_by_code) {
    std::printf("  %s (%zu): p50 %.1f  p90 %.1f  p99 %.1f  max %.1f\n", k.c_str(), v.size(), Percentile(v, 50),
                Percentile(v, 90), Percentile(v, 99), Percentile(v, 100));
  }
  std::printf("operations: %ld accepted (202) = %zu distinct + %ld done in the 202 itself (the result in its body) "
              "(+%ld repeats of one client's own); "
              "followed for %.1f s: %ld done (%ld succeeded, %ld of them with the result evicted before it was read, "
              "%ld failed, %ld cancelled), %ld not found, %ld unfinished\n",
              accepted_202, all.operations.size(), all.delivered, all.joined, settle_s, f.done, f.succeeded + f.evicted,
              f.evicted, f.failed, f.cancelled, f.not_found, f.unfinished);
  if (opt.probe) {
    std::printf("the %dth client (GET of a cached result, a new connection each, every 200 ms): %zu reads, "
                "%ld failed; ms: p50 %.1f  p90 %.1f  p99 %.1f  max %.1f\n",
                opt.clients + 1, probe.latency_ms.size(), probe.errors, Percentile(probe.latency_ms, 50),
                Percentile(probe.latency_ms, 90), Percentile(probe.latency_ms, 99), Percentile(probe.latency_ms, 100));
    for (const auto& [k, v] : probe.error_kinds) std::printf("  failed reads: %ld × %s\n", v, k.c_str());
  }
  std::printf("contract violations: %ld\n", all.violations);
  for (const auto& v : all.violation_samples) std::printf("  e.g. %s\n", v.c_str());
  const bool lost = f.not_found + f.unfinished > 0 || f.done != static_cast<long>(all.operations.size());
  const bool pass = all.violations == 0 && !lost;
  std::printf("result: %s (no errors other than 429/503 with Retry-After: %s; no lost operation: %s)\n",
              pass ? "PASS" : "FAIL", all.violations == 0 ? "yes" : "no", lost ? "no" : "yes");
  return pass ? 0 : 1;
}
