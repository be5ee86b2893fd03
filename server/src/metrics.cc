#include <prometheus/collectable.h>
#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/metric_family.h>
#include <prometheus/registry.h>
#include <prometheus/text_serializer.h>

#include <mutex>
#include <sstream>
#include <utility>
#include <vector>

#include "metrics.h"

namespace pkbarrier::server {

// Families whose one value another component keeps (queue depth, cache hits, …), read
// when scraped. The readers run outside mu_ (they take other components' locks).
class Metrics::ReadAtScrape : public prometheus::Collectable {
 public:
  void Add(std::string name, std::string help, prometheus::MetricType type, std::function<double()> read) {
    std::lock_guard<std::mutex> lock(mu_);
    readers_.push_back({std::move(name), std::move(help), type, std::move(read)});
  }

  std::vector<prometheus::MetricFamily> Collect() const override {
    std::vector<Reader> readers;
    {
      std::lock_guard<std::mutex> lock(mu_);
      readers = readers_;
    }
    std::vector<prometheus::MetricFamily> families;
    for (const Reader& r : readers) {
      prometheus::MetricFamily family{r.name, r.help, r.type, {}};
      prometheus::ClientMetric metric;
      const double value = r.read();
      if (r.type == prometheus::MetricType::Counter) {
        metric.counter.value = value;
      } else {
        metric.gauge.value = value;
      }
      family.metric.push_back(std::move(metric));
      families.push_back(std::move(family));
    }
    return families;
  }

 private:
  struct Reader {
    std::string name, help;
    prometheus::MetricType type;
    std::function<double()> read;
  };
  mutable std::mutex mu_;
  std::vector<Reader> readers_;
};

namespace {

// Seconds, from 5 ms (a cached partition's dependencies) to 5 min (the default deadline).
const prometheus::Histogram::BucketBoundaries& DurationBuckets() {
  static const prometheus::Histogram::BucketBoundaries buckets = {0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5,
                                                                  1,     2.5,  5,     10,   30,  60,  300};
  return buckets;
}

}  // namespace

Metrics::Metrics()
    : registry_(std::make_shared<prometheus::Registry>()), read_at_scrape_(std::make_shared<ReadAtScrape>()) {
  prometheus::Registry& r = *registry_;
  http_requests_ = &prometheus::BuildCounter()
                        .Name("pkbarrier_http_requests_total")
                        .Help("HTTP requests answered, by route template, method and status code.")
                        .Register(r);
  operation_duration_ = &prometheus::BuildHistogram()
                             .Name("pkbarrier_operation_duration_seconds")
                             .Help("Run time of operations (start to end), by analysis kind.")
                             .Register(r);
  queue_wait_ = &prometheus::BuildHistogram()
                     .Name("pkbarrier_queue_wait_seconds")
                     .Help("Time operations waited in the queue before a worker took them.")
                     .Register(r)
                     .Add({}, DurationBuckets());
  computations_ = &prometheus::BuildCounter()
                       .Name("pkbarrier_computations_total")
                       .Help("Analyses computed by the workers, by kind and outcome "
                             "(ok, not_ok, cancelled, deadline, over_budget, internal_error).")
                       .Register(r);
  singleflight_joins_ = &prometheus::BuildCounter()
                             .Name("pkbarrier_singleflight_joins_total")
                             .Help("Submissions that joined an identical operation in flight instead of computing.")
                             .Register(r)
                             .Add({});
  operations_expired_ = &prometheus::BuildCounter()
                             .Name("pkbarrier_operations_expired_total")
                             .Help("Finished operations dropped after their time to live.")
                             .Register(r)
                             .Add({});
  build_info_ = &prometheus::BuildGauge()
                     .Name("pkbarrier_build_info")
                     .Help("The code and schema versions of this build (always 1).")
                     .Register(r);
}

Metrics::~Metrics() = default;

void Metrics::CountHttpRequest(const std::string& route, const std::string& method, int status) {
  http_requests_->Add({{"route", route}, {"method", method}, {"code", std::to_string(status)}}).Increment();
}

void Metrics::ObserveQueueWait(double seconds) { queue_wait_->Observe(seconds); }

void Metrics::ObserveOperation(const std::string& kind, const std::string& outcome, double seconds) {
  operation_duration_->Add({{"kind", kind}}, DurationBuckets()).Observe(seconds);
  computations_->Add({{"kind", kind}, {"outcome", outcome}}).Increment();
}

void Metrics::CountSingleFlightJoin() { singleflight_joins_->Increment(); }

void Metrics::CountExpiredOperations(std::size_t count) { operations_expired_->Increment(static_cast<double>(count)); }

void Metrics::SetBuildInfo(const std::string& version, const std::string& schema_version) {
  build_info_->Add({{"version", version}, {"schema_version", schema_version}}).Set(1.0);
}

void Metrics::AddGauge(const std::string& name, const std::string& help, std::function<double()> read) {
  read_at_scrape_->Add(name, help, prometheus::MetricType::Gauge, std::move(read));
}

void Metrics::AddCounter(const std::string& name, const std::string& help, std::function<double()> read) {
  read_at_scrape_->Add(name, help, prometheus::MetricType::Counter, std::move(read));
}

std::string Metrics::Render() const {
  std::vector<prometheus::MetricFamily> families = registry_->Collect();
  for (prometheus::MetricFamily& f : read_at_scrape_->Collect()) families.push_back(std::move(f));
  std::ostringstream out;
  prometheus::TextSerializer().Serialize(out, families);
  return out.str();
}

}  // namespace pkbarrier::server
