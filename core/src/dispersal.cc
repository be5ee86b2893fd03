#include "pkbarrier/dispersal.h"

#include "bracketing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "pkbarrier/root_finding.h"

namespace pkbarrier {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A sign change of the crossing heading larger than this is the ±π wrap, not a zero.
constexpr double kWrapJumpRad = M_PI / 2.0;

std::string Num(double v) {
  std::ostringstream os;
  os << std::setprecision(6) << v;
  return os.str();
}

BackwardOptions SearchOptions(const DispersalOptions& options, double horizon_s) {
  BackwardOptions o = options.integration;
  o.horizon_s = horizon_s;
  o.sample_spacing_s = 0.0;
  o.box.reset();
  o.singular_arc.reset();
  o.stop_at_q_crossing = 0;
  o.pursuer_switching = true;
  return o;
}

}  // namespace

bool DispersalOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!std::isfinite(nu_min) || !std::isfinite(nu_max) || !(nu_min < nu_max) || nu_max >= 0.0) {
    return fail("nu search interval must satisfy nu_min < nu_max < 0");
  }
  if (nu_samples < 2 || nu_samples > 10000) return fail("nu_samples must be within [2, 10000]");
  if (!(nu_tolerance > 0.0)) return fail("nu_tolerance must be > 0");
  if (!std::isfinite(max_dwell_s) || max_dwell_s <= 0.0) return fail("max_dwell_s must be > 0");
  if (dwell_samples < 2 || dwell_samples > 10000) return fail("dwell_samples must be within [2, 10000]");
  if (!(dwell_tolerance_s > 0.0)) return fail("dwell_tolerance_s must be > 0");
  if (!std::isfinite(search_horizon_s) || search_horizon_s <= 0.0) return fail("search_horizon_s must be > 0");
  return integration.IsValid(error);
}

double FirstLambda3Maximum(const CvGame& game, double nu, double theta_hint,
                           const DispersalOptions& options, BackwardIntegrator* integrator,
                           SingularArcCandidate* candidate, std::string* failure) {
  const std::vector<EndPoint> points = EndPointsForNu(game, HalfPlane::kUpper, nu, options.end_points);
  const EndPoint* ep = detail::NearestEndPoint(points, theta_hint);
  if (!ep) return kNaN;
  BackwardOptions o = SearchOptions(options, options.search_horizon_s);
  o.pursuer_switching = false;  // G is defined with P's arc held (smooth in ν)
  o.stop_at_lambda3_maximum = 1;
  const Trajectory tr = integrator->Integrate(game, ep->x, ep->lambda, ep->controls, o);
  if (tr.status == Status::kSolverFailure && failure) *failure = tr.message;
  if (tr.status != Status::kOk || tr.termination != Termination::kLambda3Maximum) return kNaN;
  const TrajectoryEvent* maximum = nullptr;
  for (const TrajectoryEvent& e : tr.events) {
    if (e.kind == EventKind::kLambda3Maximum) maximum = &e;
  }
  if (!maximum) return kNaN;
  const TrajectoryPoint& pt = maximum->point;
  if (candidate) {
    candidate->nu = nu;
    candidate->branch = ep->branch;
    candidate->theta_rad = ep->theta_rad;
    candidate->enter_time_s = pt.t_s;
    candidate->x_enter = pt.x;
    candidate->lambda_enter = pt.lambda;
    candidate->lambda3_residual = std::abs(pt.lambda[2]);
    const double along = pt.lambda[0] * std::cos(pt.x[2]) + pt.lambda[1] * std::sin(pt.x[2]);
    const double norm = std::hypot(pt.lambda[0], pt.lambda[1]);
    candidate->kelley_cosine = norm > 0.0 ? along / norm : 0.0;
    // (cos x3, sin x3) = −(λ1, λ2)/|(λ1, λ2)| (5-10 with B-15), to 1e-6 in the cosine.
    candidate->kelley_ok = candidate->kelley_cosine < -1.0 + 1e-6;
  }
  return pt.lambda[2];
}

DispersalResult FindDispersalPoint(const CvGame& game, const DispersalOptions& options,
                                   const RunContext& run) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!game.IsValid(&error)) throw std::invalid_argument(error);
  DispersalResult result;
  BackwardIntegrator integrator;
  auto cancelled = [&]() {
    if (!run.Cancelled()) return false;
    result.status = Status::kCancelled;
    result.message = "cancelled";
    return true;
  };

  // --- 1. the tangency search over ν < 0 --------------------------------------------
  struct Sample {
    double theta;
    double g;
  };
  std::string search_failure;  // the last CVODE failure met by the searches, if any
  std::vector<std::vector<Sample>> grid(static_cast<std::size_t>(options.nu_samples));
  std::vector<double> nus(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    nus[i] = options.nu_min + (options.nu_max - options.nu_min) * static_cast<double>(i) /
                                  static_cast<double>(grid.size() - 1);
    for (const EndPoint& ep : EndPointsForNu(game, HalfPlane::kUpper, nus[i], options.end_points)) {
      grid[i].push_back({ep.theta_rad, FirstLambda3Maximum(game, nus[i], ep.theta_rad, options,
                                                           &integrator, nullptr, &search_failure)});
      ++result.trajectories_integrated;
    }
    if (cancelled()) return result;
    run.Progress(0.5 * static_cast<double>(i + 1) / static_cast<double>(grid.size()));
  }
  for (std::size_t i = 0; i + 1 < grid.size(); ++i) {
    for (const Sample& a : grid[i]) {
      const Sample* b = detail::NextOnBranch(grid[i + 1], a.theta);
      if (!b || !detail::ChangesSign(a.g, b->g)) continue;
      double hint = a.theta;
      auto g = [&](double nu) {
        SingularArcCandidate c;
        const double v = FirstLambda3Maximum(game, nu, hint, options, &integrator, &c, &search_failure);
        ++result.trajectories_integrated;
        if (std::isfinite(v)) hint = c.theta_rad;
        return v;
      };
      const BracketedRoot r = BrentRoot(g, nus[i], nus[i + 1], a.g, b->g, options.nu_tolerance);
      SingularArcCandidate c;
      if (!r.converged || !std::isfinite(FirstLambda3Maximum(game, r.x, hint, options, &integrator, &c))) continue;
      const std::vector<EndPoint> eps = EndPointsForNu(game, HalfPlane::kUpper, r.x, options.end_points);
      const EndPoint* ep = detail::NearestEndPoint(eps, c.theta_rad);
      EndPoint classified = *ep;
      ClassifyEndPoint(game, options.end_points, &classified);
      c.end_point_spurious = classified.spurious;
      result.candidates.push_back(c);
    }
  }
  if (cancelled()) return result;
  // The thesis finds one ν* per game; where several appear, take the valid one nearest ν = 0.
  const SingularArcCandidate* chosen = nullptr;
  for (const SingularArcCandidate& c : result.candidates) {
    if (c.kelley_ok && !c.end_point_spurious && (!chosen || c.nu > chosen->nu)) chosen = &c;
  }
  if (!chosen && !search_failure.empty()) {
    result.status = Status::kSolverFailure;
    result.message = "the singular-arc search could not integrate: " + search_failure;
    return result;
  }
  if (!chosen) {
    result.status = Status::kNoSolution;
    result.message = result.candidates.empty()
                         ? "no singular arc: lambda3 has no tangency to zero for nu in [" +
                               Num(options.nu_min) + ", " + Num(options.nu_max) + "] within " +
                               Num(options.search_horizon_s) + " s"
                         : "no singular arc: the tangencies found fail the Kelley condition or "
                           "start from spurious end points";
    return result;
  }
  result.arc = *chosen;
  {
    const std::vector<EndPoint> eps = EndPointsForNu(game, HalfPlane::kUpper, chosen->nu, options.end_points);
    result.end_point = *detail::NearestEndPoint(eps, chosen->theta_rad);
    ClassifyEndPoint(game, options.end_points, &result.end_point);
  }
  const EndPoint& ep = result.end_point;

  // --- 2. the switch time on the arc --------------------------------------------------
  const double horizon = options.search_horizon_s + options.max_dwell_s - chosen->enter_time_s;
  auto crossing_heading = [&](double dwell, int sign) {
    BackwardOptions o = SearchOptions(options, horizon);
    o.singular_arc = SingularArcPlan{chosen->enter_time_s, dwell, sign};
    o.stop_at_q_crossing = 1;
    const Trajectory tr = integrator.Integrate(game, ep.x, ep.lambda, ep.controls, o);
    ++result.trajectories_integrated;
    const TrajectoryEvent* c = tr.QCrossing(1);
    return c && tr.status == Status::kOk ? c->point.relative_heading_rad : kNaN;
  };
  struct Switch {
    double dwell;
    int sign;
  };
  std::vector<Switch> switches;
  const int n = options.dwell_samples;
  for (int sign : {-1, +1}) {
    double prev_d = 0.0, prev_f = crossing_heading(0.0, sign);
    for (int k = 1; k < n; ++k) {
      const double d = options.max_dwell_s * k / (n - 1);
      const double f = crossing_heading(d, sign);
      if (detail::BracketsZero(prev_f, f, kWrapJumpRad)) {
        const BracketedRoot r = BrentRoot([&](double x) { return crossing_heading(x, sign); }, prev_d,
                                          d, prev_f, f, options.dwell_tolerance_s);
        if (r.converged) switches.push_back({r.x, sign});
      }
      prev_d = d;
      prev_f = f;
      if (cancelled()) return result;
    }
    run.Progress(sign < 0 ? 0.75 : 0.95);
  }
  if (switches.empty()) {
    result.status = Status::kNoSolution;
    result.message = "singular arc found (nu* = " + Num(chosen->nu) +
                     ") but no switch time in [0, " + Num(options.max_dwell_s) +
                     "] s gives a co-heading q = 0 crossing: no dispersal point on the p axis";
    return result;
  }
  // The shortest dwell: the first dispersal point met backward from the end point.
  const Switch best = *std::min_element(switches.begin(), switches.end(),
                                        [](const Switch& a, const Switch& b) { return a.dwell < b.dwell; });
  result.dwell_s = best.dwell;
  result.exit_sign = best.sign;

  // --- 3. the two trajectories and λ(t0) ------------------------------------------------
  BackwardOptions o = options.integration;
  o.horizon_s = horizon;
  o.stop_at_q_crossing = 1;
  o.box.reset();
  o.singular_arc = SingularArcPlan{chosen->enter_time_s, best.dwell, best.sign};
  const RunContext final_run = run.WithoutProgress();  // progress is this function's
  result.trajectory = integrator.Integrate(game, ep.x, ep.lambda, ep.controls, o, final_run);
  const State xm = MirrorState(ep.x);
  const Costate lm = MirrorCostate(ep.lambda);
  o.singular_arc->exit_sign = -best.sign;
  result.mirror = integrator.Integrate(game, xm, lm, TerminalControls(game, xm, lm), o, final_run);
  result.trajectories_integrated += 2;
  const TrajectoryEvent* c1 = result.trajectory.QCrossing(1);
  const TrajectoryEvent* c2 = result.mirror.QCrossing(1);
  if (!c1 || !c2) {
    result.status = Status::kSolverFailure;
    result.message = "the final trajectories did not reach q = 0";
    return result;
  }
  result.x_ds = {c1->point.t_s, c1->point.p_ft, c1->point.q_ft, c1->point.relative_heading_rad, c1->point.x};
  result.lambda_t0 = c1->point.lambda;
  result.lambda_t0_mirror = c2->point.lambda;
  result.lambda_t0_ebody = ToEBodyCostate(c1->point.x, c1->point.lambda);
  result.lambda_t0_ebody_mirror = ToEBodyCostate(c2->point.x, c2->point.lambda);
  run.Progress(1.0);
  return result;
}

}  // namespace pkbarrier
