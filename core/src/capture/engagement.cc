#include "pkbarrier/capture/engagement.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "pkbarrier/levelset/vv_game_hamiltonian.h"
#include "pkbarrier/target.h"

namespace pkbarrier::capture {
namespace {

// Earth-frame state: P (x, y, h, V), then E (x, y, h, V).
using EarthState = std::array<double, 8>;
constexpr std::size_t kPx = 0, kPy = 1, kPh = 2, kPv = 3, kEx = 4, kEy = 5, kEh = 6, kEv = 7;

double Sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

EBodyState ToEBody(const EarthState& s) {
  const double dx = s[kPx] - s[kEx], dy = s[kPy] - s[kEy];
  const double c = std::cos(s[kEh]), sn = std::sin(s[kEh]);
  return {dx * c + dy * sn, -dx * sn + dy * c, WrapAngle(s[kPh] - s[kEh])};
}

// The players' controls held over a step (CV: turn rates; VV: u) and the earth-frame rate
// they give; the turn rates they mean at a state (for the samples).
using RateFunction = std::function<EarthState(const EarthState& s, double control_p, double control_e)>;
using TurnRateFunction = std::function<void(const EarthState& s, double control_p, double control_e, double* omega_p,
                                            double* omega_e)>;
// The controls the strategies command at a state (with its E-body coordinates).
using ControlFunction =
    std::function<void(const EarthState& s, const EBodyState& e, double* control_p, double* control_e)>;
// Empty when the state is inside the model's domain, else why not.
using DomainFunction = std::function<std::string(const EarthState& s)>;

EarthState Rk4Step(const EarthState& s, double h, const RateFunction& rate, double control_p, double control_e) {
  auto add = [](const EarthState& a, const EarthState& b, double f) {
    EarthState r;
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = a[i] + f * b[i];
    return r;
  };
  const EarthState k1 = rate(s, control_p, control_e);
  const EarthState k2 = rate(add(s, k1, 0.5 * h), control_p, control_e);
  const EarthState k3 = rate(add(s, k2, 0.5 * h), control_p, control_e);
  const EarthState k4 = rate(add(s, k3, h), control_p, control_e);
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

namespace {

void CheckArguments(const char* who, const CaptureTarget& target, bool have_value_function, const EBodyState& start,
                    const EngagementOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(std::string(who) + ": " + error);
  if (!target.IsValid(&error)) throw std::invalid_argument(std::string(who) + ": target: " + error);
  if (!(std::isfinite(start.x_ft) && std::isfinite(start.y_ft) && std::isfinite(start.psi_rad))) {
    throw std::invalid_argument(std::string(who) + ": the start state must be finite");
  }
  if ((options.pursuer == Strategy::kOptimal || options.evader == Strategy::kOptimal) && !have_value_function) {
    throw std::invalid_argument(std::string(who) + ": an optimal strategy needs a value function");
  }
}

// A pursuit law's command for one player: the turn rate of PursuitTurnRate from the state.
double PursuitCommand(Strategy strategy, const EarthState& s, bool is_pursuer, double omega_max, double tau) {
  const double pursuer[4] = {s[kPx], s[kPy], s[kPh], s[kPv]}, evader[4] = {s[kEx], s[kEy], s[kEh], s[kEv]};
  return is_pursuer ? PursuitTurnRate(strategy, pursuer, evader, omega_max, tau)
                    : PursuitTurnRate(strategy, evader, pursuer, omega_max, tau);
}

// The engagement loop shared by the CV and VV games (header comment of engagement.h).
EngagementResult RunEngagement(const CaptureTarget& target, const EarthState& start, const EngagementOptions& options,
                               const RunContext& context, const ControlFunction& controls, const RateFunction& rate,
                               const TurnRateFunction& turn_rates, const DomainFunction& domain) {
  EngagementResult result;
  EarthState state = start;
  const long total_steps = static_cast<long>(std::ceil(options.horizon_s / options.step_s - 1e-9));
  const long sample_every = std::max(1L, std::lround(options.sample_spacing_s / options.step_s));
  double control_p = 0.0, control_e = 0.0;
  auto sample = [&](double t, const EBodyState& e, double l) {
    EngagementSample s;
    s.t_s = t;
    s.ebody = e;
    s.pursuer_x_ft = state[kPx];
    s.pursuer_y_ft = state[kPy];
    s.pursuer_heading_rad = WrapAngle(state[kPh]);
    s.evader_x_ft = state[kEx];
    s.evader_y_ft = state[kEy];
    s.evader_heading_rad = WrapAngle(state[kEh]);
    turn_rates(state, control_p, control_e, &s.pursuer_turn_rate_rad_s, &s.evader_turn_rate_rad_s);
    s.target_function_ft = l;
    s.pursuer_speed_ft_s = state[kPv];
    s.evader_speed_ft_s = state[kEv];
    result.samples.push_back(s);
  };

  EBodyState ebody = ToEBody(state);
  double l = target.Evaluate(ebody.x_ft, ebody.y_ft, ebody.psi_rad);
  const std::string outside = domain(state);
  if (!outside.empty()) {
    result.status = Status::kOutOfDomain;
    result.message = "the start state is outside the model's domain: " + outside;
    sample(0.0, ebody, l);
    return result;
  }
  controls(state, ebody, &control_p, &control_e);
  if (l <= 0.0) {
    result.captured = true;
    sample(0.0, ebody, l);
    result.message = "the start state is in the terminal set";
    return result;
  }
  double t = 0.0;
  std::string left_domain;
  for (long step = 0; step < total_steps; ++step) {
    if (step % sample_every == 0) sample(t, ebody, l);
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
    const EarthState next = Rk4Step(state, h, rate, control_p, control_e);
    left_domain = domain(next);
    if (!left_domain.empty()) break;  // stop at the last state inside the domain
    state = next;
    const double l_previous = l;
    ebody = ToEBody(state);
    l = target.Evaluate(ebody.x_ft, ebody.y_ft, ebody.psi_rad);
    const double t_previous = t;
    t = step + 1 == total_steps ? options.horizon_s : t + h;
    result.steps = step + 1;
    controls(state, ebody, &control_p, &control_e);
    if (l <= 0.0) {
      result.captured = true;
      result.capture_time_s = t_previous + (t - t_previous) * l_previous / (l_previous - l);
      break;
    }
  }
  sample(t, ebody, l);
  std::ostringstream os;
  os.precision(6);
  if (!left_domain.empty()) {
    result.status = Status::kOutOfDomain;
    os << "stopped at t = " << t << " s, before the state left the model's domain: " << left_domain;
  } else if (result.captured) {
    os << "captured at t = " << result.capture_time_s << " s";
  } else {
    os << "escaped: not captured within the horizon of " << options.horizon_s << " s";
  }
  result.message = os.str();
  context.Progress(1.0);
  return result;
}

}  // namespace

EngagementResult SimulateEngagement(const levelset::CvGameParameters& game, const CaptureTarget& target,
                                    const CaptureRegion* value_function, const EBodyState& start,
                                    const EngagementOptions& options, const RunContext& context) {
  CheckArguments("SimulateEngagement", target, value_function != nullptr, start, options);
  const double vp = game.pursuer_speed, ve = game.evader_speed;
  const double wp = game.pursuer_max_turn, we = game.evader_max_turn;
  const double tau = options.pursuit_time_constant_s;

  const ControlFunction controls = [&](const EarthState& s, const EBodyState& e, double* omega_p, double* omega_e) {
    double gradient[3] = {0.0, 0.0, 0.0};
    if (options.pursuer == Strategy::kOptimal || options.evader == Strategy::kOptimal) {
      value_function->GradientAt(e.x_ft, e.y_ft, e.psi_rad, gradient);
    }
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
        case Strategy::kLeadPursuit: return PursuitCommand(strategy, s, is_pursuer, omega_max, tau);
      }
      return 0.0;
    };
    *omega_p = law(options.pursuer, true);
    *omega_e = law(options.evader, false);
  };
  const RateFunction rate = [](const EarthState& s, double omega_p, double omega_e) -> EarthState {
    return {s[kPv] * std::cos(s[kPh]), s[kPv] * std::sin(s[kPh]), omega_p, 0.0,
            s[kEv] * std::cos(s[kEh]), s[kEv] * std::sin(s[kEh]), omega_e, 0.0};
  };
  const TurnRateFunction turn_rates = [](const EarthState&, double omega_p, double omega_e, double* wp_out,
                                         double* we_out) {
    *wp_out = omega_p;
    *we_out = omega_e;
  };
  const DomainFunction domain = [](const EarthState&) { return std::string(); };
  const EarthState start_state = {start.x_ft, start.y_ft, start.psi_rad, vp, 0.0, 0.0, 0.0, ve};
  return RunEngagement(target, start_state, options, context, controls, rate, turn_rates, domain);
}

EngagementResult SimulateVvEngagement(const VvGame& game, const CaptureTarget& target,
                                      const VvCaptureRegion* value_function, const EBodyState& start,
                                      double pursuer_speed_ft_s, double evader_speed_ft_s,
                                      const EngagementOptions& options, const RunContext& context) {
  CheckArguments("SimulateVvEngagement", target, value_function != nullptr, start, options);
  std::string error;
  if (!game.IsValid(&error)) throw std::invalid_argument("SimulateVvEngagement: game: " + error);
  if (!(std::isfinite(pursuer_speed_ft_s) && pursuer_speed_ft_s > 0.0 && std::isfinite(evader_speed_ft_s) &&
        evader_speed_ft_s > 0.0)) {
    throw std::invalid_argument("SimulateVvEngagement: the start speeds must be finite and > 0");
  }
  const levelset::VvGameHamiltonian hamiltonian(game);
  const double g = game.gravity_ft_s2;
  const double tau = options.pursuit_time_constant_s;
  // The validity box: the value function's speed range, else MinSpeed … MaxSpeed.
  double box[2][2] = {{game.pursuer.aircraft().MinSpeed(), game.pursuer.aircraft().MaxSpeed()},
                      {game.evader.aircraft().MinSpeed(), game.evader.aircraft().MaxSpeed()}};
  if (value_function != nullptr) {
    for (int d = 0; d < 2; ++d) {
      box[d][0] = value_function->grid.axis(d).min;
      box[d][1] = value_function->grid.axis(d).max;
    }
  }
  // The 5-D state (V_p, V_e, X, Y, ψ) of levelset/vv_game_hamiltonian.h.
  auto hamiltonian_state = [](const EarthState& s, const EBodyState& e) {
    return std::array<double, 5>{s[kPv], s[kEv], e.x_ft, e.y_ft, e.psi_rad};
  };

  const ControlFunction controls = [&](const EarthState& s, const EBodyState& e, double* u_p, double* u_e) {
    const std::array<double, 5> x = hamiltonian_state(s, e);
    double optimal_p = 0.0, optimal_e = 0.0;
    if (options.pursuer == Strategy::kOptimal || options.evader == Strategy::kOptimal) {
      double gradient[5];  // the grid's (and the Hamiltonian's) order (V_p, V_e, X, Y, ψ)
      value_function->GradientAt(e.x_ft, e.y_ft, e.psi_rad, s[kPv], s[kEv], gradient);
      hamiltonian.OptimalControls(x.data(), gradient, &optimal_p, &optimal_e);
    }
    auto law = [&](Strategy strategy, bool is_pursuer) {
      const VvPlayer& player = is_pursuer ? game.pursuer : game.evader;
      const double v = is_pursuer ? s[kPv] : s[kEv];
      const double u_max = player.MaxTurnControl(v);
      switch (strategy) {
        case Strategy::kOptimal: return is_pursuer ? optimal_p : optimal_e;
        case Strategy::kHardLeft: return u_max;
        case Strategy::kHardRight: return -u_max;
        case Strategy::kStraight: return 0.0;
        case Strategy::kPurePursuit:
        case Strategy::kLeadPursuit:  // ω saturated at ω_max(V) = g u_max / V, flown as u = ω V / g
          return PursuitCommand(strategy, s, is_pursuer, g * u_max / v, tau) * v / g;
      }
      return 0.0;
    };
    *u_p = law(options.pursuer, true);
    *u_e = law(options.evader, false);
  };
  const RateFunction rate = [&](const EarthState& s, double u_p, double u_e) -> EarthState {
    const EBodyState unused{};
    const std::array<double, 5> x = hamiltonian_state(s, unused);  // V̇ and ω need the speeds only
    const std::array<double, 5> f = hamiltonian.Dynamics(x.data(), u_p, u_e);
    return {s[kPv] * std::cos(s[kPh]), s[kPv] * std::sin(s[kPh]), g * u_p / s[kPv], f[levelset::kVvPursuerSpeed],
            s[kEv] * std::cos(s[kEh]), s[kEv] * std::sin(s[kEh]), g * u_e / s[kEv], f[levelset::kVvEvaderSpeed]};
  };
  const TurnRateFunction turn_rates = [g](const EarthState& s, double u_p, double u_e, double* wp, double* we) {
    *wp = g * u_p / s[kPv];
    *we = g * u_e / s[kEv];
  };
  const DomainFunction domain = [&box](const EarthState& s) {
    std::ostringstream os;
    os.precision(6);
    const double v[2] = {s[kPv], s[kEv]};
    const char* who[2] = {"pursuer", "evader"};
    for (int d = 0; d < 2; ++d) {
      if (!(v[d] >= box[d][0] && v[d] <= box[d][1])) {
        os << who[d] << " speed " << v[d] << " ft/s left the validity box [" << box[d][0] << ", " << box[d][1]
           << "] ft/s";
        return os.str();
      }
    }
    return std::string();
  };
  const EarthState start_state = {start.x_ft, start.y_ft, start.psi_rad, pursuer_speed_ft_s,
                                  0.0,        0.0,        0.0,           evader_speed_ft_s};
  return RunEngagement(target, start_state, options, context, controls, rate, turn_rates, domain);
}

}  // namespace pkbarrier::capture
