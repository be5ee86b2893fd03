#include "pkbarrier/capture/engagement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "pkbarrier/target.h"

namespace pkbarrier::capture {
namespace {

// Earth-frame state: P (x, y, h), then E (x, y, h).
using EarthState = std::array<double, 6>;

double Sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

EBodyState ToEBody(const EarthState& s) {
  const double dx = s[0] - s[3], dy = s[1] - s[4];
  const double c = std::cos(s[5]), sn = std::sin(s[5]);
  return {dx * c + dy * sn, -dx * sn + dy * c, WrapAngle(s[2] - s[5])};
}

EarthState Rate(const EarthState& s, double vp, double ve, double omega_p, double omega_e) {
  return {vp * std::cos(s[2]), vp * std::sin(s[2]), omega_p, ve * std::cos(s[5]), ve * std::sin(s[5]), omega_e};
}

EarthState Rk4Step(const EarthState& s, double h, double vp, double ve, double omega_p, double omega_e) {
  auto add = [](const EarthState& a, const EarthState& b, double f) {
    EarthState r;
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = a[i] + f * b[i];
    return r;
  };
  const EarthState k1 = Rate(s, vp, ve, omega_p, omega_e);
  const EarthState k2 = Rate(add(s, k1, 0.5 * h), vp, ve, omega_p, omega_e);
  const EarthState k3 = Rate(add(s, k2, 0.5 * h), vp, ve, omega_p, omega_e);
  const EarthState k4 = Rate(add(s, k3, h), vp, ve, omega_p, omega_e);
  EarthState r;
  for (std::size_t i = 0; i < r.size(); ++i) r[i] = s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  return r;
}

// A geometric law for the aircraft at `own` (x, y, h, speed) against `other`.
double PursuitTurnRate(Strategy strategy, const double own[4], const double other[4], double omega_max, double tau) {
  const double los = std::atan2(other[1] - own[1], other[0] - own[0]);
  double aim = los;
  if (strategy == Strategy::kLeadPursuit) {
    const double theta = other[2] - los;  // the other's velocity from the line of sight
    const double sin_lead = other[3] * std::sin(theta) / own[3];
    if (std::abs(sin_lead) <= 1.0) aim = los + std::asin(sin_lead);
  }
  const double bearing = WrapAngle(aim - own[2]);
  return std::clamp(bearing / tau, -omega_max, omega_max);
}

}  // namespace

const char* StrategyToString(Strategy strategy) {
  switch (strategy) {
    case Strategy::kOptimal: return "optimal";
    case Strategy::kHardLeft: return "hard_left";
    case Strategy::kHardRight: return "hard_right";
    case Strategy::kPurePursuit: return "pure_pursuit";
    case Strategy::kLeadPursuit: return "lead_pursuit";
    case Strategy::kStraight: return "straight";
  }
  return "unknown";
}

bool StringToStrategy(const std::string& name, Strategy* strategy) {
  for (Strategy s : kAllStrategies) {
    if (name == StrategyToString(s)) {
      *strategy = s;
      return true;
    }
  }
  return false;
}

bool EngagementOptions::IsValid(std::string* error) const {
  std::ostringstream os;
  if (!(horizon_s > 0.0 && horizon_s <= 3600.0)) {
    os << "horizon_s = " << horizon_s << " must lie in (0, 3600]";
  } else if (!(step_s > 0.0 && step_s <= 1.0) || horizon_s / step_s > 1e7) {
    os << "step_s = " << step_s << " must lie in (0, 1] with horizon_s / step_s <= 1e7";
  } else if (!(std::isfinite(sample_spacing_s) && sample_spacing_s >= step_s)) {
    os << "sample_spacing_s = " << sample_spacing_s << " must be finite and >= step_s";
  } else if (!(std::isfinite(pursuit_time_constant_s) && pursuit_time_constant_s > 0.0)) {
    os << "pursuit_time_constant_s = " << pursuit_time_constant_s << " must be finite and > 0";
  }
  if (os.tellp() == 0) return true;
  if (error) *error = os.str();
  return false;
}

EngagementResult SimulateEngagement(const levelset::CvGameParameters& game, const CaptureTarget& target,
                                    const CaptureRegion* value_function, const EBodyState& start,
                                    const EngagementOptions& options, const RunContext& context) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("SimulateEngagement: " + error);
  if (!target.IsValid(&error)) throw std::invalid_argument("SimulateEngagement: target: " + error);
  if (!(std::isfinite(start.x_ft) && std::isfinite(start.y_ft) && std::isfinite(start.psi_rad))) {
    throw std::invalid_argument("SimulateEngagement: the start state must be finite");
  }
  if ((options.pursuer == Strategy::kOptimal || options.evader == Strategy::kOptimal) && value_function == nullptr) {
    throw std::invalid_argument("SimulateEngagement: an optimal strategy needs a value function");
  }
  const double vp = game.pursuer_speed, ve = game.evader_speed;
  const double wp = game.pursuer_max_turn, we = game.evader_max_turn;
  const double tau = options.pursuit_time_constant_s;

  auto turn_rates = [&](const EarthState& s, const EBodyState& e, double* omega_p, double* omega_e) {
    double gradient[3] = {0.0, 0.0, 0.0};
    if (options.pursuer == Strategy::kOptimal || options.evader == Strategy::kOptimal) {
      value_function->GradientAt(e.x_ft, e.y_ft, e.psi_rad, gradient);
    }
    const double pursuer[4] = {s[0], s[1], s[2], vp}, evader[4] = {s[3], s[4], s[5], ve};
    auto law = [&](Strategy strategy, bool is_pursuer) {
      const double omega_max = is_pursuer ? wp : we;
      switch (strategy) {
        case Strategy::kOptimal:
          return is_pursuer ? -wp * Sign(gradient[2])
                            : we * Sign(gradient[0] * e.y_ft - gradient[1] * e.x_ft - gradient[2]);
        case Strategy::kHardLeft: return omega_max;
        case Strategy::kHardRight: return -omega_max;
        case Strategy::kStraight: return 0.0;
        case Strategy::kPurePursuit:
        case Strategy::kLeadPursuit:
          return is_pursuer ? PursuitTurnRate(strategy, pursuer, evader, omega_max, tau)
                            : PursuitTurnRate(strategy, evader, pursuer, omega_max, tau);
      }
      return 0.0;
    };
    *omega_p = law(options.pursuer, true);
    *omega_e = law(options.evader, false);
  };

  EngagementResult result;
  EarthState state = {start.x_ft, start.y_ft, start.psi_rad, 0.0, 0.0, 0.0};
  const long total_steps = static_cast<long>(std::ceil(options.horizon_s / options.step_s - 1e-9));
  const long sample_every = std::max(1L, std::lround(options.sample_spacing_s / options.step_s));
  auto sample = [&](double t, const EBodyState& e, double omega_p, double omega_e, double l) {
    EngagementSample s;
    s.t_s = t;
    s.ebody = e;
    s.pursuer_x_ft = state[0];
    s.pursuer_y_ft = state[1];
    s.pursuer_heading_rad = WrapAngle(state[2]);
    s.evader_x_ft = state[3];
    s.evader_y_ft = state[4];
    s.evader_heading_rad = WrapAngle(state[5]);
    s.pursuer_turn_rate_rad_s = omega_p;
    s.evader_turn_rate_rad_s = omega_e;
    s.target_function_ft = l;
    result.samples.push_back(s);
  };

  EBodyState ebody = ToEBody(state);
  double l = target.Evaluate(ebody.x_ft, ebody.y_ft, ebody.psi_rad);
  double omega_p = 0.0, omega_e = 0.0;
  turn_rates(state, ebody, &omega_p, &omega_e);
  if (l <= 0.0) {
    result.captured = true;
    sample(0.0, ebody, omega_p, omega_e, l);
    result.message = "the start state is in the terminal set";
    return result;
  }
  double t = 0.0;
  for (long step = 0; step < total_steps; ++step) {
    if (step % sample_every == 0) sample(t, ebody, omega_p, omega_e, l);
    if (step % 1000 == 0) {
      if (context.Cancelled()) {
        result.status = Status::kCancelled;
        result.message = "cancelled";
        result.steps = step;
        return result;
      }
      context.Progress(static_cast<double>(step) / static_cast<double>(total_steps));
    }
    const double h = std::min(options.step_s, options.horizon_s - t);
    state = Rk4Step(state, h, vp, ve, omega_p, omega_e);
    const double l_previous = l;
    ebody = ToEBody(state);
    l = target.Evaluate(ebody.x_ft, ebody.y_ft, ebody.psi_rad);
    const double t_previous = t;
    t = step + 1 == total_steps ? options.horizon_s : t + h;
    result.steps = step + 1;
    turn_rates(state, ebody, &omega_p, &omega_e);
    if (l <= 0.0) {
      result.captured = true;
      result.capture_time_s = t_previous + (t - t_previous) * l_previous / (l_previous - l);
      break;
    }
  }
  sample(t, ebody, omega_p, omega_e, l);
  std::ostringstream os;
  os.precision(6);
  if (result.captured) {
    os << "captured at t = " << result.capture_time_s << " s";
  } else {
    os << "escaped: not captured within the horizon of " << options.horizon_s << " s";
  }
  result.message = os.str();
  context.Progress(1.0);
  return result;
}

}  // namespace pkbarrier::capture
