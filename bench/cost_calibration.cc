// The cost model (api/cost.h) against measurement, per kind (bench/RESULTS.md "Cost model:
// prediction against measurement"). For each request below: the prediction (EstimateCost:
// output bytes, peak memory bytes the run adds, work in CPU-seconds) and the measured
// figures of `repetitions` runs, each in a forked child so that its peak is its own:
//   output  - bytes of the compact result document (api::DumpJson(document, -1));
//   memory  - VmHWM after the run minus VmRSS before it (/proc/self/status), bytes;
//   work    - the child's user + system CPU time (getrusage), seconds, every thread.
// Prints one Markdown row per request with the medians. Usage:
//   build/bench/cost_calibration [repetitions (default 3)]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/cost.h"
#include "pkbarrier/api/json_output.h"
#include "pkbarrier/api/validation.h"

namespace {

using nlohmann::json;
namespace api = pkbarrier::api;

double StatusBytes(const char* key) {
  std::ifstream in("/proc/self/status");
  const std::string k = std::string(key) + ":";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(k, 0) == 0) return std::stod(line.substr(k.size())) * 1024.0;
  }
  return 0.0;
}

struct Measured {
  double output = 0.0, memory = 0.0, work = 0.0;
};

// One run in a child process; its figures come back through a pipe.
Measured MeasureOnce(const api::ResolvedAnalysis& analysis) {
  int fds[2];
  if (pipe(fds) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    Measured m;
    const double before = StatusBytes("VmRSS");
    const api::AnalysisResult r = api::RunAnalysis(analysis, {}, api::Budget::Unlimited());
    m.output = static_cast<double>(api::DumpJson(r.document, -1).size());
    m.memory = StatusBytes("VmHWM") - before;
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    m.work = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
             1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
    const ssize_t n = write(fds[1], &m, sizeof m);
    _exit(n == static_cast<ssize_t>(sizeof m) ? 0 : 1);
  }
  close(fds[1]);
  Measured m;
  const ssize_t n = read(fds[0], &m, sizeof m);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (n != static_cast<ssize_t>(sizeof m)) std::fprintf(stderr, "a child run failed\n");
  return m;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

std::string Mb(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, bytes < 1e5 ? "%.1f kB" : "%.1f MB", bytes < 1e5 ? bytes / 1e3 : bytes / 1e6);
  return buf;
}

std::string S(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, s < 0.1 ? "%.4f s" : "%.2f s", s);
  return buf;
}

const char kCvGame[] = R"("game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},"target":{"pk":0.5555555555555556}})";
const char kVvGame[] =
    R"("game":{"model":"variable_velocity","pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},"target":{"pk":0.5555555555555556}})";
const char kAir3d[] =
    R"("game":{"pursuer":{"speed_ft_s":5,"turn_rate_rad_s":1},"evader":{"speed_ft_s":5,"turn_rate_rad_s":1},"target":{"type":"circle","radius_ft":5}})";

struct Case {
  const char* name;
  std::string body;
};

std::vector<Case> Cases() {
  const std::string cv = kCvGame, vv = kVvGame, air = kAir3d;
  return {
      {"endpoints, default 69 nu", R"({"kind":"endpoints",)" + cv + "}"},
      {"endpoints, 2000 nu", R"({"kind":"endpoints",)" + cv + R"(,"nu":{"min":-3,"max":0.4,"count":2000}})"},
      {"trajectories, default (1 nu, 60 s, 0.1 s samples)", R"({"kind":"trajectories",)" + cv + "}"},
      {"trajectories, 50 nu, 600 s, 1 s samples",
       R"({"kind":"trajectories",)" + cv +
           R"(,"nu":{"min":-3,"max":0.4,"count":50},"integration":{"horizon_s":600,"sample_spacing_s":1}})"},
      {"trajectories VV, 10 nu, 120 s",
       R"({"kind":"trajectories",)" + vv + R"(,"nu":{"min":-3,"max":0.4,"count":10},"integration":{"horizon_s":120}})"},
      {"dispersal, chapter V", R"({"kind":"dispersal",)" + cv + "}"},
      {"partition, chapter V", R"({"kind":"partition",)" + cv + "}"},
      {"capture_region, air3D 51x41x36",
       R"({"kind":"capture_region",)" + air +
           R"(,"grid":{"x_ft":{"min":-6,"max":20,"nodes":51},"y_ft":{"min":-10,"max":10,"nodes":41},"psi_nodes":36},"horizon_s":2.8})"},
      {"capture_region, chapter V 61x61x36, base64 values",
       R"({"kind":"capture_region",)" + cv +
           R"(,"grid":{"x_ft":{"min":-9000,"max":3000,"nodes":61},"y_ft":{"min":-6000,"max":6000,"nodes":61},"psi_nodes":36},"output":{"values":"base64_float32"}})"},
      {"simulate, air3D 51x41x36 optimal",
       R"({"kind":"simulate",)" + air +
           R"(,"capture_region":{"grid":{"x_ft":{"min":-6,"max":20,"nodes":51},"y_ft":{"min":-10,"max":10,"nodes":41},"psi_nodes":36},"horizon_s":2.8},"start":{"x_ft":9,"y_ft":0.5,"psi_rad":3.14159},"horizon_s":10})"},
  };
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  std::printf("| request | output predicted / measured | memory predicted / measured | work predicted / measured |\n");
  std::printf("|---|---|---|---|\n");
  for (const Case& c : Cases()) {
    auto r = api::ParseAnalysisRequest(c.body, api::Limits{});
    if (!r) {
      std::fprintf(stderr, "%s: invalid: %s\n", c.name, api::FormatViolation(r.error().front()).c_str());
      return 1;
    }
    const api::Cost cost = api::EstimateCost(*r.value());
    std::vector<double> out, mem, work;
    for (int i = 0; i < repetitions; ++i) {
      const Measured m = MeasureOnce(*r.value());
      out.push_back(m.output);
      mem.push_back(m.memory);
      work.push_back(m.work);
    }
    std::printf("| %s | %s / %s | %s / %s | %s / %s |\n", c.name, Mb(cost.output.value).c_str(), Mb(Median(out)).c_str(),
                Mb(cost.memory.value).c_str(), Mb(Median(mem)).c_str(), S(cost.work.value).c_str(),
                S(Median(work)).c_str());
    std::fflush(stdout);
  }
  return 0;
}
