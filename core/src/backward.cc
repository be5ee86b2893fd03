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
// A guard against chattering switches: no optimal trajectory here has this many events.
constexpr std::size_t kMaxEvents = 20000;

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

const char* EventKindToString(EventKind kind) {
  switch (kind) {
    case EventKind::kPursuerSwitch: return "pursuer_switch";
    case EventKind::kEvaderSwitch: return "evader_switch";
    case EventKind::kQCrossing: return "q_crossing";
    case EventKind::kLambda3Maximum: return "lambda3_maximum";
    case EventKind::kLambda3Minimum: return "lambda3_minimum";
    case EventKind::kSingularArcEnter: return "singular_arc_enter";
    case EventKind::kSingularArcExit: return "singular_arc_exit";
  }
  return "unknown";
}

const char* TerminationToString(Termination t) {
  switch (t) {
    case Termination::kHorizon: return "horizon";
    case Termination::kQCrossing: return "q_crossing";
    case Termination::kLambda3Maximum: return "lambda3_maximum";
    case Termination::kLeftBox: return "left_box";
    case Termination::kSolverFailure: return "solver_failure";
    case Termination::kCancelled: return "cancelled";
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

const TrajectoryEvent* Trajectory::QCrossing(int k) const {
  for (const TrajectoryEvent& e : events) {
    if (e.kind == EventKind::kQCrossing && e.crossing_index == k) return &e;
  }
  return nullptr;
}

struct BackwardIntegrator::Impl {
  detail::CvodeSession session{kDim, kNumRoots, &Impl::Rhs, &Impl::Roots, this};

  // The arc the right-hand side reads (set between segments only).
  const CvGame* game = nullptr;
  double lambda1 = 0.0, lambda2 = 0.0;
  PursuerArc pursuer_arc = PursuerArc::kPositive;
  double evader_sign = 1.0;
  bool pursuer_switching = true;
  // Whether the λ3 root may switch P's arc now. Disarmed before a planned singular arc
  // (the tangency search established λ3 < 0 up to the tangency; the graze itself is
  // not a switch) and after leaving one until λ3's next extremum: λ3 leaves zero like
  // −|(λ1, λ2)| g u_p τ²/2 (consistent with u_p, SPEC §4) and is monotone until λ̇3 = 0,
  // so it cannot cross zero before then; arming earlier would switch on round-off.
  bool pursuer_root_armed = true;
  PqBox box;
  bool has_box = false;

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
    gout[3] = bang ? self->lambda1 * std::sin(s[2]) - self->lambda2 * std::cos(s[2]) : 1.0;
    gout[4] = self->has_box ? pq.p_ft - self->box.p_min_ft : 1.0;
    gout[5] = self->has_box ? self->box.p_max_ft - pq.p_ft : 1.0;
    gout[6] = self->has_box ? pq.q_ft - self->box.q_min_ft : 1.0;
    gout[7] = self->has_box ? self->box.q_max_ft - pq.q_ft : 1.0;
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
  m.pursuer_switching = options.pursuer_switching;
  m.has_box = options.box.has_value();
  if (m.has_box) m.box = *options.box;
  m.pursuer_arc = controls_tf.pursuer < 0.0 ? PursuerArc::kNegative : PursuerArc::kPositive;
  m.evader_sign = controls_tf.evader < 0.0 ? -1.0 : 1.0;

  realtype* s = cv.state();
  realtype* tol = cv.abstol();
  for (int i = 0; i < 4; ++i) s[i] = x_tf[i];
  m.lambda1 = lambda_tf[0];
  m.lambda2 = lambda_tf[1];
  s[4] = lambda_tf[2];
  s[5] = lambda_tf[3];
  tol[0] = tol[1] = options.atol_position_ft;
  tol[2] = tol[3] = options.atol_heading_rad;
  for (int i = 4; i < kDim; ++i) tol[i] = options.atol_costate;

  Trajectory traj;
  auto record = [&](const TrajectoryPoint& pt) {
    traj.max_abs_hamiltonian = std::max(traj.max_abs_hamiltonian, std::abs(pt.hamiltonian));
    traj.max_abs_rotation_invariant =
        std::max(traj.max_abs_rotation_invariant, std::abs(CvRotationInvariant(pt.x, pt.lambda)));
  };
  auto add_sample = [&](const TrajectoryPoint& pt) {
    record(pt);
    traj.samples.push_back(pt);
  };
  auto add_event = [&](EventKind kind, const TrajectoryPoint& pt, int index = 0) {
    record(pt);
    traj.events.push_back({kind, pt, index});
  };

  const double t_end = -options.horizon_s;
  detail::SingularArcSchedule plan(options.singular_arc, t_end);
  m.pursuer_root_armed = !plan.planned();
  auto restart = [&](double t0) { cv.Restart(t0, plan.NextStop()); };

  cv.SetTolerances(options.rtol);
  restart(0.0);

  double t = 0.0;
  const double spacing = options.sample_spacing_s;
  if (spacing > 0.0) traj.samples.reserve(static_cast<std::size_t>(options.horizon_s / spacing) + 2);
  add_sample(m.MakePoint(t, s));
  double next_sample = spacing > 0.0 ? -spacing : t_end - 1.0;
  int q_crossings = 0;
  int lambda3_maxima = 0;
  std::array<int, kNumRoots> roots_found{};
  bool done = false;

  auto enter_singular = [&](double t_now) {
    // Project onto the arc manifold λ3 = 0 (5-8); the tangency search left ~1e-12.
    s[4] = 0.0;
    m.pursuer_arc = PursuerArc::kSingular;
    add_event(EventKind::kSingularArcEnter, m.MakePoint(t_now, s));
  };
  auto exit_singular = [&](double t_now) {
    s[4] = 0.0;
    m.pursuer_arc = options.singular_arc->exit_sign > 0 ? PursuerArc::kPositive : PursuerArc::kNegative;
    m.pursuer_root_armed = false;
    add_event(EventKind::kSingularArcExit, m.MakePoint(t_now, s));
  };
  // The transitions due at t: a planned singular arc entered and/or left.
  auto advance_plan = [&](double t_now) { return plan.AdvanceAndApply(t_now, enter_singular, exit_singular, restart); };
  advance_plan(0.0);

  while (!done) {
    if (run.Cancelled()) {
      traj.status = Status::kCancelled;
      traj.termination = Termination::kCancelled;
      traj.message = "cancelled";
      break;
    }
    if (traj.steps >= options.max_steps) {
      traj.status = Status::kSolverFailure;
      traj.termination = Termination::kSolverFailure;
      traj.message = "step limit max_steps = " + std::to_string(options.max_steps) +
                     " reached at t = " + std::to_string(t) + " s";
      break;
    }
    realtype t_ret = t;
    const int flag = CVode(cv.cvode(), t_end, cv.y(), &t_ret, CV_ONE_STEP);
    ++traj.steps;
    if (flag < 0) {
      traj.status = Status::kSolverFailure;
      traj.termination = Termination::kSolverFailure;
      traj.message = std::string("CVODE failed at t = ") + std::to_string(t) + " s: " +
                     CVodeGetReturnFlagName(flag) + (cv.last_error().empty() ? "" : " — " + cv.last_error());
      break;
    }
    // Dense samples inside the step just taken, on the arc that produced it.
    while (next_sample >= t_ret) {
      CVodeGetDky(cv.cvode(), next_sample, 0, cv.y_dense());
      add_sample(m.MakePoint(next_sample, N_VGetArrayPointer(cv.y_dense())));
      next_sample -= spacing;
    }
    t = t_ret;
    if (flag == CV_ROOT_RETURN) {
      CVodeGetRootInfo(cv.cvode(), roots_found.data());
      bool reinit = false;
      if (traj.events.size() > kMaxEvents) {
        traj.status = Status::kSolverFailure;
        traj.termination = Termination::kSolverFailure;
        traj.message = "more than " + std::to_string(kMaxEvents) + " events: the switching chatters";
        break;
      }
      if (roots_found[3] != 0) {
        const TrajectoryPoint pt = m.MakePoint(t, s);
        // d²λ3/dτ² in backward time τ = −t is g u_p (λ1 cos x3 + λ2 sin x3): < 0 at a maximum.
        const double curvature =
            game.gravity_ft_s2 * pt.u_p * (m.lambda1 * std::cos(s[2]) + m.lambda2 * std::sin(s[2]));
        if (curvature < 0.0) {
          ++lambda3_maxima;
          add_event(EventKind::kLambda3Maximum, pt, lambda3_maxima);
          if (options.stop_at_lambda3_maximum > 0 && lambda3_maxima >= options.stop_at_lambda3_maximum) {
            traj.termination = Termination::kLambda3Maximum;
            done = true;
          }
        } else {
          add_event(EventKind::kLambda3Minimum, pt);
        }
        if (!m.pursuer_root_armed && plan.after_arc()) {
          m.pursuer_root_armed = true;
          reinit = true;
        }
      }
      if (roots_found[0] != 0) {
        add_event(EventKind::kPursuerSwitch, m.MakePoint(t, s));
        m.pursuer_arc = m.pursuer_arc == PursuerArc::kPositive ? PursuerArc::kNegative : PursuerArc::kPositive;
        reinit = true;
      }
      if (roots_found[1] != 0) {
        add_event(EventKind::kEvaderSwitch, m.MakePoint(t, s));
        m.evader_sign = -m.evader_sign;
        reinit = true;
      }
      if (roots_found[2] != 0) {
        ++q_crossings;
        add_event(EventKind::kQCrossing, m.MakePoint(t, s), q_crossings);
        if (options.stop_at_q_crossing > 0 && q_crossings >= options.stop_at_q_crossing) {
          traj.termination = Termination::kQCrossing;
          done = true;
        }
      }
      for (int i = 4; i < kNumRoots && !done; ++i) {
        if (roots_found[i] != 0) {
          // The box is the analysis domain: outside it the result has no answer.
          static const char* const kSides[] = {"p_min_ft", "p_max_ft", "q_min_ft", "q_max_ft"};
          const TrajectoryPoint pt = m.MakePoint(t, s);
          traj.status = Status::kOutOfDomain;
          traj.termination = Termination::kLeftBox;
          traj.message = std::string("the trajectory left the (p, q) domain box through ") + kSides[i - 4] +
                         " at t = " + std::to_string(t) + " s (p = " + std::to_string(pt.p_ft) +
                         " ft, q = " + std::to_string(pt.q_ft) + " ft)";
          done = true;
        }
      }
      if (reinit && !done) restart(t);
    } else if (flag == CV_TSTOP_RETURN) {
      if (!advance_plan(t)) {
        traj.termination = Termination::kHorizon;
        done = true;
      }
    }
    if (t <= t_end) {
      traj.termination = done ? traj.termination : Termination::kHorizon;
      done = true;
    }
    if (!done && options.horizon_s > 0.0) run.Progress(std::min(1.0, -t / options.horizon_s));
  }
  if (traj.samples.back().t_s != t) add_sample(m.MakePoint(t, s));
  return traj;
}

Trajectory IntegrateBackward(const CvGame& game, const State& x_tf, const Costate& lambda_tf,
                             const BackwardOptions& options, const RunContext& run) {
  BackwardIntegrator integrator;
  return integrator.Integrate(game, x_tf, lambda_tf, TerminalControls(game, x_tf, lambda_tf),
                              options, run);
}

}  // namespace pkbarrier
