#include "pkbarrier/vv/game.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace pkbarrier {
namespace {

// d n_lift / dV at the aircraft's altitude (A-6, h in thousands of ft), 1/(ft/s).
double LiftSlope(const AircraftModel& a) {
  const AircraftParameters& p = a.parameters();
  return p.lift_slope_per_ft_s - p.lift_slope_altitude_per_kft * a.altitude_ft() / 1000.0;
}

// One player's view of the state: its speed, heading costate, speed costate and the
// sign s (−1: P minimises, +1: E maximises).
struct PlayerView {
  const VvPlayer* player;
  double v, lambda_heading, lambda_speed, s;
};
PlayerView Pursuer(const VvGame& g, const VvState& x, const VvCostate& l) {
  return {&g.pursuer, x[4], l[2], l[4], -1.0};
}
PlayerView Evader(const VvGame& g, const VvState& x, const VvCostate& l) {
  return {&g.evader, x[5], l[3], l[5], +1.0};
}

// ∂H/∂u for one player: λ_ψ g/V − λ_V (g/W) D_u(V, u).
double ControlGradient(const PlayerView& p, double g, double u) {
  return p.lambda_heading * g / p.v -
         p.lambda_speed * g / p.player->WeightLb() * p.player->DragControlDerivative(p.v, u);
}

void MarginsAt(const VvPlayerAtSpeed& at, double s, double lambda_heading, double lambda_speed, double* upper,
               double* lower) {
  const VvMarginPair m = VvControlMargins(s, lambda_heading, lambda_speed, at.gravity, at.v, at.player->WeightLb(),
                                          at.drag_control_derivative_at_max);
  *upper = m.upper;
  *lower = m.lower;
}

void Margins(const PlayerView& p, double g, double* upper, double* lower) {
  MarginsAt(VvPlayerAtSpeed(*p.player, g, p.v), p.s, p.lambda_heading, p.lambda_speed, upper, lower);
}

double ArcControl(const PlayerView& p, VvControlArc arc) {
  switch (arc) {
    case VvControlArc::kUpper: return p.player->MaxTurnControl(p.v);
    case VvControlArc::kLower: return -p.player->MaxTurnControl(p.v);
    case VvControlArc::kInterior:
      return p.player->InteriorControl(p.v, p.lambda_heading, p.lambda_speed);
    case VvControlArc::kSingular: return 0.0;
  }
  return 0.0;
}

// The bound's contribution to −∂H*/∂V on a bound arc: −H_u · du/dV with u = ±u_max(V).
double BoundSlopeTerm(const PlayerView& p, double g, VvControlArc arc, double u) {
  if (arc != VvControlArc::kUpper && arc != VvControlArc::kLower) return 0.0;
  const double sigma = arc == VvControlArc::kUpper ? 1.0 : -1.0;
  return -ControlGradient(p, g, u) * sigma * p.player->MaxTurnControlSlope(p.v);
}

}  // namespace

VvPlayer::VvPlayer(const AircraftModel& aircraft, const TurnLimit& turn_limit)
    : aircraft_(aircraft), turn_limit_(turn_limit) {
  // Rejects unphysical limits now rather than in the middle of an integration.
  (void)MaxTurnControlFor(aircraft_, turn_limit_, aircraft_.MaxSpeed());
}

double VvPlayer::MaxTurnControl(double v) const { return MaxTurnControlFor(aircraft_, turn_limit_, v); }

double VvPlayer::MaxTurnControlSlope(double v) const {
  switch (turn_limit_.kind) {
    case TurnLimit::Kind::kAircraftModel: {
      const double n_lift = aircraft_.LiftLimitedLoadFactor(v);
      if (n_lift >= aircraft_.parameters().pilot_load_limit || n_lift <= 1.0) return 0.0;
      // u = sqrt(n² − 1): du/dV = n n'(V) / u.
      return n_lift * LiftSlope(aircraft_) / std::sqrt(n_lift * n_lift - 1.0);
    }
    case TurnLimit::Kind::kLoadFactor: return 0.0;
    case TurnLimit::Kind::kTurnRate: return turn_limit_.value / kGravityFtS2;  // u = ω V / g
  }
  return 0.0;
}

std::optional<double> VvPlayer::CornerSpeed() const {
  if (turn_limit_.kind != TurnLimit::Kind::kAircraftModel) return std::nullopt;
  const double slope = LiftSlope(aircraft_);
  if (!(slope > 0.0)) return std::nullopt;
  const AircraftParameters& p = aircraft_.parameters();
  return p.lift_reference_speed_ft_s + (p.pilot_load_limit - p.lift_n0) / slope;
}

double VvPlayer::DragSpeedDerivative(double v, double u) const {
  const double n2 = u * u + 1.0, v2 = v * v;
  return 2.0 * aircraft_.A3() * v - 2.0 * aircraft_.A4() * n2 / (v2 * v) -
         6.0 * aircraft_.A5() * n2 * n2 / (v2 * v2 * v2 * v);
}

double VvPlayer::DragControlDerivative(double v, double u) const {
  const double v2 = v * v;
  return u * (2.0 * aircraft_.A4() / v2 + 4.0 * aircraft_.A5() * (u * u + 1.0) / (v2 * v2 * v2));
}

double VvPlayer::DragControlSecondDerivative(double v, double u) const {
  const double v2 = v * v;
  return 2.0 * aircraft_.A4() / v2 + 4.0 * aircraft_.A5() * (3.0 * u * u + 1.0) / (v2 * v2 * v2);
}

bool VvPlayer::HasSpeedDynamics() const {
  const AircraftParameters& p = aircraft_.parameters();
  const bool no_thrust = p.thrust_a_lb + p.thrust_b_lb_per_ft * aircraft_.altitude_ft() == 0.0 &&
                         p.thrust_c_lb_per_ft_s == 0.0;
  const bool no_drag = aircraft_.A3() == 0.0 && aircraft_.A4() == 0.0 && aircraft_.A5() == 0.0;
  return !(no_thrust && no_drag);
}

double VvPlayer::InteriorControl(double v, double lambda_heading, double lambda_speed) const {
  return VvInteriorCubic(*this, v).Root(lambda_heading, lambda_speed);
}

VvInteriorCubic::VvInteriorCubic(const VvPlayer& player, double v_ft_s) {
  // H_u = 0 ⇔ λ_ψ g/V = λ_V (g/W) u (2A4/V² + 4A5 (u²+1)/V⁶); times V⁶ W/(g λ_V):
  // a u³ + b u = c with a = 4A5, b = 4A5 + 2A4 V⁴, c = λ_ψ W V⁵ / λ_V (6-4, 6-5 re-derived).
  const double v4 = v_ft_s * v_ft_s * v_ft_s * v_ft_s;
  a = 4.0 * player.aircraft().A5();
  b = a + 2.0 * player.aircraft().A4() * v4;
  p = b / a;
  c_per_ratio = player.WeightLb() * v4 * v_ft_s;
}

double VvInteriorCubic::Root(double lambda_heading, double lambda_speed) const {
  const double c = lambda_heading * c_per_ratio / lambda_speed;
  if (!std::isfinite(c)) return std::copysign(std::numeric_limits<double>::infinity(), c);
  if (a == 0.0) return c / b;
  // u³ + p u = r with p > 0: f(u) = u³ + p u − r is odd in (u, r) and strictly increasing,
  // so solve for |r| and restore the sign. In x = u/√p, ρ = r/p^{3/2} (x³ + x = ρ) the start
  // is the series for small ρ, x ≈ ρ/(1 + ρ²), or the one for large ρ, x ≈ ∛ρ − 1/(3∛ρ),
  // switched at ρ = 0.7: within 2.5 % of the root, so Newton takes one to four steps. A step
  // of relative size δ leaves an error ≲ δ² |u| (f'' = 6u ≤ 2f'/u), so a step under 2⁻²⁶ |u|
  // is the last. Only the large-ρ start calls a transcendental (∛).
  const double r = std::abs(c / a), t = r / p;  // t = √p ρ
  double u = 0.0;
  if (t * t > 0.49 * p) {
    const double y = std::cbrt(r);
    u = y - p / (3.0 * y);
  } else {
    u = r / (p + t * t);
  }
  if (!std::isfinite(u)) return std::copysign(std::numeric_limits<double>::infinity(), c);
  for (int i = 0; i < 64; ++i) {
    const double step = (u * u * u + p * u - r) / (3.0 * u * u + p);
    u -= step;
    if (!(std::abs(step) > 0x1p-26 * u)) break;
  }
  return std::copysign(u, c);
}

bool VvGame::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (pursuer.aircraft().altitude_ft() != evader.aircraft().altitude_ft()) {
    return fail("the players' aircraft must be at the same altitude (the game is planar)");
  }
  const struct {
    const char* field;
    const VvPlayer* player;
    double v;
  } ends[] = {{"pursuer_speed_tf_ft_s", &pursuer, pursuer_speed_tf_ft_s},
              {"evader_speed_tf_ft_s", &evader, evader_speed_tf_ft_s}};
  for (const auto& e : ends) {
    if (!e.player->aircraft().IsSpeedValid(e.v)) {
      std::ostringstream os;
      os << e.field << " = " << e.v << " violates: within the model's speed range ("
         << e.player->aircraft().MinSpeed() << ", " << e.player->aircraft().MaxSpeed() << "] ft/s";
      return fail(os.str());
    }
  }
  if (!std::isfinite(gravity_ft_s2) || gravity_ft_s2 <= 0.0) return fail("gravity_ft_s2 must be finite and > 0");
  return TerminalCvGame(*this).IsValid(error);
}

VvGame ChapterSixGame() {
  const AircraftModel f4e(AircraftParameters{}, 20000.0);
  VvGame game{VvPlayer(f4e), VvPlayer(f4e)};
  game.pursuer_speed_tf_ft_s = 850.0;
  game.evader_speed_tf_ft_s = 780.0;
  game.target.semi_minor_ft = 2000.0;
  return game;
}

CvGame TerminalCvGame(const VvGame& game) {
  CvGame cv;
  cv.pursuer_speed_ft_s = game.pursuer_speed_tf_ft_s;
  cv.evader_speed_ft_s = game.evader_speed_tf_ft_s;
  cv.pursuer_u_max = game.pursuer.MaxTurnControl(game.pursuer_speed_tf_ft_s);
  cv.evader_u_max = game.evader.MaxTurnControl(game.evader_speed_tf_ft_s);
  cv.gravity_ft_s2 = game.gravity_ft_s2;
  cv.target = game.target;
  return cv;
}

VvState ToVvState(const State& x, double vp, double ve) {
  VvState y;
  y << x, vp, ve;
  return y;
}

VvCostate ToVvCostate(const Costate& l) {
  VvCostate y;
  y << l, 0.0, 0.0;  // φ and χ do not depend on the speeds (SPEC §5)
  return y;
}

const char* VvControlArcToString(VvControlArc arc) {
  switch (arc) {
    case VvControlArc::kUpper: return "upper_bound";
    case VvControlArc::kLower: return "lower_bound";
    case VvControlArc::kInterior: return "interior";
    case VvControlArc::kSingular: return "singular";
  }
  return "unknown";
}

VvHeadingTrig::VvHeadingTrig(const VvState& x)
    : c3(std::cos(x[2])), s3(std::sin(x[2])), c4(std::cos(x[3])), s4(std::sin(x[3])) {}

VvState VvDynamics(const VvGame& game, const VvState& x, double u_p, double u_e) {
  return VvDynamics(game, x, u_p, u_e, VvHeadingTrig(x));
}

VvState VvDynamics(const VvGame& game, const VvState& x, double u_p, double u_e, const VvHeadingTrig& t) {
  const double g = game.gravity_ft_s2, vp = x[4], ve = x[5];
  VvState f;
  f[0] = vp * t.c3 - ve * t.c4;  // (6-1)
  f[1] = vp * t.s3 - ve * t.s4;
  f[2] = g * u_p / vp;
  f[3] = g * u_e / ve;
  f[4] = g / game.pursuer.WeightLb() * (game.pursuer.Thrust(vp) - game.pursuer.Drag(vp, u_p));
  f[5] = g / game.evader.WeightLb() * (game.evader.Thrust(ve) - game.evader.Drag(ve, u_e));
  return f;
}

double VvHamiltonian(const VvGame& game, const VvState& x, const VvCostate& l, double u_p, double u_e) {
  return l.dot(VvDynamics(game, x, u_p, u_e));
}

Controls VvHamiltonianControlGradient(const VvGame& game, const VvState& x, const VvCostate& l,
                                      double u_p, double u_e) {
  const double g = game.gravity_ft_s2;
  return {ControlGradient(Pursuer(game, x, l), g, u_p), ControlGradient(Evader(game, x, l), g, u_e)};
}

Controls VvHamiltonianControlCurvature(const VvGame& game, const VvState& x, const VvCostate& l,
                                       double u_p, double u_e) {
  const double g = game.gravity_ft_s2;
  return {-l[4] * g / game.pursuer.WeightLb() * game.pursuer.DragControlSecondDerivative(x[4], u_p),
          -l[5] * g / game.evader.WeightLb() * game.evader.DragControlSecondDerivative(x[5], u_e)};
}

VvCostate VvCostateRateFixedControls(const VvGame& game, const VvState& x, const VvCostate& l,
                                     double u_p, double u_e) {
  return VvCostateRateFixedControls(game, x, l, u_p, u_e, VvHeadingTrig(x));
}

VvCostate VvCostateRateFixedControls(const VvGame& game, const VvState& x, const VvCostate& l, double u_p,
                                     double u_e, const VvHeadingTrig& t) {
  const double g = game.gravity_ft_s2, vp = x[4], ve = x[5];
  const double c3 = t.c3, s3 = t.s3, c4 = t.c4, s4 = t.s4;
  const VvPlayer& p = game.pursuer;
  const VvPlayer& e = game.evader;
  VvCostate r;
  r[0] = 0.0;
  r[1] = 0.0;
  r[2] = vp * (l[0] * s3 - l[1] * c3);
  r[3] = ve * (-l[0] * s4 + l[1] * c4);
  r[4] = -l[0] * c3 - l[1] * s3 + l[2] * g * u_p / (vp * vp) -
         l[4] * g / p.WeightLb() * (p.ThrustSlope() - p.DragSpeedDerivative(vp, u_p));
  r[5] = l[0] * c4 + l[1] * s4 + l[3] * g * u_e / (ve * ve) -
         l[5] * g / e.WeightLb() * (e.ThrustSlope() - e.DragSpeedDerivative(ve, u_e));
  return r;
}

VvCostate VvCostateRate(const VvGame& game, const VvState& x, const VvCostate& l, const VvControls& u) {
  return VvCostateRate(game, x, l, u, VvHeadingTrig(x));
}

VvCostate VvCostateRate(const VvGame& game, const VvState& x, const VvCostate& l, const VvControls& u,
                        const VvHeadingTrig& t) {
  VvCostate r = VvCostateRateFixedControls(game, x, l, u.pursuer, u.evader, t);
  const double g = game.gravity_ft_s2;
  r[4] += BoundSlopeTerm(Pursuer(game, x, l), g, u.pursuer_arc, u.pursuer);
  r[5] += BoundSlopeTerm(Evader(game, x, l), g, u.evader_arc, u.evader);
  return r;
}

VvSwitchingMargins VvMargins(const VvGame& game, const VvState& x, const VvCostate& l) {
  VvSwitchingMargins m;
  Margins(Pursuer(game, x, l), game.gravity_ft_s2, &m.pursuer_upper, &m.pursuer_lower);
  Margins(Evader(game, x, l), game.gravity_ft_s2, &m.evader_upper, &m.evader_lower);
  return m;
}

double VvArcControl(const VvGame& game, const VvState& x, const VvCostate& l, bool pursuer,
                    VvControlArc arc) {
  return ArcControl(pursuer ? Pursuer(game, x, l) : Evader(game, x, l), arc);
}

VvControls VvOptimalControls(const VvGame& game, const VvState& x, const VvCostate& l) {
  const PlayerView p = Pursuer(game, x, l), e = Evader(game, x, l);
  const VvPlayerControl up = VvPlayerOptimalControl(VvPlayerAtSpeed(game.pursuer, game.gravity_ft_s2, p.v), true,
                                                    p.lambda_heading, p.lambda_speed);
  const VvPlayerControl ue = VvPlayerOptimalControl(VvPlayerAtSpeed(game.evader, game.gravity_ft_s2, e.v), false,
                                                    e.lambda_heading, e.lambda_speed);
  VvControls u;
  u.pursuer_arc = up.arc;
  u.evader_arc = ue.arc;
  u.pursuer = up.u;
  u.evader = ue.u;
  return u;
}

VvPlayerAtSpeed::VvPlayerAtSpeed(const VvPlayer& player_in, double gravity_ft_s2, double v_ft_s)
    : player(&player_in),
      v(v_ft_s),
      gravity(gravity_ft_s2),
      u_max(player_in.MaxTurnControl(v_ft_s)),
      drag_control_derivative_at_max(player_in.DragControlDerivative(v_ft_s, u_max)),
      interior(player_in, v_ft_s) {}

VvPlayerControl VvPlayerOptimalControl(const VvPlayerAtSpeed& at, bool minimiser, double lambda_heading,
                                       double lambda_speed) {
  const double s = minimiser ? -1.0 : 1.0;
  double upper = 0.0, lower = 0.0;
  MarginsAt(at, s, lambda_heading, lambda_speed, &upper, &lower);
  const VvMarginPair margins{upper, lower};
  VvPlayerControl c;
  if (VvInteriorChosen(margins, s * lambda_speed > 0.0 && at.player->DragConvexInControl())) {
    c.arc = VvControlArc::kInterior;
  } else {
    c.arc = VvUpperBoundChosen(margins) ? VvControlArc::kUpper : VvControlArc::kLower;
  }
  switch (c.arc) {
    case VvControlArc::kUpper: c.u = at.u_max; break;
    case VvControlArc::kLower: c.u = -at.u_max; break;
    case VvControlArc::kInterior: c.u = at.interior.Root(lambda_heading, lambda_speed); break;
    case VvControlArc::kSingular: c.u = 0.0; break;
  }
  return c;
}

double VvOptimalHamiltonian(const VvGame& game, const VvState& x, const VvCostate& l) {
  const VvControls u = VvOptimalControls(game, x, l);
  return VvHamiltonian(game, x, l, u.pursuer, u.evader);
}

double VvRotationInvariant(const VvState& x, const VvCostate& l) {
  return CvRotationInvariant(x.head<4>(), l.head<4>());
}

VvState VvMirrorState(const VvState& x) {
  VvState m = x;
  m.head<4>() = MirrorState(x.head<4>());
  return m;
}

VvCostate VvMirrorCostate(const VvCostate& l) {
  VvCostate m = l;
  m.head<4>() = MirrorCostate(l.head<4>());
  return m;
}

VvEBodyCostate ToVvEBodyCostate(const VvState& x, const VvCostate& l) {
  return {ToEBodyCostate(x.head<4>(), l.head<4>()), l[4], l[5]};
}

double MachNumber(const AircraftModel& aircraft, double v) {
  return v / aircraft.atmosphere().speed_of_sound_ft_s;
}

}  // namespace pkbarrier
