// The service's Prometheus metrics: a prometheus-cpp Registry with every family declared
// here once (name, HELP, type, labels, buckets), typed methods for the call sites, values
// that other components keep and that are read at scrape time, and the text exposition
// (format 0.0.4, prometheus::TextSerializer) for our own GET /metrics route.
//
// Families (names follow the Prometheus conventions: counters end in _total, units in
// the name, every family has HELP):
//   pkbarrier_http_requests_total{code,method,route}     counter  (route: the route template)
//   pkbarrier_operation_duration_seconds{kind}           histogram (run time, start to end)
//   pkbarrier_queue_wait_seconds                         histogram
//   pkbarrier_computations_total{kind,outcome}           counter
//   pkbarrier_singleflight_joins_total                   counter
//   pkbarrier_operations_expired_total                   counter
//   pkbarrier_build_info{schema_version,version}         gauge, always 1
//   and those added with AddGauge / AddCounter (the service's: RegisterServiceMetrics).
//
// Thread-safety: every member function may be called from any thread; AddGauge and
// AddCounter before the first scrape.
#ifndef PKBARRIER_SERVER_METRICS_H_
#define PKBARRIER_SERVER_METRICS_H_

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

namespace prometheus {
class Counter;
class Gauge;
class Histogram;
class Registry;
template <typename T>
class Family;
}  // namespace prometheus

namespace pkbarrier::server {

class Metrics {
 public:
  Metrics();
  ~Metrics();
  Metrics(const Metrics&) = delete;
  Metrics& operator=(const Metrics&) = delete;

  // One answered HTTP request; `route` is its route template ("unmatched" for none).
  void CountHttpRequest(const std::string& route, const std::string& method, int status);
  // The time an operation waited in the queue before a worker took it, seconds.
  void ObserveQueueWait(double seconds);
  // A finished run of an operation of `kind`: its duration (seconds) and its outcome
  // (ok, not_ok, cancelled, deadline, over_budget, internal_error).
  void ObserveOperation(const std::string& kind, const std::string& outcome, double seconds);
  // A submission that joined an identical operation in flight.
  void CountSingleFlightJoin();
  // Finished operations dropped after their time to live.
  void CountExpiredOperations(std::size_t count);
  // pkbarrier_build_info{version, schema_version} 1.
  void SetBuildInfo(const std::string& version, const std::string& schema_version);

  // A value another component keeps, read at every scrape (outside any lock of ours): a
  // gauge, or a counter (monotonic since start; `name` ends in _total).
  void AddGauge(const std::string& name, const std::string& help, std::function<double()> read);
  void AddCounter(const std::string& name, const std::string& help, std::function<double()> read);

  // The text exposition of every family.
  std::string Render() const;
  static constexpr const char kContentType[] = "text/plain; version=0.0.4; charset=utf-8";

 private:
  class ReadAtScrape;
  std::shared_ptr<prometheus::Registry> registry_;
  std::shared_ptr<ReadAtScrape> read_at_scrape_;
  prometheus::Family<prometheus::Counter>* http_requests_;
  prometheus::Family<prometheus::Histogram>* operation_duration_;
  prometheus::Histogram* queue_wait_;
  prometheus::Family<prometheus::Counter>* computations_;
  prometheus::Counter* singleflight_joins_;
  prometheus::Counter* operations_expired_;
  prometheus::Family<prometheus::Gauge>* build_info_;
};

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_METRICS_H_
