// Partitions of the CV game space (thesis ch. IV–V; SPEC §4).
//
// - p axis (Fig 9): starting points on q = 0 with p in [x_DS, x_PB] are captures for a
//   band of relative heading. x_DS (rear) comes from dispersal.h; x_PB (front) is the
//   point p = +a where P_K = P_K* with boresight. The band's edge is traced by the first
//   q = 0 crossings of optimal trajectories: from end points over a ν list (both
//   branches, switching normally), and from the singular-arc family (every dwell and
//   exit sign), each mirrored (ψ → −ψ).
// - p–q projection (Fig 10): the region enclosed by the x_DS trajectory, its mirror and
//   the contour arc through the front vertex (the thesis calls it approximate).
// - The classical BUP circle (4-13): x1² + x2² − x2 V_p V_e/(g u_p) = 0.
#ifndef PKBARRIER_PARTITION_H_
#define PKBARRIER_PARTITION_H_

#include <string>
#include <vector>

#include "pkbarrier/dispersal.h"

namespace pkbarrier {

// The circle (4-13) on the x2 axis: centre (0, ±R), radius R = V_p V_e / (2 g u_pmax),
// in the x frame at x4 = 0 (the + circle for a left-hand boresight turn).
struct BupCircle {
  double center_x1_ft = 0.0;
  double center_x2_ft = 0.0;
  double radius_ft = 0.0;
};
BupCircle ClassicalBupCircle(const CvGame& game);
// LHS of (4-13) at (x1, x2): zero on the circle.
double BupResidual(const CvGame& game, double x1_ft, double x2_ft);

// The band's settings, the same in both games (PartitionOptions, VvPartitionOptions of
// vv/partition.h).
struct PartitionBandOptions {
  // ν values of the end points whose trajectories trace the band (the thesis's range).
  std::vector<double> band_nus = DefaultBandNus();
  // Band resolution: crossings are binned in p with this many bins (over [rear, front] in
  // the CV game; the VV range is in vv/partition.h).
  int band_bins = 40;
  // Backward horizon for the band trajectories, s.
  double band_horizon_s = 60.0;

  static std::vector<double> DefaultBandNus();  // −3 … 0.4 step 0.05
  // band_nus: at most 10000 finite values; band_bins within [1, 10000]; band_horizon_s > 0.
  bool IsValid(std::string* error) const;
};

struct PartitionOptions : PartitionBandOptions {
  DispersalOptions dispersal;
  // Singular-arc family: this many dwell samples in [0, dispersal.max_dwell_s] per sign.
  int singular_family_samples = 41;

  bool IsValid(std::string* error) const;
};

// The first q = 0 crossing of a band trajectory: a starting point on the p axis whose
// relative heading is on the band's edge. What both games record (CrossingPoint here,
// VvCrossingPoint of vv/partition.h adds the speeds).
struct PAxisCrossing {
  double p_ft = 0.0;
  double relative_heading_rad = 0.0;
  double t_s = 0.0;              // time of the crossing (< 0)
  double nu = 0.0;               // of the end point the trajectory starts from
  int branch = 0;
  bool mirrored = false;         // the (p, −ψ) image of a computed crossing
  bool within_interval = false;  // p in the p-axis interval [x_DS, x_PB] (VV: when it is bounded)
};

struct CrossingPoint : PAxisCrossing {
  bool from_singular_arc = false;
  double dwell_s = 0.0;        // singular family only
};

struct HeadingBandBin {
  double p_min_ft = 0.0, p_max_ft = 0.0;
  int count = 0;                 // crossings in this bin (with mirrors)
  double heading_min_rad = 0.0;  // extremes of the crossings' headings in the bin
  double heading_max_rad = 0.0;
};

struct PqPoint {
  double p_ft = 0.0, q_ft = 0.0;
};

// What a p-axis partition holds in either game (PartitionResult here, VvPartitionResult of
// vv/partition.h): the status, the x_DS result it starts from, the front end x_PB, the
// crossings (each followed by its mirror), the band binned in p and the p–q projection.
//
// x_DS bounds the p-axis interval [x_DS, x_PB] only when it lies behind x_PB (x_DS ≤ x_PB:
// the front vertex argument of ch. V). When it lies ahead (the CV game at 800 / 800 ft/s,
// the chapter VI case) no interval is claimed: interval_bounded_by_x_ds is false, the band
// is binned over the p range the crossings cover, no crossing is within an interval, there
// is no p–q projection, and the message says so.
template <class Dispersal, class Crossing, class Bin>
struct BasicPartitionResult {
  Status status = Status::kOk;
  std::string message;
  Dispersal dispersal;
  double front_p_ft = 0.0;  // x_PB = +a
  bool interval_bounded_by_x_ds = false;
  double band_p_min_ft = 0.0, band_p_max_ft = 0.0;  // the binned p range
  std::vector<Crossing> crossings;
  int crossings_outside_interval = 0;  // computed ones (mirrors not counted), when bounded
  std::vector<Bin> band;
  std::vector<PqPoint> projection;  // closed polygon, counter-clockwise; when bounded
  int trajectories_integrated = 0;  // band trajectories (not the dispersal's)
};

struct PartitionResult : BasicPartitionResult<DispersalResult, CrossingPoint, HeadingBandBin> {
  double rear_p_ft = 0.0;  // x_DS; the thesis claims no crossing lies behind it (the rear end when bounded)
  BupCircle bup;
};

// `dispersal` and `band_end_points`, when given, are reused instead of recomputed: they
// must be FindDispersalPoint(game, options.dispersal) and FindEndPoints(game,
// options.band_nus, options.dispersal.end_points); the service passes cached ones.
PartitionResult ComputePartition(const CvGame& game, const PartitionOptions& options = {},
                                 const RunContext& run = {},
                                 const DispersalResult* dispersal = nullptr,
                                 const EndPointSet* band_end_points = nullptr);

}  // namespace pkbarrier

#endif  // PKBARRIER_PARTITION_H_
