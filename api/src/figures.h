// Filling a document's `summary` (pkbarrier/api/summary.h) from core's result objects: the
// helpers the kinds share. Internal to pkbarrier::api; reentrant.
#ifndef PKBARRIER_API_SRC_FIGURES_H_
#define PKBARRIER_API_SRC_FIGURES_H_

#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/partition.h"
#include "result_json.h"

namespace pkbarrier::api {

// One row of summary.heading_band_width_rad: the band's width at p (null: no heading there).
struct BandWidth {
  double p_ft = 0.0;
  std::optional<double> width_rad;
};

// Sets summary.heading_band_width_rad to `rows` and summary.heading_band_max_width_rad to
// the largest width among them (null when none has one).
void SetHeadingBand(const std::vector<BandWidth>& rows, nlohmann::json* summary);

// The area enclosed by a closed polygon (the shoelace formula, the last vertex joined to the
// first), ft²; 0 for fewer than three vertices.
double PolygonAreaFt2(const std::vector<PqPoint>& polygon);

// The band bins as rows: p at the bin's centre, the width heading_max − heading_min of its
// crossings (null for an empty bin).
template <class Bin>
std::vector<BandWidth> BinWidths(const std::vector<Bin>& band) {
  std::vector<BandWidth> rows;
  for (const Bin& b : band) {
    BandWidth w;
    w.p_ft = 0.5 * (b.p_min_ft + b.p_max_ft);
    if (b.count > 0) w.width_rad = b.heading_max_rad - b.heading_min_rad;
    rows.push_back(w);
  }
  return rows;
}

// The figures of an ok partition of either game (the CV PartitionResult, the VV
// VvPartitionResult): its rear end x_DS only when it bounds the interval, its front end x_PB,
// the band and the projection's area (only when bounded). x_ds_p_ft is the dispersal's,
// set by the caller.
template <class Partition>
void SetPartitionFigures(const Partition& p, double x_ds_p_ft, nlohmann::json* summary) {
  nlohmann::json& s = *summary;
  s["front_p_ft"] = N(p.front_p_ft, "summary.front_p_ft");
  if (p.interval_bounded_by_x_ds) {
    s["rear_p_ft"] = N(x_ds_p_ft, "summary.rear_p_ft");
    s["pq_area_ft2"] = N(PolygonAreaFt2(p.projection), "summary.pq_area_ft2");
  }
  SetHeadingBand(BinWidths(p.band), summary);
}

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_SRC_FIGURES_H_
