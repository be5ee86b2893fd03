// The dispersal root followed in ε (vv/continuation.h).
#include "pkbarrier/vv/continuation.h"

#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "pkbarrier/endpoints.h"
#include "pkbarrier/root_finding.h"

namespace pkbarrier {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The failures' numbers, to 10 significant digits.
std::string Number(double v) {
  std::ostringstream out;
  out.precision(10);
  out << v;
  return out.str();
}

VvPlayer ScalePlayer(const VvPlayer& player, double epsilon) {
  AircraftParameters a = player.aircraft().parameters();
  // T = a + b h + c V and C_D = C_D0 + k1 C_L² + k2 C_L⁴: D is linear in the
  // three polar coefficients, so scaling them scales D.
  a.thrust_a_lb *= epsilon;
  a.thrust_b_lb_per_ft *= epsilon;
  a.thrust_c_lb_per_ft_s *= epsilon;
  a.cd0 *= epsilon;
  a.k1 *= epsilon;
  a.k2 *= epsilon;
  return VvPlayer(AircraftModel(a, player.aircraft().altitude_ft()), player.turn_limit());
}

// One evaluation of F at ν: the crossing nearest `t_ref` of the trajectory from the end
// point nearest `theta_ref`.
struct Evaluation {
  double psi = kNaN;
  VvBranchPoint point;
  Termination termination = Termination::kHorizon;
  bool no_end_point = false;  // the ν had no end point in the upper half plane
};

class RootFunction {
 public:
  RootFunction(const VvGame& game, const VvContinuationOptions& options, int* integrated)
      : game_(game), cv_(TerminalCvGame(game)), options_(options), integrated_(*integrated) {
    search_ = options.integration;
    search_.common.sample_spacing_s = 0.0;
    search_.common.box.reset();
    search_.common.stop_at_q_crossing = 0;
  }

  Evaluation At(double nu, double theta_ref, double t_ref) {
    Evaluation out;
    const std::vector<EndPoint> end_points = EndPointsForNu(cv_, HalfPlane::kUpper, nu, options_.end_points);
    const EndPoint* ep = nullptr;
    for (const EndPoint& e : end_points) {
      if (!ep || std::abs(e.theta_rad - theta_ref) < std::abs(ep->theta_rad - theta_ref)) ep = &e;
    }
    if (!ep) {
      out.no_end_point = true;
      return out;
    }
    const VvTrajectory tr = integrator_.Integrate(
        game_, ToVvState(ep->x, game_.pursuer_speed_tf_ft_s, game_.evader_speed_tf_ft_s), ToVvCostate(ep->lambda),
        ep->controls, search_);
    ++integrated_;
    out.termination = tr.termination;
    const VvTrajectoryEvent* nearest = nullptr;
    for (const VvTrajectoryEvent& e : tr.events) {
      if (e.kind != EventKind::kQCrossing || e.point.t_s >= -options_.min_crossing_time_s) continue;
      if (!nearest || std::abs(e.point.t_s - t_ref) < std::abs(nearest->point.t_s - t_ref)) nearest = &e;
    }
    if (!nearest) return out;
    out.psi = nearest->point.relative_heading_rad;
    out.point.nu = nu;
    out.point.theta_rad = ep->theta_rad;
    out.point.t0_s = nearest->point.t_s;
    out.point.p_ft = nearest->point.p_ft;
    out.point.residual_rad = out.psi;
    out.point.x = nearest->point.x;
    out.point.lambda = nearest->point.lambda;
    return out;
  }

 private:
  const VvGame& game_;
  const CvGame cv_;
  const VvContinuationOptions& options_;
  int& integrated_;
  VvBackwardOptions search_;
  VvBackwardIntegrator integrator_;
};

// The root near `nu_guess` at one ε, or why there is none.
struct Correction {
  std::optional<VvBranchPoint> root;
  std::string failure;
};

Correction Correct(const VvGame& game, double epsilon, double nu_guess, double theta_ref, double t_ref,
                   const VvContinuationOptions& options, int* integrated) {
  RootFunction f(game, options, integrated);
  Correction out;
  double half = options.first_bracket_nu;
  for (int k = 0; k <= options.bracket_doublings; ++k, half *= 2.0) {
    const double a = nu_guess - half, b = nu_guess + half;
    const Evaluation fa = f.At(a, theta_ref, t_ref), fb = f.At(b, theta_ref, t_ref);
    if (fa.no_end_point || fb.no_end_point) {
      out.failure = "no end point in the upper half plane for nu = " + Number(fa.no_end_point ? a : b);
      return out;
    }
    if (!std::isfinite(fa.psi) || !std::isfinite(fb.psi)) {
      out.failure = "no q = 0 crossing at all (before t = -" + Number(options.min_crossing_time_s) +
                    " s) for nu = " + Number(std::isfinite(fa.psi) ? b : a) + ": the trajectory ran to its " +
                    TerminationToString(std::isfinite(fa.psi) ? fb.termination : fa.termination) +
                    " (the crossing near t = " + Number(t_ref) + " s has gone: q(t) no longer reaches 0)";
      return out;
    }
    if (std::signbit(fa.psi) == std::signbit(fb.psi) && fa.psi != 0.0 && fb.psi != 0.0) continue;  // no sign change
    double theta = theta_ref;
    const BracketedRoot r = BrentRoot(
        [&](double nu) {
          const Evaluation e = f.At(nu, theta, t_ref);
          return e.psi;
        },
        a, b, fa.psi, fb.psi, options.nu_tolerance);
    const Evaluation at = f.At(r.x, theta, t_ref);
    if (!r.converged || !std::isfinite(at.psi) || std::abs(at.psi) > options.root_tolerance_rad) {
      out.failure = "psi changes sign for nu in [" + Number(a) + ", " + Number(b) + "] by a jump, not through zero (" +
                    Number(fa.psi) + " to " + Number(fb.psi) + " rad; at the refined nu " + Number(r.x) +
                    (std::isfinite(at.psi) ? " |psi| = " + Number(std::abs(at.psi)) + " rad)" : " no crossing near t0)");
      return out;
    }
    VvBranchPoint p = at.point;
    p.epsilon = epsilon;
    out.root = p;
    return out;
  }
  out.failure = "psi keeps its sign for nu within +-" + Number(half / 2.0) + " of the prediction " + Number(nu_guess);
  return out;
}

}  // namespace

VvGame ScaleSpeedDynamics(const VvGame& game, double epsilon) {
  if (!std::isfinite(epsilon) || epsilon < 0.0) {
    throw std::invalid_argument("epsilon must be finite and >= 0, got " + std::to_string(epsilon));
  }
  VvGame scaled(ScalePlayer(game.pursuer, epsilon), ScalePlayer(game.evader, epsilon));
  scaled.pursuer_speed_tf_ft_s = game.pursuer_speed_tf_ft_s;
  scaled.evader_speed_tf_ft_s = game.evader_speed_tf_ft_s;
  scaled.gravity_ft_s2 = game.gravity_ft_s2;
  scaled.target = game.target;
  return scaled;
}

VvContinuationOptions::VvContinuationOptions() { integration.common.horizon_s = 120.0; }

VvDispersalBranch FollowVvDispersalRoot(const VvGame& game, double epsilon_from, double epsilon_to, double nu_start,
                                        double t0_start_s, const VvContinuationOptions& options,
                                        const RunContext& run) {
  if (!(options.min_epsilon_step > 0.0) || options.max_epsilon_step < options.min_epsilon_step ||
      options.epsilon_step < options.min_epsilon_step || options.epsilon_step > options.max_epsilon_step ||
      !(options.first_bracket_nu > 0.0)) {
    throw std::invalid_argument("continuation steps must satisfy 0 < min <= step <= max and the bracket be > 0");
  }
  for (double e : {epsilon_from, epsilon_to}) {
    if (!std::isfinite(e) || e < 0.0) throw std::invalid_argument("epsilon must be finite and >= 0, got " + std::to_string(e));
  }
  VvDispersalBranch branch;
  const double direction = epsilon_to >= epsilon_from ? 1.0 : -1.0;
  // The start's end point is the rear one of its ν (branch 0, the smallest θ), as the ν
  // search's roots are; later steps take the one nearest the previous root's θ.
  constexpr double kRearEndPoint = 0.0;
  Correction first = Correct(ScaleSpeedDynamics(game, epsilon_from), epsilon_from, nu_start, kRearEndPoint, t0_start_s,
                             options, &branch.trajectories_integrated);
  if (!first.root) {
    branch.lost_at_epsilon = epsilon_from;
    branch.lost_reason = "the start is not a root: " + first.failure;
    return branch;
  }
  branch.points.push_back(*first.root);
  double step = options.epsilon_step;
  while (true) {
    if (run.Cancelled()) {
      branch.lost_at_epsilon = branch.points.back().epsilon;
      branch.lost_reason = "cancelled";
      break;
    }
    const VvBranchPoint& last = branch.points.back();
    if (direction * (epsilon_to - last.epsilon) <= 1e-15) {
      branch.reached_end = true;
      break;
    }
    const double epsilon = direction > 0 ? std::min(last.epsilon + step, epsilon_to) : std::max(last.epsilon - step, epsilon_to);
    // Secant predictor for ν(ε) from the last two roots.
    double nu_guess = last.nu;
    if (branch.points.size() >= 2) {
      const VvBranchPoint& before = branch.points[branch.points.size() - 2];
      nu_guess += (last.nu - before.nu) / (last.epsilon - before.epsilon) * (epsilon - last.epsilon);
    }
    Correction c = Correct(ScaleSpeedDynamics(game, epsilon), epsilon, nu_guess, last.theta_rad, last.t0_s, options,
                           &branch.trajectories_integrated);
    if (c.root) {
      branch.points.push_back(*c.root);
      step = std::min(step * 2.0, options.max_epsilon_step);
      run.Progress(std::abs(epsilon - epsilon_from) / std::max(1e-300, std::abs(epsilon_to - epsilon_from)));
      continue;
    }
    // Halved (the step actually taken, which may have been clamped at epsilon_to) down to
    // the smallest step; a failure at the smallest step ends the branch.
    const double taken = std::abs(epsilon - last.epsilon);
    if (taken <= options.min_epsilon_step) {
      branch.lost_at_epsilon = epsilon;
      branch.lost_reason = c.failure;
      break;
    }
    step = std::max(taken / 2.0, options.min_epsilon_step);
  }
  return branch;
}

}  // namespace pkbarrier
