// What the CV (partition.cc) and VV (vv/partition.cc) partitions share: a crossing with
// its mirror, the heading band binned in p and the p–q projection closed along the
// contour. Internal to core; pure, thread-safe.
#ifndef PKBARRIER_CORE_SRC_PARTITION_GEOMETRY_H_
#define PKBARRIER_CORE_SRC_PARTITION_GEOMETRY_H_

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include "pkbarrier/partition.h"

namespace pkbarrier::detail {

// Appends a computed crossing and its mirror image (p, −ψ; a VV crossing keeps its speeds,
// vv/game.h VvMirrorState).
template <class Crossing>
void AddWithMirror(Crossing crossing, std::vector<Crossing>* crossings) {
  crossings->push_back(crossing);
  crossing.mirrored = true;
  crossing.relative_heading_rad = -crossing.relative_heading_rad;
  crossings->push_back(crossing);
}

// The band: `bins` equal bins in p over [lo, hi] (the last one ends exactly at hi); each
// bin holds the extremes of the headings of the crossings with p in it (ends included),
// and `extend(bin, crossing, first)` adds a model's own extremes. Empty bins are dropped.
template <class Bin, class Crossing, class Extend>
std::vector<Bin> BandBins(const std::vector<Crossing>& crossings, double lo, double hi, int bins, Extend extend) {
  std::vector<Bin> band;
  const double width = (hi - lo) / bins;
  for (int b = 0; b < bins; ++b) {
    Bin bin;
    bin.p_min_ft = lo + width * b;
    bin.p_max_ft = b + 1 == bins ? hi : bin.p_min_ft + width;
    for (const Crossing& c : crossings) {
      if (c.p_ft < bin.p_min_ft || c.p_ft > bin.p_max_ft) continue;
      const bool first = bin.count == 0;
      if (first) bin.heading_min_rad = bin.heading_max_rad = c.relative_heading_rad;
      bin.heading_min_rad = std::min(bin.heading_min_rad, c.relative_heading_rad);
      bin.heading_max_rad = std::max(bin.heading_max_rad, c.relative_heading_rad);
      extend(bin, c, first);
      ++bin.count;
    }
    if (bin.count > 0) band.push_back(bin);
  }
  return band;
}

// x_DS bounds the p-axis interval [x_DS, x_PB] only when it lies behind x_PB (partition.h
// BasicPartitionResult::interval_bounded_by_x_ds), in either game.
inline bool XdsBoundsInterval(double x_ds, double front) { return x_ds <= front; }

// The band's p range: [x_DS, x_PB] when x_DS bounds the interval (`bounded`, from
// XdsBoundsInterval), else the crossings' own p range, with one bin when that is a point.
struct BandRange {
  double lo = 0.0, hi = 0.0;
  int bins = 1;
};
template <class Crossing>
BandRange BandRangeOf(bool bounded, double x_ds, double front, const std::vector<Crossing>& crossings, int bins) {
  BandRange r;
  r.bins = bins;
  if (bounded) {
    r.lo = x_ds;
    r.hi = front;
    return r;
  }
  for (std::size_t i = 0; i < crossings.size(); ++i) {
    if (i == 0 || crossings[i].p_ft < r.lo) r.lo = crossings[i].p_ft;
    if (i == 0 || crossings[i].p_ft > r.hi) r.hi = crossings[i].p_ft;
  }
  if (!(r.hi > r.lo)) r.bins = 1;
  return r;
}

// A p in the messages: "+12080.0".
inline std::string SignedFt(double v) {
  std::ostringstream os;
  os << std::showpos << std::fixed << std::setprecision(1) << v;
  return os.str();
}

// The message's account of x_DS against x_PB; unbounded, what the crossings cover instead
// (`computed` crossings without their mirrors, `behind` / `ahead` of x_DS).
inline std::string XdsAgainstFrontMessage(double x_ds, double front, bool bounded) {
  return "x_DS (p = " + SignedFt(x_ds) + " ft) lies " + (bounded ? "behind" : "ahead of") + " x_PB (p = " +
         SignedFt(front) + " ft): ";
}
inline std::string UnboundedIntervalMessage(int computed, const BandRange& range, int behind, int ahead) {
  std::string msg = "no p-axis interval is bounded by x_DS and no p-q projection is drawn; ";
  if (computed == 0) return msg + "no band trajectory crossed the p axis";
  return msg + "the " + std::to_string(computed) + " crossings (each with its mirror) cover p in [" +
         SignedFt(range.lo) + ", " + SignedFt(range.hi) + "] ft, " + std::to_string(behind) + " behind x_DS and " +
         std::to_string(ahead) + " ahead of it";
}

// Twice the signed area of a polygon (positive for counter-clockwise).
inline double SignedArea2(const std::vector<PqPoint>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const PqPoint& u = poly[i];
    const PqPoint& v = poly[(i + 1) % poly.size()];
    a += u.p_ft * v.q_ft - v.p_ft * u.q_ft;
  }
  return a;
}

// Closes the projection (Fig 10) — trajectory 1 from its end point at contour angle θ0
// to x_DS, then the mirror back to its end point — by the contour arc through the front
// vertex, and orients it counter-clockwise.
inline void CloseProjectionOnContour(const TerminalContour& target, double theta0, std::vector<PqPoint>* polygon) {
  const double a = target.semi_minor_ft, kk = target.model.eccentricity_k;
  constexpr int kArcPoints = 64;
  for (int i = 1; i < kArcPoints; ++i) {  // lower half: θ0 → π
    const double th = theta0 + (M_PI - theta0) * i / kArcPoints;
    polygon->push_back({-a * std::cos(th), -kk * a * std::sin(th)});
  }
  for (int i = 0; i < kArcPoints; ++i) {  // upper half: π → θ0 (θ0 itself is the start)
    const double th = M_PI - (M_PI - theta0) * i / kArcPoints;
    polygon->push_back({-a * std::cos(th), kk * a * std::sin(th)});
  }
  if (SignedArea2(*polygon) < 0.0) std::reverse(polygon->begin(), polygon->end());
}

// The p–q projection (Fig 10) of an x_DS result (a BasicDispersalResult, either game):
// trajectory 1 from its end point to x_DS, the mirror back to its end point, and the
// contour arc through the front vertex.
template <class Dispersal>
std::vector<PqPoint> PqProjection(const TerminalContour& target, const Dispersal& ds) {
  std::vector<PqPoint> polygon;
  for (const auto& s : ds.trajectory.samples) polygon.push_back({s.p_ft, s.q_ft});
  for (auto it = ds.mirror.samples.rbegin(); it != ds.mirror.samples.rend(); ++it) {
    polygon.push_back({it->p_ft, it->q_ft});
  }
  CloseProjectionOnContour(target, ds.end_point.theta_rad, &polygon);
  return polygon;
}

}  // namespace pkbarrier::detail

#endif  // PKBARRIER_CORE_SRC_PARTITION_GEOMETRY_H_
