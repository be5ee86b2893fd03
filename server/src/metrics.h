// Prometheus text-format metrics (exposition format 0.0.4), hand-rolled: counters by
// label set, fixed-bucket histograms, and gauges read at scrape time.
// Thread-safe: every member function may be called from any thread.
#ifndef PKBARRIER_SERVER_METRICS_H_
#define PKBARRIER_SERVER_METRICS_H_

#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace pkbarrier::server {

class Metrics {
 public:
  using Labels = std::vector<std::pair<std::string, std::string>>;

  Metrics();
  // Adds `delta` to counter `name` with `labels` (created at 0 on first use).
  void Inc(const std::string& name, const Labels& labels = {}, double delta = 1.0);
  // Observes `value` (seconds) in histogram `name`.
  void Observe(const std::string& name, double value);
  // A gauge evaluated at every scrape.
  void Gauge(const std::string& name, const std::string& help, std::function<double()> read);
  void Help(const std::string& name, const std::string& type, const std::string& help);
  double CounterValue(const std::string& name, const Labels& labels = {}) const;
  std::string Render() const;

 private:
  struct Histogram {
    std::vector<double> bounds;
    std::vector<unsigned long long> counts;  // per bucket (not cumulative), +Inf last
    double sum = 0.0;
    unsigned long long count = 0;
  };
  struct Meta {
    std::string type, help;
  };
  mutable std::mutex mu_;
  std::map<std::string, Meta> meta_;
  std::map<std::string, std::map<std::string, double>> counters_;  // name → rendered labels → value
  std::map<std::string, Histogram> histograms_;
  std::vector<std::pair<std::string, std::function<double()>>> gauges_;
};

std::string RenderLabels(const Metrics::Labels& labels);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_METRICS_H_
