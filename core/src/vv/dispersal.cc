#include "pkbarrier/vv/dispersal.h"

#include "bracketing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "pkbarrier/root_finding.h"

namespace pkbarrier {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A sign change of the crossing heading larger than this is the ±π wrap or a jump to
// another crossing, not a zero.
constexpr double kJumpRad = M_PI / 2.0;

struct Crossing {
  double psi = kNaN;
  double theta = kNaN;
  int index = 0;  // of the crossing among all q = 0 crossings
  const EndPoint* end_point = nullptr;
};

}  // namespace

const char* VvDispersalMethodToString(VvDispersalMethod method) {
  switch (method) {
    case VvDispersalMethod::kSingularArc: return "singular_arc";
    case VvDispersalMethod::kNuSearch: return "nu_search";
  }
  return "unknown";
}

bool VvDispersalOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!std::isfinite(nu_min) || !std::isfinite(nu_max) || !(nu_min < nu_max)) {
    return fail("nu search interval must satisfy nu_min < nu_max");
  }
  if (nu_samples < 2 || nu_samples > 10000) return fail("nu_samples must be within [2, 10000]");
  if (!(nu_tolerance > 0.0)) return fail("nu_tolerance must be > 0");
  if (!std::isfinite(min_crossing_time_s) || min_crossing_time_s < 0.0) {
    return fail("min_crossing_time_s must be finite and >= 0");
  }
  if (!std::isfinite(search_horizon_s) || search_horizon_s <= 0.0) return fail("search_horizon_s must be > 0");
  if (!singular_arc.IsValid(error)) return false;
  return integration.IsValid(error);
}

VvDispersalResult FindVvDispersalPoint(const VvGame& game, const VvDispersalOptions& options,
                                       const RunContext& run) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!game.IsValid(&error)) throw std::invalid_argument(error);
  const CvGame cv = TerminalCvGame(game);
  VvDispersalResult result;
  VvBackwardIntegrator integrator;
  const double vp = game.pursuer_speed_tf_ft_s, ve = game.evader_speed_tf_ft_s;
  const RunContext final_run = run.WithoutProgress();  // progress is this function's

  // The two trajectories to the k-th crossing from `ep` and its mirror, and λ(t0).
  auto finish = [&](const EndPoint& ep, VvBackwardOptions o, int crossing) {
    o.common.stop_at_q_crossing = crossing;
    o.common.box.reset();
    const VvState x = ToVvState(ep.x, vp, ve);
    const VvCostate l = ToVvCostate(ep.lambda);
    result.trajectory = integrator.Integrate(game, x, l, ep.controls, o, final_run);
    if (o.common.singular_arc) o.common.singular_arc->exit_sign = -o.common.singular_arc->exit_sign;
    const VvState xm = VvMirrorState(x);
    const VvCostate lm = VvMirrorCostate(l);
    result.mirror = integrator.Integrate(game, xm, lm, VvTerminalControls(game, xm, lm), o, final_run);
    result.trajectories_integrated += 2;
    const VvTrajectoryEvent* c1 = result.trajectory.QCrossing(crossing);
    const VvTrajectoryEvent* c2 = result.mirror.QCrossing(crossing);
    if (!c1 || !c2) {
      result.status = result.trajectory.status != Status::kOk ? result.trajectory.status : Status::kSolverFailure;
      result.message = "the final trajectories did not reach their q = 0 crossing: " + result.trajectory.message;
      return;
    }
    result.end_point = ep;
    result.nu = ep.nu;
    result.t0_s = c1->point.t_s;
    result.p_ft = c1->point.p_ft;
    result.q_ft = c1->point.q_ft;
    result.relative_heading_rad = c1->point.relative_heading_rad;
    result.x_ds = c1->point.x;
    result.lambda_t0 = c1->point.lambda;
    result.lambda_t0_mirror = c2->point.lambda;
    result.lambda_t0_ebody = ToVvEBodyCostate(c1->point.x, c1->point.lambda);
    result.lambda_t0_ebody_mirror = ToVvEBodyCostate(c2->point.x, c2->point.lambda);
    run.Progress(1.0);
  };

  const bool linear = !game.pursuer.HasSpeedDynamics() && !game.evader.HasSpeedDynamics() &&
                      !game.pursuer.DragConvexInControl();
  if (linear) {
    // V̇ ≡ 0: the CV game at the end speeds; its singular arc gives the free switch time.
    result.method = VvDispersalMethod::kSingularArc;
    DispersalOptions so = options.singular_arc;
    so.integration = options.integration.common;
    RunContext search_run = final_run;
    search_run.on_progress = [&](double f) { run.Progress(0.95 * f); };
    result.singular_arc = FindDispersalPoint(cv, so, search_run);
    const DispersalResult& d = result.singular_arc;
    result.trajectories_integrated = d.trajectories_integrated;
    if (d.status != Status::kOk) {
      result.status = d.status;
      result.message = d.message;
      return result;
    }
    VvBackwardOptions o = options.integration;
    o.common.horizon_s = so.search_horizon_s + so.max_dwell_s - d.arc.enter_time_s;
    o.common.singular_arc = SingularArcPlan{d.arc.enter_time_s, d.dwell_s, d.exit_sign};
    finish(d.end_point, o, 1);
    return result;
  }

  // --- the ν search --------------------------------------------------------------------
  result.method = VvDispersalMethod::kNuSearch;
  VvBackwardOptions search = options.integration;
  search.common.horizon_s = options.search_horizon_s;
  search.common.sample_spacing_s = 0.0;
  search.common.box.reset();
  search.common.stop_at_q_crossing = 0;
  auto crossing_at = [&](double nu, double theta_hint, std::vector<EndPoint>* store) {
    Crossing c;
    *store = EndPointsForNu(cv, HalfPlane::kUpper, nu, options.end_points);
    const EndPoint* ep = detail::NearestEndPoint(*store, theta_hint);
    if (!ep) return c;
    VvBackwardOptions o = search;
    // Enough crossings to pass the end point's own neighbourhood.
    o.common.stop_at_q_crossing = 2;
    const VvTrajectory tr =
        integrator.Integrate(game, ToVvState(ep->x, vp, ve), ToVvCostate(ep->lambda), ep->controls, o);
    ++result.trajectories_integrated;
    c.theta = ep->theta_rad;
    c.end_point = ep;
    // The first crossing more than min_crossing_time_s before t_f.
    const VvTrajectoryEvent* e = tr.FirstQCrossingBefore(-options.min_crossing_time_s);
    if (!e) return c;
    c.psi = e->point.relative_heading_rad;
    c.index = e->crossing_index;
    return c;
  };

  struct Sample {
    double theta, psi;
  };
  std::vector<std::vector<Sample>> grid(static_cast<std::size_t>(options.nu_samples));
  std::vector<double> nus(grid.size());
  std::vector<EndPoint> store;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    nus[i] = options.nu_min + (options.nu_max - options.nu_min) * static_cast<double>(i) /
                                  static_cast<double>(grid.size() - 1);
    const std::vector<EndPoint> eps = EndPointsForNu(cv, HalfPlane::kUpper, nus[i], options.end_points);
    for (const EndPoint& ep : eps) {
      const Crossing c = crossing_at(nus[i], ep.theta_rad, &store);
      grid[i].push_back({ep.theta_rad, c.psi});
    }
    if (run.Cancelled()) {
      result.status = Status::kCancelled;
      result.message = "cancelled";
      return result;
    }
    run.Progress(0.8 * static_cast<double>(i + 1) / static_cast<double>(grid.size()));
  }
  struct Root {
    VvDispersalCandidate candidate;
    EndPoint end_point;
    int crossing = 0;
  };
  std::vector<Root> roots;
  for (std::size_t i = 0; i + 1 < grid.size(); ++i) {
    for (const Sample& a : grid[i]) {
      const Sample* b = detail::NextOnBranch(grid[i + 1], a.theta);
      if (!b || !detail::BracketsZero(a.psi, b->psi, kJumpRad)) continue;
      double hint = a.theta;
      std::vector<EndPoint> inner;
      auto f = [&](double nu) {
        const Crossing c = crossing_at(nu, hint, &inner);
        if (std::isfinite(c.theta)) hint = c.theta;
        return c.psi;
      };
      const BracketedRoot r = BrentRoot(f, nus[i], nus[i + 1], a.psi, b->psi, options.nu_tolerance);
      const Crossing c = crossing_at(r.x, hint, &inner);
      // A jump of the crossing inside the bracket shows as a large |ψ| at the "root".
      if (!r.converged || !std::isfinite(c.psi) || std::abs(c.psi) > 1e-6 || !c.end_point) continue;
      EndPoint ep = *c.end_point;
      ClassifyEndPoint(cv, options.end_points, &ep);
      VvBackwardOptions o = search;
      o.common.stop_at_q_crossing = c.index;
      const VvTrajectory tr = integrator.Integrate(game, ToVvState(ep.x, vp, ve), ToVvCostate(ep.lambda),
                                                   ep.controls, o);
      ++result.trajectories_integrated;
      const VvTrajectoryEvent* e = tr.QCrossing(c.index);
      if (!e) continue;
      Root root;
      root.candidate = {r.x, ep.branch, ep.theta_rad, e->point.t_s, e->point.p_ft,
                        std::abs(e->point.relative_heading_rad), ep.spurious};
      root.end_point = ep;
      root.crossing = c.index;
      result.candidates.push_back(root.candidate);
      roots.push_back(root);
    }
  }
  // x_DS bounds the starting points on the p axis from the rear (ch. V): take the
  // rearmost root from a valid end point.
  const Root* chosen = nullptr;
  for (const Root& r : roots) {
    if (!r.candidate.end_point_spurious && (!chosen || r.candidate.p_ft < chosen->candidate.p_ft)) chosen = &r;
  }
  if (!chosen) {
    result.status = Status::kNoSolution;
    result.message =
        "no dispersal point on the p axis: no end point with nu in [" + std::to_string(options.nu_min) + ", " +
        std::to_string(options.nu_max) + "] has a co-heading (x3 - x4 = 0) q = 0 crossing within " +
        std::to_string(options.search_horizon_s) + " s and the speed validity of the model";
    return result;
  }
  VvBackwardOptions o = options.integration;
  o.common.horizon_s = options.search_horizon_s;
  finish(chosen->end_point, o, chosen->crossing);
  return result;
}

}  // namespace pkbarrier
