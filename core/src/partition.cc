#include "pkbarrier/partition.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "partition_geometry.h"

namespace pkbarrier {
namespace {

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

BupCircle ClassicalBupCircle(const CvGame& game) {
  const double r = game.pursuer_speed_ft_s * game.evader_speed_ft_s /
                   (2.0 * game.gravity_ft_s2 * game.pursuer_u_max);
  return {0.0, r, r};
}

double BupResidual(const CvGame& game, double x1, double x2) {
  return x1 * x1 + x2 * x2 -
         x2 * game.pursuer_speed_ft_s * game.evader_speed_ft_s / (game.gravity_ft_s2 * game.pursuer_u_max);
}

std::vector<double> PartitionBandOptions::DefaultBandNus() {
  std::vector<double> nus;
  for (int i = 0; i <= 68; ++i) nus.push_back(-3.0 + 0.05 * i);
  return nus;
}

bool PartitionBandOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (band_nus.size() > 10000) return fail("band_nus must hold at most 10000 values");
  for (double nu : band_nus) {
    if (!std::isfinite(nu)) return fail("band_nus must be finite");
  }
  if (band_bins < 1 || band_bins > 10000) return fail("band_bins must be within [1, 10000]");
  if (!PositiveFinite(band_horizon_s)) return fail("band_horizon_s must be > 0");
  return true;
}

bool PartitionOptions::IsValid(std::string* error) const {
  if (!PartitionBandOptions::IsValid(error)) return false;
  if (singular_family_samples < 0 || singular_family_samples > 10000) {
    if (error) *error = "singular_family_samples must be within [0, 10000]";
    return false;
  }
  return dispersal.IsValid(error);
}

PartitionResult ComputePartition(const CvGame& game, const PartitionOptions& options,
                                 const RunContext& run, const DispersalResult* cached,
                                 const EndPointSet* band_end_points) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!game.IsValid(&error)) throw std::invalid_argument(error);
  PartitionResult result;
  result.bup = ClassicalBupCircle(game);
  if (cached) {
    result.dispersal = *cached;
  } else {
    RunContext sub = run;
    sub.on_progress = [&run](double f) { run.Progress(0.4 * f); };
    result.dispersal = FindDispersalPoint(game, options.dispersal, sub);
  }
  const DispersalResult& ds = result.dispersal;
  if (ds.status != Status::kOk) {
    result.status = ds.status;
    result.message = "no p-axis partition: " + ds.message;
    return result;
  }
  result.rear_p_ft = ds.x_ds.p_ft;
  result.front_p_ft = game.target.semi_minor_ft;  // x_PB: P_K = P_K* with boresight on q = 0
  // x_DS ahead of x_PB bounds no interval (partition.h): the VV partition's rule.
  result.interval_bounded_by_x_ds = detail::XdsBoundsInterval(result.rear_p_ft, result.front_p_ft);

  BackwardIntegrator integrator;
  BackwardOptions o = options.dispersal.integration;
  o.horizon_s = options.band_horizon_s;
  o.sample_spacing_s = 0.0;
  o.stop_at_q_crossing = 1;
  o.box.reset();
  o.singular_arc.reset();
  auto add_crossing = [&](const Trajectory& tr, CrossingPoint cp) {
    ++result.trajectories_integrated;
    const TrajectoryEvent* c = tr.QCrossing(1);
    if (!c || tr.status != Status::kOk) return;
    cp.p_ft = c->point.p_ft;
    cp.relative_heading_rad = c->point.relative_heading_rad;
    cp.t_s = c->point.t_s;
    cp.within_interval = result.interval_bounded_by_x_ds && cp.p_ft >= result.rear_p_ft && cp.p_ft <= result.front_p_ft;
    detail::AddWithMirror(cp, &result.crossings);
  };
  const std::size_t total = options.band_nus.size() + 2 * static_cast<std::size_t>(options.singular_family_samples);
  std::size_t done = 0;
  auto progress = [&]() {
    ++done;
    run.Progress(0.4 + 0.6 * static_cast<double>(done) / static_cast<double>(std::max<std::size_t>(total, 1)));
  };
  // The band's end points: the given set (the same FindEndPoints call), or computed per ν.
  auto band_from = [&](const std::vector<EndPoint>& points) {
    for (const EndPoint& ep : points) {
      if (ep.half_plane != HalfPlane::kUpper || ep.spurious) continue;  // see endpoints.h
      CrossingPoint cp;
      cp.nu = ep.nu;
      cp.branch = ep.branch;
      add_crossing(integrator.Integrate(game, ep.x, ep.lambda, ep.controls, o), cp);
    }
  };
  if (band_end_points) {
    band_from(band_end_points->points);
    done += options.band_nus.size();
  }
  for (std::size_t i = 0; !band_end_points && i < options.band_nus.size(); ++i) {
    std::vector<EndPoint> points =
        EndPointsForNu(game, HalfPlane::kUpper, options.band_nus[i], options.dispersal.end_points);
    for (EndPoint& ep : points) ClassifyEndPoint(game, options.dispersal.end_points, &ep);
    band_from(points);
    if (run.Cancelled()) {
      result.status = Status::kCancelled;
      result.message = "cancelled";
      return result;
    }
    progress();
  }
  const EndPoint& ep = ds.end_point;
  bool dash_recorded = false;
  for (int sign : {-1, +1}) {
    for (int k = 0; k < options.singular_family_samples; ++k) {
      const double dwell = options.singular_family_samples > 1
                               ? options.dispersal.max_dwell_s * k / (options.singular_family_samples - 1)
                               : 0.0;
      BackwardOptions os = o;
      os.horizon_s = options.band_horizon_s + dwell - ds.arc.enter_time_s;
      os.singular_arc = SingularArcPlan{ds.arc.enter_time_s, dwell, sign};
      CrossingPoint cp;
      cp.nu = ds.arc.nu;
      cp.branch = ds.arc.branch;
      cp.from_singular_arc = true;
      cp.dwell_s = dwell;
      const Trajectory tr = integrator.Integrate(game, ep.x, ep.lambda, ep.controls, os);
      // A member whose first crossing comes while still on the arc (the straight dash) is
      // the same crossing for every longer dwell and either exit sign: keep it once.
      const TrajectoryEvent* c = tr.QCrossing(1);
      const bool on_arc = c && c->point.t_s > ds.arc.enter_time_s - dwell;
      if (on_arc && dash_recorded) {
        ++result.trajectories_integrated;
      } else {
        dash_recorded = dash_recorded || on_arc;
        add_crossing(tr, cp);
      }
      if (run.Cancelled()) {
        result.status = Status::kCancelled;
        result.message = "cancelled";
        return result;
      }
      progress();
    }
  }
  int behind = 0, ahead = 0;
  for (const CrossingPoint& c : result.crossings) {
    if (c.mirrored) continue;
    ++(c.p_ft >= result.rear_p_ft ? ahead : behind);
    if (result.interval_bounded_by_x_ds && !c.within_interval) ++result.crossings_outside_interval;
  }

  // The band: extremes of the crossing headings per p bin over [rear, front] (when x_DS
  // bounds the interval, else over the crossings' own range).
  const detail::BandRange range = detail::BandRangeOf(result.interval_bounded_by_x_ds, result.rear_p_ft, result.front_p_ft, result.crossings, options.band_bins);
  result.band_p_min_ft = range.lo;
  result.band_p_max_ft = range.hi;
  result.band = detail::BandBins<HeadingBandBin>(result.crossings, range.lo, range.hi, range.bins,
                                                 [](HeadingBandBin&, const CrossingPoint&, bool) {});
  if (result.interval_bounded_by_x_ds) {
    result.projection = detail::PqProjection(game.target, ds);  // Fig 10
    // Thesis ch. VII: against an evader whose turning is cut far enough, "those trajectories
    // examined did not appear to enclose the capture space". Where P both outruns E and turns
    // on a tighter radius V²/(g·u_max), the level set shows why for the 3 g / 2.5 g game
    // (docs/DESIGN_STUDY.md): P captures from behind x_DS too, given time. Said, not hidden.
    const double pursuer_radius_ft = game.pursuer_speed_ft_s / game.PursuerMaxTurnRate();
    const double evader_radius_ft = game.evader_speed_ft_s / game.EvaderMaxTurnRate();
    if (game.pursuer_speed_ft_s > game.evader_speed_ft_s && pursuer_radius_ft < evader_radius_ft) {
      std::ostringstream note;
      note.setf(std::ios::fixed);
      note.precision(1);
      note << "note: P is faster than E and turns on a tighter radius (" << pursuer_radius_ft << " ft against "
           << evader_radius_ft << " ft): the construction's interval need not bound the capture region, which "
           << "can extend behind x_DS (thesis ch. VII); check it with a capture_region of a long horizon";
      result.message = note.str();
    }
  } else {
    result.message = detail::XdsAgainstFrontMessage(result.rear_p_ft, result.front_p_ft, false) +
                     detail::UnboundedIntervalMessage(static_cast<int>(result.crossings.size() / 2), range, behind, ahead);
  }
  run.Progress(1.0);
  return result;
}

}  // namespace pkbarrier
