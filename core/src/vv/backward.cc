#include "pkbarrier/vv/backward.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "pkbarrier/endpoints.h"

#include "cvode_session.h"

namespace pkbarrier {
namespace {

// CVODE's state: x1..x6, λ3..λ6 (λ1, λ2 constant: parameters of the right-hand side).
constexpr int kDim = 10;
// Root functions.
enum Root {
  kPursuerUpper,   // P's upper-bound margin
  kPursuerLower,   // P's lower-bound margin
  kEvaderUpper,
  kEvaderLower,
  kQ,              // q = 0
  kLambda3Rate,    // λ̇3 / x5 (λ3 extremum)
  kBoxPMin, kBoxPMax, kBoxQMin, kBoxQMax,
  kPursuerSlow, kPursuerFast, kEvaderSlow, kEvaderFast,
  kPursuerCorner, kEvaderCorner,
  kNumRoots
};

}  // namespace

bool VvBackwardOptions::IsValid(std::string* error) const {
  if (!common.IsValid(error)) return false;
  if (!std::isfinite(atol_speed_ft_s) || atol_speed_ft_s <= 0.0) {
    if (error) *error = "atol_speed_ft_s must be finite and > 0";
    return false;
  }
  if (!std::isfinite(min_speed_ft_s) || min_speed_ft_s < 0.0) {
    if (error) *error = "min_speed_ft_s must be finite and >= 0";
    return false;
  }
  return true;
}

Controls VvTerminalControls(const VvGame& game, const VvState& x, const VvCostate& lambda) {
  CvGame cv = TerminalCvGame(game);
  cv.pursuer_speed_ft_s = x[4];
  cv.evader_speed_ft_s = x[5];
  cv.pursuer_u_max = game.pursuer.MaxTurnControl(x[4]);
  cv.evader_u_max = game.evader.MaxTurnControl(x[5]);
  return TerminalControls(cv, x.head<4>(), lambda.head<4>());
}

struct VvBackwardIntegrator::Impl : detail::BackwardModelCommon {
  detail::CvodeSession session{kDim, kNumRoots, &Impl::Rhs, &Impl::Roots, this};

  // What the right-hand side and the root functions read (set between segments only).
  const VvGame* game = nullptr;
  VvControlArc pursuer_arc = VvControlArc::kUpper;
  VvControlArc evader_arc = VvControlArc::kUpper;
  double pursuer_min_speed = 0.0, pursuer_max_speed = 0.0;
  double evader_min_speed = 0.0, evader_max_speed = 0.0;
  double pursuer_corner = 0.0, evader_corner = 0.0;
  bool has_pursuer_corner = false, has_evader_corner = false;

  VvState X(const realtype* s) const {
    VvState x;
    for (int i = 0; i < 6; ++i) x[i] = s[i];
    return x;
  }
  VvCostate L(const realtype* s) const {
    VvCostate l;
    l << lambda1, lambda2, s[6], s[7], s[8], s[9];
    return l;
  }
  VvControls ControlsAt(const VvState& x, const VvCostate& l) const {
    VvControls u;
    u.pursuer_arc = pursuer_arc;
    u.evader_arc = evader_arc;
    u.pursuer = VvArcControl(*game, x, l, true, pursuer_arc);
    u.evader = VvArcControl(*game, x, l, false, evader_arc);
    return u;
  }

  static int Rhs(realtype /*t*/, N_Vector yv, N_Vector ydot, void* user) {
    const Impl* self = static_cast<const Impl*>(user);
    const realtype* s = N_VGetArrayPointer(yv);
    realtype* d = N_VGetArrayPointer(ydot);
    const VvState x = self->X(s);
    const VvCostate l = self->L(s);
    const VvControls u = self->ControlsAt(x, l);
    const VvHeadingTrig trig(x);                                               // once per call
    const VvState f = VvDynamics(*self->game, x, u.pursuer, u.evader, trig);  // (6-1)
    const VvCostate r = VvCostateRate(*self->game, x, l, u, trig);            // −∂H*/∂x
    for (int i = 0; i < 6; ++i) d[i] = f[i];
    for (int i = 0; i < 4; ++i) d[6 + i] = r[2 + i];
    return 0;
  }

  static int Roots(realtype /*t*/, N_Vector yv, realtype* gout, void* user) {
    const Impl* self = static_cast<const Impl*>(user);
    const realtype* s = N_VGetArrayPointer(yv);
    const VvState x = self->X(s);
    const VvCostate l = self->L(s);
    const VvSwitchingMargins m = VvMargins(*self->game, x, l);
    const bool singular = self->pursuer_arc == VvControlArc::kSingular;
    const bool p_active = !singular && self->pursuer_switching && self->pursuer_root_armed;
    gout[kPursuerUpper] = p_active ? m.pursuer_upper : 1.0;
    gout[kPursuerLower] = p_active ? m.pursuer_lower : 1.0;
    gout[kEvaderUpper] = m.evader_upper;
    gout[kEvaderLower] = m.evader_lower;
    const EBodyPosition pq = ToEBody(self->game->target.model, s[0], s[1], s[3]);
    gout[kQ] = pq.q_ft;
    gout[kLambda3Rate] = singular ? 1.0 : self->Lambda3Rate(s[2]);
    self->BoxRoots(pq, gout + kBoxPMin);
    gout[kPursuerSlow] = s[4] - self->pursuer_min_speed;
    gout[kPursuerFast] = self->pursuer_max_speed - s[4];
    gout[kEvaderSlow] = s[5] - self->evader_min_speed;
    gout[kEvaderFast] = self->evader_max_speed - s[5];
    gout[kPursuerCorner] = self->has_pursuer_corner ? s[4] - self->pursuer_corner : 1.0;
    gout[kEvaderCorner] = self->has_evader_corner ? s[5] - self->evader_corner : 1.0;
    return 0;
  }

  VvTrajectoryPoint MakePoint(double t, const realtype* s) const {
    VvTrajectoryPoint pt;
    pt.t_s = t;
    pt.x = X(s);
    pt.lambda = L(s);
    const EBodyPosition pq = ToEBody(game->target.model, s[0], s[1], s[3]);
    pt.p_ft = pq.p_ft;
    pt.q_ft = pq.q_ft;
    pt.relative_heading_rad = RelativeHeading(pt.x.head<4>());
    pt.controls = ControlsAt(pt.x, pt.lambda);
    pt.hamiltonian = VvHamiltonian(*game, pt.x, pt.lambda, pt.controls.pursuer, pt.controls.evader);
    pt.pursuer_mach = MachNumber(game->pursuer.aircraft(), s[4]);
    pt.evader_mach = MachNumber(game->evader.aircraft(), s[5]);
    return pt;
  }
  void Record(const VvTrajectoryPoint& pt, VvTrajectory* traj) const {
    traj->max_abs_hamiltonian = std::max(traj->max_abs_hamiltonian, std::abs(pt.hamiltonian));
    traj->max_abs_rotation_invariant =
        std::max(traj->max_abs_rotation_invariant, std::abs(VvRotationInvariant(pt.x, pt.lambda)));
    traj->min_pursuer_speed_ft_s = std::min(traj->min_pursuer_speed_ft_s, pt.x[4]);
    traj->max_pursuer_speed_ft_s = std::max(traj->max_pursuer_speed_ft_s, pt.x[4]);
    traj->min_evader_speed_ft_s = std::min(traj->min_evader_speed_ft_s, pt.x[5]);
    traj->max_evader_speed_ft_s = std::max(traj->max_evader_speed_ft_s, pt.x[5]);
    const Controls hu = VvHamiltonianControlGradient(*game, pt.x, pt.lambda, pt.controls.pursuer, pt.controls.evader);
    const double g = game->gravity_ft_s2;
    if (pt.controls.pursuer_arc == VvControlArc::kInterior && pt.lambda[2] != 0.0) {
      traj->max_interior_control_residual = std::max(
          traj->max_interior_control_residual, std::abs(hu.pursuer) / (std::abs(pt.lambda[2]) * g / pt.x[4]));
    }
    if (pt.controls.evader_arc == VvControlArc::kInterior && pt.lambda[3] != 0.0) {
      traj->max_interior_control_residual = std::max(
          traj->max_interior_control_residual, std::abs(hu.evader) / (std::abs(pt.lambda[3]) * g / pt.x[5]));
    }
  }
  void EnterSingularArc(realtype* s) {
    s[6] = 0.0;  // project onto λ3 = 0 (5-8)
    pursuer_arc = VvControlArc::kSingular;
  }
  void ExitSingularArc(realtype* s, int exit_sign) {
    s[6] = 0.0;
    pursuer_arc = exit_sign > 0 ? VvControlArc::kUpper : VvControlArc::kLower;
  }

  // The arc after one of a player's margins crossed zero (`upper_fired`, `lower_fired`):
  // leaving a bound goes to the interior where the player's H is strictly concave
  // (convex for P) in u, else to the other bound; the interior goes to the bound reached.
  static VvControlArc NextArc(VvControlArc arc, bool upper_fired, bool lower_fired, bool interior_capable) {
    switch (arc) {
      case VvControlArc::kUpper:
        if (!upper_fired) return arc;
        return lower_fired || !interior_capable ? VvControlArc::kLower : VvControlArc::kInterior;
      case VvControlArc::kLower:
        if (!lower_fired) return arc;
        return upper_fired || !interior_capable ? VvControlArc::kUpper : VvControlArc::kInterior;
      case VvControlArc::kInterior:
        if (upper_fired) return VvControlArc::kUpper;
        if (lower_fired) return VvControlArc::kLower;
        return arc;
      case VvControlArc::kSingular: return arc;
    }
    return arc;
  }
};

VvBackwardIntegrator::VvBackwardIntegrator() : impl_(std::make_unique<Impl>()) {}
VvBackwardIntegrator::~VvBackwardIntegrator() = default;

VvTrajectory VvBackwardIntegrator::Integrate(const VvGame& game, const VvState& x_tf,
                                             const VvCostate& lambda_tf, const Controls& controls_tf,
                                             const VvBackwardOptions& options, const RunContext& run) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  if (!game.IsValid(&error)) throw std::invalid_argument(error);
  if (!x_tf.allFinite() || !lambda_tf.allFinite()) {
    throw std::invalid_argument("x(t_f) and lambda(t_f) must be finite");
  }
  const BackwardOptions& common = options.common;
  const bool pursuer_linear = !game.pursuer.DragConvexInControl();
  if (!pursuer_linear && (common.singular_arc || !common.pursuer_switching)) {
    throw std::invalid_argument(
        "singular_arc and pursuer_switching = false need a pursuer whose H is linear in u_p "
        "(no lift-dependent drag, k1 = k2 = 0): with drag, H is strictly convex in u_p where the "
        "control is interior, so the control is unique and there is no singular arc");
  }
  Impl& m = *impl_;
  detail::CvodeSession& cv = m.session;
  m.game = &game;
  cv.Begin(run);
  m.pursuer_arc = controls_tf.pursuer < 0.0 ? VvControlArc::kLower : VvControlArc::kUpper;
  m.evader_arc = controls_tf.evader < 0.0 ? VvControlArc::kLower : VvControlArc::kUpper;
  auto min_speed = [&](const VvPlayer& p) {
    return options.min_speed_ft_s > 0.0 ? options.min_speed_ft_s : p.aircraft().MinSpeed();
  };
  m.pursuer_min_speed = min_speed(game.pursuer);
  m.evader_min_speed = min_speed(game.evader);
  m.pursuer_max_speed = game.pursuer.aircraft().MaxSpeed();
  m.evader_max_speed = game.evader.aircraft().MaxSpeed();
  m.has_pursuer_corner = game.pursuer.CornerSpeed().has_value();
  m.has_evader_corner = game.evader.CornerSpeed().has_value();
  m.pursuer_corner = game.pursuer.CornerSpeed().value_or(0.0);
  m.evader_corner = game.evader.CornerSpeed().value_or(0.0);

  realtype* s = cv.state();
  realtype* tol = cv.abstol();
  for (int i = 0; i < 6; ++i) s[i] = x_tf[i];
  for (int i = 0; i < 4; ++i) s[6 + i] = lambda_tf[2 + i];
  m.Configure(common, lambda_tf[0], lambda_tf[1], tol);
  tol[4] = tol[5] = options.atol_speed_ft_s;
  for (int i = 6; i < kDim; ++i) tol[i] = common.atol_costate;

  VvTrajectory traj;
  traj.min_pursuer_speed_ft_s = traj.max_pursuer_speed_ft_s = x_tf[4];
  traj.min_evader_speed_ft_s = traj.max_evader_speed_ft_s = x_tf[5];
  detail::BackwardRun<VvTrajectory, Impl> out(cv, m, common, run, traj);
  out.Start();
  // A speed outside the model's validity already at t_f.
  if (!(s[4] > m.pursuer_min_speed && s[4] <= m.pursuer_max_speed && s[5] > m.evader_min_speed &&
        s[5] <= m.evader_max_speed)) {
    std::ostringstream os;
    os << "x5(t_f) = " << s[4] << " ft/s or x6(t_f) = " << s[5]
       << " ft/s is outside the model's speed range (min speed, Mach max_mach]";
    out.Fail(Termination::kSpeedOutOfRange, Status::kOutOfDomain, os.str());
    return traj;
  }

  out.Loop(
      [&](double t, const int* found) {
        bool reinit = false;
        const VvCostate l_now = m.L(s);
        if (found[kLambda3Rate] != 0) {
          const VvTrajectoryPoint pt = out.MakePoint(t);
          reinit = out.Lambda3Extremum(pt, m.Lambda3Curvature(game.gravity_ft_s2, pt.controls.pursuer, s[2]));
        }
        // Arc changes. The interior is reachable only where the player's H is strictly
        // concave (P: convex) in its control: κ = s λ_V > 0 with convex drag.
        struct PlayerArc {
          VvControlArc* arc;
          int upper, lower;
          bool capable;
          EventKind switch_kind, leave_kind, reach_kind;
        } players[] = {
            {&m.pursuer_arc, kPursuerUpper, kPursuerLower,
             -l_now[4] > 0.0 && game.pursuer.DragConvexInControl(), EventKind::kPursuerSwitch,
             EventKind::kPursuerLeavesBound, EventKind::kPursuerReachesBound},
            {&m.evader_arc, kEvaderUpper, kEvaderLower, l_now[5] > 0.0 && game.evader.DragConvexInControl(),
             EventKind::kEvaderSwitch, EventKind::kEvaderLeavesBound, EventKind::kEvaderReachesBound},
        };
        for (PlayerArc& p : players) {
          const VvControlArc before = *p.arc;
          const VvControlArc after = Impl::NextArc(before, found[p.upper] != 0, found[p.lower] != 0, p.capable);
          if (after == before) continue;
          *p.arc = after;
          const EventKind kind = before == VvControlArc::kInterior ? p.reach_kind
                                   : after == VvControlArc::kInterior ? p.leave_kind
                                                                      : p.switch_kind;
          out.AddEvent(kind, out.MakePoint(t));
          reinit = true;
        }
        if (found[kQ] != 0) out.QCrossing(t);
        if (found[kPursuerCorner] != 0) {
          out.AddEvent(EventKind::kPursuerCornerSpeed, out.MakePoint(t));
          reinit = true;  // u_max(V) and its slope jump: restart the multistep history
        }
        if (found[kEvaderCorner] != 0) {
          out.AddEvent(EventKind::kEvaderCornerSpeed, out.MakePoint(t));
          reinit = true;
        }
        out.LeftBox(t, found + kBoxPMin);
        for (int i = kPursuerSlow; i <= kEvaderFast && !out.done(); ++i) {
          if (found[i] == 0) continue;
          // On the root the speed equals the limit to CVODE's root tolerance: report it.
          const double limit[] = {m.pursuer_min_speed, m.pursuer_max_speed, m.evader_min_speed, m.evader_max_speed};
          static const char* const kWhat[] = {
              "the pursuer's speed x5 fell to the minimum speed", "the pursuer's speed x5 reached Mach max_mach",
              "the evader's speed x6 fell to the minimum speed", "the evader's speed x6 reached Mach max_mach"};
          std::ostringstream os;
          os << kWhat[i - kPursuerSlow] << " (" << limit[i - kPursuerSlow] << " ft/s) at t = " << t
             << " s: the model is valid only within (min speed, Mach max_mach]";
          out.Fail(Termination::kSpeedOutOfRange, Status::kOutOfDomain, os.str());
        }
        return reinit;
      },
      "the arcs chatter");
  return traj;
}

VvTrajectory IntegrateVvBackward(const VvGame& game, const VvState& x_tf, const VvCostate& lambda_tf,
                                 const VvBackwardOptions& options, const RunContext& run) {
  VvBackwardIntegrator integrator;
  return integrator.Integrate(game, x_tf, lambda_tf, VvTerminalControls(game, x_tf, lambda_tf), options, run);
}

}  // namespace pkbarrier
