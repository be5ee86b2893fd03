#include "pkbarrier/game.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace pkbarrier {
namespace {

double Sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

const char* TurnLimitKindToString(TurnLimit::Kind kind) {
  switch (kind) {
    case TurnLimit::Kind::kAircraftModel: return "aircraft_model";
    case TurnLimit::Kind::kLoadFactor: return "load_factor";
    case TurnLimit::Kind::kTurnRate: return "turn_rate";
  }
  return "unknown";
}

double MaxTurnControlFor(const AircraftModel& aircraft, const TurnLimit& limit, double v) {
  switch (limit.kind) {
    case TurnLimit::Kind::kAircraftModel:
      return aircraft.MaxTurnControl(v);
    case TurnLimit::Kind::kLoadFactor:
      if (!std::isfinite(limit.value) || limit.value <= 1.0) {
        throw std::invalid_argument("load factor limit must be finite and > 1 g");
      }
      return std::sqrt(limit.value * limit.value - 1.0);
    case TurnLimit::Kind::kTurnRate:
      if (!PositiveFinite(limit.value)) {
        throw std::invalid_argument("turn rate limit must be finite and > 0 rad/s");
      }
      return limit.value * v / kGravityFtS2;  // ω = g u / V
  }
  throw std::invalid_argument("unknown turn limit kind");
}

bool CvGame::IsValid(std::string* error) const {
  auto fail = [&](const char* field, double value, const char* rule) {
    if (error) {
      std::ostringstream os;
      os << field << " = " << value << " violates: " << rule;
      *error = os.str();
    }
    return false;
  };
  if (!PositiveFinite(pursuer_speed_ft_s)) return fail("pursuer_speed_ft_s", pursuer_speed_ft_s, "finite and > 0");
  if (!PositiveFinite(evader_speed_ft_s)) return fail("evader_speed_ft_s", evader_speed_ft_s, "finite and > 0");
  if (!PositiveFinite(pursuer_u_max)) return fail("pursuer_u_max", pursuer_u_max, "finite and > 0");
  if (!PositiveFinite(evader_u_max)) return fail("evader_u_max", evader_u_max, "finite and > 0");
  if (!PositiveFinite(gravity_ft_s2)) return fail("gravity_ft_s2", gravity_ft_s2, "finite and > 0");
  const PkContourModel& m = target.model;
  if (!PositiveFinite(m.zero_contour_semi_minor_ft)) return fail("zero_contour_semi_minor_ft", m.zero_contour_semi_minor_ft, "finite and > 0");
  if (!PositiveFinite(m.eccentricity_k)) return fail("eccentricity_k", m.eccentricity_k, "finite and > 0");
  if (!PositiveFinite(m.offset_ft)) return fail("offset_ft", m.offset_ft, "finite and > 0");
  if (!PositiveFinite(target.semi_minor_ft) || target.semi_minor_ft >= m.zero_contour_semi_minor_ft) {
    return fail("semi_minor_ft", target.semi_minor_ft, "within (0, zero_contour_semi_minor_ft)");
  }
  if (target.semi_minor_ft >= m.offset_ft) {
    return fail("semi_minor_ft", target.semi_minor_ft, "< offset_ft (the contour must not contain E)");
  }
  return true;
}

CvGame ChapterFiveGame() {
  const AircraftModel f4e(AircraftParameters{}, 20000.0);
  CvGame game;
  game.pursuer_speed_ft_s = 850.0;
  game.evader_speed_ft_s = 780.0;
  game.pursuer_u_max = f4e.MaxTurnControl(850.0);
  game.evader_u_max = f4e.MaxTurnControl(780.0);
  game.target.semi_minor_ft = 2000.0;
  return game;
}

State CvDynamics(const CvGame& g, const State& x, double u_p, double u_e) {
  const double vp = g.pursuer_speed_ft_s, ve = g.evader_speed_ft_s;
  State f;
  f[0] = vp * std::cos(x[2]) - ve * std::cos(x[3]);
  f[1] = vp * std::sin(x[2]) - ve * std::sin(x[3]);
  f[2] = g.gravity_ft_s2 * u_p / vp;
  f[3] = g.gravity_ft_s2 * u_e / ve;
  return f;
}

Costate CvCostateRate(const CvGame& g, const State& x, const Costate& l) {
  const double vp = g.pursuer_speed_ft_s, ve = g.evader_speed_ft_s;
  Costate r;
  r[0] = 0.0;
  r[1] = 0.0;
  r[2] = vp * (l[0] * std::sin(x[2]) - l[1] * std::cos(x[2]));   // (5-2)
  r[3] = ve * (-l[0] * std::sin(x[3]) + l[1] * std::cos(x[3]));  // (5-2)
  return r;
}

double CvHamiltonian(const CvGame& g, const State& x, const Costate& l, double u_p, double u_e) {
  return l.dot(CvDynamics(g, x, u_p, u_e));
}

Controls CvOptimalControls(const CvGame& g, const Costate& l) {
  return {-g.pursuer_u_max * Sign(l[2]), g.evader_u_max * Sign(l[3])};  // (5-5, 5-6)
}

double CvOptimalHamiltonian(const CvGame& g, const State& x, const Costate& l) {
  const Controls u = CvOptimalControls(g, l);
  return CvHamiltonian(g, x, l, u.pursuer, u.evader);
}

double CvRotationInvariant(const State& x, const Costate& l) {
  return l[1] * x[0] - l[0] * x[1] + l[2] + l[3];
}

double RelativeHeading(const State& x) { return WrapAngle(x[2] - x[3]); }

EBodyCostate ToEBodyCostate(const State& x, const Costate& l) {
  const double c = std::cos(x[3]), s = std::sin(x[3]);
  return {l[0] * c + l[1] * s, -l[0] * s + l[1] * c, l[2], CvRotationInvariant(x, l)};
}

State MirrorState(const State& x) { return {x[0], -x[1], -x[2], -x[3]}; }
Costate MirrorCostate(const Costate& l) { return {l[0], -l[1], -l[2], -l[3]}; }

}  // namespace pkbarrier
