#include "pkbarrier/aircraft.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace pkbarrier {
namespace {

// U.S. Standard Atmosphere 1976, every 5,000 ft: density (slug/ft³), speed of sound (ft/s).
struct AtmosphereRow {
  double altitude_ft, density_slug_ft3, speed_of_sound_ft_s;
};
constexpr std::array<AtmosphereRow, 8> kStandardAtmosphere = {{
    {0.0, 2.3769e-3, 1116.45},
    {5000.0, 2.0482e-3, 1097.09},
    {10000.0, 1.7556e-3, 1077.39},
    {15000.0, 1.4962e-3, 1057.35},
    {20000.0, 1.2673e-3, 1036.94},
    {25000.0, 1.0663e-3, 1016.11},
    {30000.0, 8.9068e-4, 994.85},
    {35000.0, 7.3820e-4, 973.14},
}};

void RequirePositiveFinite(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    throw std::invalid_argument(std::string(name) + " must be finite and > 0, got " +
                                std::to_string(value));
  }
}

}  // namespace

Atmosphere StandardAtmosphere(double altitude_ft) {
  if (!std::isfinite(altitude_ft) || altitude_ft < kMinAltitudeFt || altitude_ft > kMaxAltitudeFt) {
    throw std::invalid_argument("altitude_ft must be within [0, 35000] ft, got " +
                                std::to_string(altitude_ft));
  }
  std::size_t i = 0;
  while (i + 2 < kStandardAtmosphere.size() && altitude_ft > kStandardAtmosphere[i + 1].altitude_ft) {
    ++i;
  }
  const AtmosphereRow& lo = kStandardAtmosphere[i];
  const AtmosphereRow& hi = kStandardAtmosphere[i + 1];
  const double s = (altitude_ft - lo.altitude_ft) / (hi.altitude_ft - lo.altitude_ft);
  Atmosphere a;
  a.altitude_ft = altitude_ft;
  a.density_slug_ft3 =
      std::exp(std::log(lo.density_slug_ft3) + s * (std::log(hi.density_slug_ft3) -
                                                     std::log(lo.density_slug_ft3)));
  a.speed_of_sound_ft_s = lo.speed_of_sound_ft_s + s * (hi.speed_of_sound_ft_s - lo.speed_of_sound_ft_s);
  return a;
}

AircraftModel::AircraftModel(const AircraftParameters& parameters, double altitude_ft)
    : parameters_(parameters), atmosphere_(StandardAtmosphere(altitude_ft)) {
  RequirePositiveFinite(parameters.weight_lb, "weight_lb");
  RequirePositiveFinite(parameters.wing_area_ft2, "wing_area_ft2");
  RequirePositiveFinite(parameters.pilot_load_limit, "pilot_load_limit");
  RequirePositiveFinite(parameters.max_mach, "max_mach");
  for (double c : {parameters.cd0, parameters.k1, parameters.k2, parameters.thrust_a_lb,
                   parameters.thrust_b_lb_per_ft, parameters.thrust_c_lb_per_ft_s, parameters.lift_n0,
                   parameters.lift_slope_per_ft_s, parameters.lift_slope_altitude_per_kft,
                   parameters.lift_reference_speed_ft_s}) {
    if (!std::isfinite(c)) throw std::invalid_argument("aircraft coefficients must be finite");
  }
  const double rho = atmosphere_.density_slug_ft3;
  const double s = parameters.wing_area_ft2;
  const double w = parameters.weight_lb;
  a3_ = 0.5 * rho * s * parameters.cd0;
  a4_ = 2.0 * parameters.k1 * w * w / (rho * s);
  a5_ = 8.0 * parameters.k2 * std::pow(w, 4) / std::pow(rho * s, 3); // corrected
}

double AircraftModel::Thrust(double v) const {
  return parameters_.thrust_a_lb + parameters_.thrust_b_lb_per_ft * atmosphere_.altitude_ft +
         parameters_.thrust_c_lb_per_ft_s * v;
}

double AircraftModel::LiftLimitedLoadFactor(double v) const {
  const double h_kft = atmosphere_.altitude_ft / 1000.0;
  return parameters_.lift_n0 +
         (parameters_.lift_slope_per_ft_s - parameters_.lift_slope_altitude_per_kft * h_kft) *
             (v - parameters_.lift_reference_speed_ft_s);
}

double AircraftModel::MaxLoadFactor(double v) const {
  return std::min(parameters_.pilot_load_limit, LiftLimitedLoadFactor(v));
}

double AircraftModel::MaxTurnControl(double v) const {
  const double n = MaxLoadFactor(v);
  return n > 1.0 ? std::sqrt(n * n - 1.0) : 0.0;
}

double AircraftModel::TurnRate(double v, double u) const { return kGravityFtS2 * u / v; }

double AircraftModel::Drag(double v, double u) const {
  const double n2 = u * u + 1.0;
  const double v2 = v * v;
  return a3_ * v2 + a4_ * n2 / v2 + a5_ * n2 * n2 / (v2 * v2 * v2);
}

double AircraftModel::SpeedRate(double v, double u) const {
  return kGravityFtS2 / parameters_.weight_lb * (Thrust(v) - Drag(v, u));
}

double AircraftModel::MinSpeed() const {
  const double h_kft = atmosphere_.altitude_ft / 1000.0;
  const double slope =
      parameters_.lift_slope_per_ft_s - parameters_.lift_slope_altitude_per_kft * h_kft;
  if (slope <= 0.0) return MaxSpeed();  // the fit gives no speed with n_lift > 1
  return parameters_.lift_reference_speed_ft_s + (1.0 - parameters_.lift_n0) / slope;
}

double AircraftModel::MaxSpeed() const {
  return parameters_.max_mach * atmosphere_.speed_of_sound_ft_s;
}

bool AircraftModel::IsSpeedValid(double v) const {
  return std::isfinite(v) && v > MinSpeed() && v <= MaxSpeed();
}

}  // namespace pkbarrier
