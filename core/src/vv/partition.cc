#include "pkbarrier/vv/partition.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "partition_geometry.h"

namespace pkbarrier {

bool VvPartitionOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!PartitionBandOptions::IsValid(error)) return false;
  if (end_speeds.size() > 1000) return fail("end_speeds must hold at most 1000 pairs");
  if (!std::isfinite(band_sample_spacing_s) || band_sample_spacing_s < 0.0) {
    return fail("band_sample_spacing_s must be finite and >= 0");
  }
  return dispersal.IsValid(error);
}

VvPartitionResult ComputeVvPartition(const VvGame& game, const VvPartitionOptions& options, const RunContext& run,
                                     const VvDispersalResult* cached, const EndPointSet* band_end_points) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!game.IsValid(&error)) throw std::invalid_argument(error);
  // One game per end-speed pair: the VV end points are the CV end points at those speeds.
  std::vector<VvEndSpeeds> speeds = options.end_speeds;
  if (speeds.empty()) speeds.push_back({game.pursuer_speed_tf_ft_s, game.evader_speed_tf_ft_s});
  std::vector<VvGame> games;
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    VvGame g = game;
    g.pursuer_speed_tf_ft_s = speeds[k].pursuer_ft_s;
    g.evader_speed_tf_ft_s = speeds[k].evader_ft_s;
    if (!g.IsValid(&error)) throw std::invalid_argument("end_speeds[" + std::to_string(k) + "]: " + error);
    games.push_back(g);
  }

  VvPartitionResult result;
  result.front_p_ft = game.target.semi_minor_ft;  // x_PB: P_K = P_K* with boresight on q = 0
  result.dispersal = cached ? *cached : FindVvDispersalPoint(game, options.dispersal, run.Within(0.0, 0.4));
  const VvDispersalResult& ds = result.dispersal;
  if (ds.status != Status::kOk) {
    result.status = ds.status;
    result.message = "no p-axis partition: " + ds.message;
    return result;
  }
  result.x_ds_p_ft = ds.p_ft;
  result.interval_bounded_by_x_ds = detail::XdsBoundsInterval(ds.p_ft, result.front_p_ft);

  VvBackwardIntegrator integrator;
  VvBackwardOptions o = options.dispersal.integration;
  o.common.horizon_s = options.band_horizon_s;
  o.common.sample_spacing_s = options.band_sample_spacing_s;
  o.common.stop_at_q_crossing = 2;  // enough to pass the end point's own neighbourhood
  o.common.box.reset();
  o.common.singular_arc.reset();
  const RunContext cancel_only = run.WithoutProgress();  // progress is this function's
  const double min_time = options.dispersal.min_crossing_time_s;
  auto trace = [&](const VvGame& g, const EndPoint& ep) {
    if (ep.half_plane != HalfPlane::kUpper || ep.spurious) return;  // as the CV partition
    const VvState x = ToVvState(ep.x, g.pursuer_speed_tf_ft_s, g.evader_speed_tf_ft_s);
    const VvTrajectory tr = integrator.Integrate(g, x, ToVvCostate(ep.lambda), ep.controls, o, cancel_only);
    ++result.trajectories_integrated;
    // The first crossing more than min_time before t_f (vv/dispersal.cc's cut).
    const VvTrajectoryEvent* e = tr.FirstQCrossingBefore(-min_time);
    if (!e) {
      if (tr.status == Status::kOutOfDomain) {
        ++result.trajectories_out_of_domain;
      } else if (tr.status == Status::kOk) {
        ++result.trajectories_without_crossing;
      } else if (tr.status != Status::kCancelled) {
        ++result.trajectories_failed;
      }
      return;
    }
    VvCrossingPoint cp;
    cp.p_ft = e->point.p_ft;
    cp.relative_heading_rad = e->point.relative_heading_rad;
    cp.pursuer_speed_ft_s = e->point.x[4];
    cp.evader_speed_ft_s = e->point.x[5];
    cp.t_s = e->point.t_s;
    cp.nu = ep.nu;
    cp.branch = ep.branch;
    cp.end_speeds = {g.pursuer_speed_tf_ft_s, g.evader_speed_tf_ft_s};
    cp.hamiltonian = e->point.hamiltonian;
    cp.max_abs_hamiltonian = tr.max_abs_hamiltonian;
    cp.ahead_of_x_ds = cp.p_ft >= result.x_ds_p_ft;
    cp.within_interval = result.interval_bounded_by_x_ds && cp.p_ft >= result.x_ds_p_ft && cp.p_ft <= result.front_p_ft;
    detail::AddWithMirror(cp, &result.crossings);
  };
  auto cancelled = [&]() {
    if (!run.Cancelled()) return false;
    result.status = Status::kCancelled;
    result.message = "cancelled";
    return true;
  };
  const std::size_t total = std::max<std::size_t>(speeds.size() * options.band_nus.size(), 1);
  std::size_t done = 0;
  auto progress = [&](std::size_t steps) {
    done += steps;
    run.Progress(0.4 + 0.6 * static_cast<double>(done) / static_cast<double>(total));
  };
  for (std::size_t k = 0; k < games.size(); ++k) {
    const VvGame& g = games[k];
    const bool own = g.pursuer_speed_tf_ft_s == game.pursuer_speed_tf_ft_s &&
                     g.evader_speed_tf_ft_s == game.evader_speed_tf_ft_s;
    if (own && band_end_points) {
      for (const EndPoint& ep : band_end_points->points) trace(g, ep);
      if (cancelled()) return result;
      progress(options.band_nus.size());
      continue;
    }
    const CvGame cv = TerminalCvGame(g);
    for (double nu : options.band_nus) {
      std::vector<EndPoint> points = EndPointsForNu(cv, HalfPlane::kUpper, nu, options.dispersal.end_points);
      for (EndPoint& ep : points) {
        ClassifyEndPoint(cv, options.dispersal.end_points, &ep);
        trace(g, ep);
      }
      if (cancelled()) return result;
      progress(1);
    }
  }

  for (const VvCrossingPoint& c : result.crossings) {
    if (c.mirrored) continue;
    ++(c.ahead_of_x_ds ? result.crossings_ahead_of_x_ds : result.crossings_behind_x_ds);
    if (result.interval_bounded_by_x_ds && !c.within_interval) ++result.crossings_outside_interval;
  }

  // The band over [x_DS, x_PB] when x_DS bounds it, else over the crossings' own range.
  const detail::BandRange range = detail::BandRangeOf(result.interval_bounded_by_x_ds, result.x_ds_p_ft, result.front_p_ft, result.crossings, options.band_bins);
  result.band_p_min_ft = range.lo;
  result.band_p_max_ft = range.hi;
  result.band = detail::BandBins<VvHeadingBandBin>(
      result.crossings, result.band_p_min_ft, result.band_p_max_ft, range.bins,
      [](VvHeadingBandBin& bin, const VvCrossingPoint& c, bool first) {
        if (first) {
          bin.pursuer_speed_min_ft_s = bin.pursuer_speed_max_ft_s = c.pursuer_speed_ft_s;
          bin.evader_speed_min_ft_s = bin.evader_speed_max_ft_s = c.evader_speed_ft_s;
        }
        bin.pursuer_speed_min_ft_s = std::min(bin.pursuer_speed_min_ft_s, c.pursuer_speed_ft_s);
        bin.pursuer_speed_max_ft_s = std::max(bin.pursuer_speed_max_ft_s, c.pursuer_speed_ft_s);
        bin.evader_speed_min_ft_s = std::min(bin.evader_speed_min_ft_s, c.evader_speed_ft_s);
        bin.evader_speed_max_ft_s = std::max(bin.evader_speed_max_ft_s, c.evader_speed_ft_s);
      });

  const int computed = static_cast<int>(result.crossings.size() / 2);
  std::ostringstream msg;
  msg << detail::XdsAgainstFrontMessage(result.x_ds_p_ft, result.front_p_ft, result.interval_bounded_by_x_ds);
  if (result.interval_bounded_by_x_ds) {
    msg << "the p-axis interval is [x_DS, x_PB]; " << result.crossings_outside_interval << " of " << computed
        << " crossings lie outside it";
    result.projection = detail::PqProjection(game.target, ds);  // Fig 10, as the CV one
  } else {
    msg << detail::UnboundedIntervalMessage(computed, range, result.crossings_behind_x_ds, result.crossings_ahead_of_x_ds);
  }
  msg << "; of " << result.trajectories_integrated << " band trajectories " << result.trajectories_out_of_domain
      << " left the speed validity before crossing, " << result.trajectories_without_crossing
      << " reached the horizon without crossing";
  if (result.trajectories_failed > 0) msg << ", " << result.trajectories_failed << " failed";
  result.message = msg.str();
  run.Progress(1.0);
  return result;
}

}  // namespace pkbarrier
