#include "metrics.h"

#include <sstream>

namespace pkbarrier::server {
namespace {

std::string Escape(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\' || c == '"') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string Number(double v) {
  std::ostringstream s;
  s.precision(15);
  s << v;
  return s.str();
}

}  // namespace

std::string RenderLabels(const Metrics::Labels& labels) {
  if (labels.empty()) return "";
  std::string out = "{";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (i) out += ',';
    out += labels[i].first + "=\"" + Escape(labels[i].second) + "\"";
  }
  return out + "}";
}

Metrics::Metrics() {
  const std::vector<double> bounds = {0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 300};
  for (const char* name : {"pkbarrier_operation_duration_seconds", "pkbarrier_queue_wait_seconds"}) {
    Histogram h;
    h.bounds = bounds;
    h.counts.assign(bounds.size() + 1, 0);
    histograms_[name] = h;
  }
  meta_["pkbarrier_operation_duration_seconds"] = {"histogram", "Run time of operations (start to end)."};
  meta_["pkbarrier_queue_wait_seconds"] = {"histogram", "Time operations waited in the queue."};
}

void Metrics::Help(const std::string& name, const std::string& type, const std::string& help) {
  std::lock_guard<std::mutex> lock(mu_);
  meta_[name] = {type, help};
}

void Metrics::Inc(const std::string& name, const Labels& labels, double delta) {
  std::lock_guard<std::mutex> lock(mu_);
  counters_[name][RenderLabels(labels)] += delta;
}

double Metrics::CounterValue(const std::string& name, const Labels& labels) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = counters_.find(name);
  if (it == counters_.end()) return 0.0;
  auto jt = it->second.find(RenderLabels(labels));
  return jt == it->second.end() ? 0.0 : jt->second;
}

void Metrics::Observe(const std::string& name, double value) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = histograms_.find(name);
  if (it == histograms_.end()) return;
  Histogram& h = it->second;
  std::size_t i = 0;
  while (i < h.bounds.size() && value > h.bounds[i]) ++i;
  ++h.counts[i];
  h.sum += value;
  ++h.count;
}

void Metrics::Gauge(const std::string& name, const std::string& help, std::function<double()> read) {
  std::lock_guard<std::mutex> lock(mu_);
  meta_[name] = {"gauge", help};
  gauges_.emplace_back(name, std::move(read));
}

std::string Metrics::Render() const {
  std::vector<std::pair<std::string, std::function<double()>>> gauges;
  std::ostringstream out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    gauges = gauges_;
    auto header = [&](const std::string& name, const char* fallback_type) {
      auto it = meta_.find(name);
      if (it != meta_.end()) {
        out << "# HELP " << name << ' ' << it->second.help << '\n' << "# TYPE " << name << ' ' << it->second.type << '\n';
      } else {
        out << "# TYPE " << name << ' ' << fallback_type << '\n';
      }
    };
    for (const auto& [name, series] : counters_) {
      header(name, "counter");
      for (const auto& [labels, value] : series) out << name << labels << ' ' << Number(value) << '\n';
    }
    for (const auto& [name, h] : histograms_) {
      header(name, "histogram");
      unsigned long long cumulative = 0;
      for (std::size_t i = 0; i < h.bounds.size(); ++i) {
        cumulative += h.counts[i];
        out << name << "_bucket{le=\"" << Number(h.bounds[i]) << "\"} " << cumulative << '\n';
      }
      cumulative += h.counts.back();
      out << name << "_bucket{le=\"+Inf\"} " << cumulative << '\n';
      out << name << "_sum " << Number(h.sum) << '\n' << name << "_count " << h.count << '\n';
    }
  }
  // Gauges are read outside the lock (they take other components' locks).
  for (const auto& [name, read] : gauges) {
    std::string help;
    {
      std::lock_guard<std::mutex> lock(mu_);
      help = meta_.at(name).help;
    }
    out << "# HELP " << name << ' ' << help << '\n' << "# TYPE " << name << " gauge\n";
    out << name << ' ' << Number(read()) << '\n';
  }
  return out.str();
}

}  // namespace pkbarrier::server
