// The figures of merit (pkbarrier/api/summary.h) and the helpers that fill them (figures.h).
#include "pkbarrier/api/summary.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "figures.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

// Which figures each kind has (api/README.md "Summary").
const std::vector<std::string>& FiguresOf(AnalysisKind kind) {
  static const std::vector<std::string> kNone;
  static const std::vector<std::string> kDispersal = {"x_ds_p_ft"};
  static const std::vector<std::string> kPartition = {"rear_p_ft",   "front_p_ft", "heading_band_width_rad",
                                                      "heading_band_max_width_rad", "pq_area_ft2", "x_ds_p_ft"};
  static const std::vector<std::string> kCaptureRegion = {"rear_p_ft",
                                                          "front_p_ft",
                                                          "heading_band_width_rad",
                                                          "heading_band_max_width_rad",
                                                          "pq_area_ft2",
                                                          "capture_volume_ft2_rad"};
  static const std::vector<std::string> kSimulate = {"time_to_capture_s"};
  switch (kind) {
    case AnalysisKind::kDispersal: return kDispersal;
    case AnalysisKind::kPartition: return kPartition;
    case AnalysisKind::kCaptureRegion: return kCaptureRegion;
    case AnalysisKind::kSimulate: return kSimulate;
    case AnalysisKind::kEndpoints:
    case AnalysisKind::kTrajectories: break;
  }
  return kNone;
}

}  // namespace

const std::vector<std::string>& SummaryScalarFigures() {
  static const std::vector<std::string> kScalars = {"rear_p_ft",   "front_p_ft",          "heading_band_max_width_rad",
                                                    "pq_area_ft2", "capture_volume_ft2_rad", "x_ds_p_ft",
                                                    "time_to_capture_s"};
  return kScalars;
}

bool KindHasFigure(AnalysisKind kind, const std::string& name) {
  const std::vector<std::string>& figures = FiguresOf(kind);
  return std::find(figures.begin(), figures.end(), name) != figures.end();
}

std::optional<json> EmptySummary(AnalysisKind kind, const json& start) {
  const std::vector<std::string>& figures = FiguresOf(kind);
  if (figures.empty()) return std::nullopt;
  json s = json::object();
  for (const std::string& f : figures) s[f] = nullptr;
  if (s.contains("heading_band_width_rad")) s["heading_band_width_rad"] = json::array();
  if (s.contains("time_to_capture_s")) s["time_to_capture_s"] = json::array({{{"start", start}, {"t_s", nullptr}}});
  return s;
}

std::optional<double> ScalarFigure(const json& summary, const std::string& name) {
  if (!summary.is_object()) return std::nullopt;
  const json* v = nullptr;
  if (name == "time_to_capture_s") {
    const auto it = summary.find("time_to_capture_s");
    if (it == summary.end() || !it->is_array() || it->empty() || !(*it)[0].is_object()) return std::nullopt;
    const auto t = (*it)[0].find("t_s");
    if (t != (*it)[0].end()) v = &*t;
  } else {
    const auto it = summary.find(name);
    if (it != summary.end()) v = &*it;
  }
  if (v == nullptr || !v->is_number()) return std::nullopt;
  return v->get<double>();
}

void SetHeadingBand(const std::vector<BandWidth>& rows, json* summary) {
  json band = json::array();
  std::optional<double> widest;
  for (const BandWidth& r : rows) {
    band.push_back({{"p_ft", N(r.p_ft, "summary.heading_band_width_rad.p_ft")},
                    {"width_rad", r.width_rad ? N(*r.width_rad, "summary.heading_band_width_rad.width_rad") : json(nullptr)}});
    if (r.width_rad && (!widest || *r.width_rad > *widest)) widest = r.width_rad;
  }
  (*summary)["heading_band_width_rad"] = std::move(band);
  (*summary)["heading_band_max_width_rad"] = widest ? json(*widest) : json(nullptr);
}

double PolygonAreaFt2(const std::vector<PqPoint>& polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return 0.0;
  double twice = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const PqPoint& a = polygon[i];
    const PqPoint& b = polygon[(i + 1) % n];
    twice += a.p_ft * b.q_ft - b.p_ft * a.q_ft;
  }
  return 0.5 * std::abs(twice);
}

}  // namespace pkbarrier::api
