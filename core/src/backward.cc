#include "pkbarrier/backward.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "pkbarrier/endpoints.h"

#include "cvode_session.h"

namespace pkbarrier {
namespace {

// CVODE's state: x1..x4, λ3, λ4. λ1 and λ2 are constant along every extremal (λ̇1 = λ̇2 = 0,
// 5-2), so they are parameters of the right-hand side, not integrated: this saves a
// quarter of CVODE's vector work per step (which dominates at this size).
constexpr int kDim = 6;
// Root functions: 0 λ3 (P switch), 1 λ4 (E switch), 2 q, 3 λ̇3/V_p (λ3 extremum),
// 4..7 the box sides.
constexpr int kNumRoots = 8;

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }


}  // namespace

const char* PursuerArcToString(PursuerArc arc) {
  switch (arc) {
    case PursuerArc::kPositive: return "positive";
    case PursuerArc::kNegative: return "negative";
    case PursuerArc::kSingular: return "singular";
  }
  return "unknown";
}

bool BackwardOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& msg) {
    if (error) *error = msg;
    return false;
  };
  if (!PositiveFinite(rtol) || rtol >= 1e-2) return fail("rtol must be within (0, 1e-2)");
  if (!PositiveFinite(atol_position_ft) || !PositiveFinite(atol_heading_rad) ||
      !PositiveFinite(atol_costate)) {
    return fail("absolute tolerances must be finite and > 0");
  }
  if (!PositiveFinite(horizon_s)) return fail("horizon_s must be finite and > 0");
  if (stop_at_q_crossing < 0) return fail("stop_at_q_crossing must be >= 0");
  if (stop_at_lambda3_maximum < 0) return fail("stop_at_lambda3_maximum must be >= 0");
  if (!std::isfinite(sample_spacing_s) || sample_spacing_s < 0.0) {
    return fail("sample_spacing_s must be finite and >= 0");
  }
  if (sample_spacing_s > 0.0 && horizon_s / sample_spacing_s > 1e6) {
    return fail("horizon_s / sample_spacing_s must be <= 1e6 samples");
  }
  if (max_steps <= 0) return fail("max_steps must be > 0");
  if (box && !(box->p_min_ft < box->p_max_ft && box->q_min_ft < box->q_max_ft)) {
    return fail("box must have min < max on both axes");
  }
  if (singular_arc) {
    if (!std::isfinite(singular_arc->enter_time_s) || singular_arc->enter_time_s > 0.0) {
      return fail("singular_arc.enter_time_s must be finite and <= 0");
    }
    if (!std::isfinite(singular_arc->dwell_s) || singular_arc->dwell_s < 0.0) {
      return fail("singular_arc.dwell_s must be finite and >= 0");
    }
    if (singular_arc->exit_sign != 1 && singular_arc->exit_sign != -1) {
      return fail("singular_arc.exit_sign must be +1 or -1");
    }
  }
  return true;
}

struct BackwardIntegrator::Impl : detail::BackwardModelCommon {
  detail::CvodeSession session{kDim, kNumRoots, &Impl::Rhs, &Impl::Roots, this};

  // The arc the right-hand side reads (set between segments only).
  const CvGame* game = nullptr;
  PursuerArc pursuer_arc = PursuerArc::kPositive;
  double evader_sign = 1.0;

  double PursuerControl() const {
    switch (pursuer_arc) {
      case PursuerArc::kPositive: return game->pursuer_u_max;
      case PursuerArc::kNegative: return -game->pursuer_u_max;
      case PursuerArc::kSingular: return 0.0;
    }
    return 0.0;
  }
  double EvaderControl() const { return evader_sign * game->evader_u_max; }

  static int Rhs(realtype /*t*/, N_Vector yv, N_Vector ydot, void* user) {
    const Impl* self = static_cast<const Impl*>(user);
    const CvGame& g = *self->game;
    const realtype* s = N_VGetArrayPointer(yv);
    realtype* d = N_VGetArrayPointer(ydot);
    const double vp = g.pursuer_speed_ft_s, ve = g.evader_speed_ft_s;
    const double c3 = std::cos(s[2]), s3 = std::sin(s[2]), c4 = std::cos(s[3]), s4 = std::sin(s[3]);
    d[0] = vp * c3 - ve * c4;                       // (5-1)
    d[1] = vp * s3 - ve * s4;
    d[2] = g.gravity_ft_s2 * self->PursuerControl() / vp;
    d[3] = g.gravity_ft_s2 * self->EvaderControl() / ve;
    const double l1 = self->lambda1, l2 = self->lambda2;
    d[4] = vp * (l1 * s3 - l2 * c3);                // (5-2)
    d[5] = ve * (-l1 * s4 + l2 * c4);
    return 0;
  }

  static int Roots(realtype /*t*/, N_Vector yv, realtype* gout, void* user) {
    const Impl* self = static_cast<const Impl*>(user);
    const realtype* s = N_VGetArrayPointer(yv);
    const bool bang = self->pursuer_arc != PursuerArc::kSingular;
    const EBodyPosition pq = ToEBody(self->game->target.model, s[0], s[1], s[3]);
    gout[0] = bang && self->pursuer_switching && self->pursuer_root_armed ? s[4] : 1.0;
    gout[1] = s[5];
    gout[2] = pq.q_ft;
    gout[3] = bang ? self->Lambda3Rate(s[2]) : 1.0;
    self->BoxRoots(pq, gout + 4);
    return 0;
  }

  TrajectoryPoint MakePoint(double t, const realtype* s) const {
    TrajectoryPoint pt;
    pt.t_s = t;
    for (int i = 0; i < 4; ++i) pt.x[i] = s[i];
    pt.lambda = Costate(lambda1, lambda2, s[4], s[5]);
    const EBodyPosition pq = ToEBody(game->target.model, s[0], s[1], s[3]);
    pt.p_ft = pq.p_ft;
    pt.q_ft = pq.q_ft;
    pt.relative_heading_rad = RelativeHeading(pt.x);
    pt.u_p = PursuerControl();
    pt.u_e = EvaderControl();
    pt.hamiltonian = CvHamiltonian(*game, pt.x, pt.lambda, pt.u_p, pt.u_e);
    return pt;
  }
  void Record(const TrajectoryPoint& pt, Trajectory* traj) const {
    traj->max_abs_hamiltonian = std::max(traj->max_abs_hamiltonian, std::abs(pt.hamiltonian));
    traj->max_abs_rotation_invariant =
        std::max(traj->max_abs_rotation_invariant, std::abs(CvRotationInvariant(pt.x, pt.lambda)));
  }
  // Project onto the arc manifold λ3 = 0 (5-8); the tangency search left ~1e-12.
  void EnterSingularArc(realtype* s) {
    s[4] = 0.0;
    pursuer_arc = PursuerArc::kSingular;
  }
  void ExitSingularArc(realtype* s, int exit_sign) {
    s[4] = 0.0;
    pursuer_arc = exit_sign > 0 ? PursuerArc::kPositive : PursuerArc::kNegative;
  }
};

BackwardIntegrator::BackwardIntegrator() : impl_(std::make_unique<Impl>()) {}
BackwardIntegrator::~BackwardIntegrator() = default;

Trajectory BackwardIntegrator::Integrate(const CvGame& game, const State& x_tf,
                                         const Costate& lambda_tf, const Controls& controls_tf,
                                         const BackwardOptions& options, const RunContext& run) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!game.IsValid(&error)) throw std::invalid_argument(error);
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(x_tf[i]) || !std::isfinite(lambda_tf[i])) {
      throw std::invalid_argument("x(t_f) and lambda(t_f) must be finite");
    }
  }
  Impl& m = *impl_;
  detail::CvodeSession& cv = m.session;
  m.game = &game;
  cv.Begin(run);
  m.pursuer_arc = controls_tf.pursuer < 0.0 ? PursuerArc::kNegative : PursuerArc::kPositive;
  m.evader_sign = controls_tf.evader < 0.0 ? -1.0 : 1.0;

  realtype* s = cv.state();
  realtype* tol = cv.abstol();
  for (int i = 0; i < 4; ++i) s[i] = x_tf[i];
  s[4] = lambda_tf[2];
  s[5] = lambda_tf[3];
  m.Configure(options, lambda_tf[0], lambda_tf[1], tol);
  for (int i = 4; i < kDim; ++i) tol[i] = options.atol_costate;

  Trajectory traj;
  detail::BackwardRun<Trajectory, Impl> out(cv, m, options, run, traj);
  out.Start();
  out.Loop(
      [&](double t, const int* found) {
        bool reinit = false;
        if (found[3] != 0) {
          const TrajectoryPoint pt = out.MakePoint(t);
          reinit = out.Lambda3Extremum(pt, m.Lambda3Curvature(game.gravity_ft_s2, pt.u_p, s[2]));
        }
        if (found[0] != 0) {
          out.AddEvent(EventKind::kPursuerSwitch, out.MakePoint(t));
          m.pursuer_arc = m.pursuer_arc == PursuerArc::kPositive ? PursuerArc::kNegative : PursuerArc::kPositive;
          reinit = true;
        }
        if (found[1] != 0) {
          out.AddEvent(EventKind::kEvaderSwitch, out.MakePoint(t));
          m.evader_sign = -m.evader_sign;
          reinit = true;
        }
        if (found[2] != 0) out.QCrossing(t);
        out.LeftBox(t, found + 4);
        return reinit;
      },
      "the switching chatters");
  return traj;
}

Trajectory IntegrateBackward(const CvGame& game, const State& x_tf, const Costate& lambda_tf,
                             const BackwardOptions& options, const RunContext& run) {
  BackwardIntegrator integrator;
  return integrator.Integrate(game, x_tf, lambda_tf, TerminalControls(game, x_tf, lambda_tf),
                              options, run);
}

}  // namespace pkbarrier
