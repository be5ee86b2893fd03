// F-4E-class aircraft model (thesis Appendix A; SPEC §1).
//
// Units: ft, s, lb, slug, rad. Level flight at constant altitude: the turn control is
// u = ±sqrt(n² − 1), the turn rate is ω = g u / V.
#ifndef PKBARRIER_AIRCRAFT_H_
#define PKBARRIER_AIRCRAFT_H_

namespace pkbarrier {

inline constexpr double kGravityFtS2 = 32.174;  // standard gravity, ft/s²

// U.S. Standard Atmosphere 1976 at one altitude.
struct Atmosphere {
  double altitude_ft = 0.0;
  double density_slug_ft3 = 0.0;
  double speed_of_sound_ft_s = 0.0;
};

// Tabulated every 5,000 ft from 0 to 35,000 ft (U.S. Standard Atmosphere 1976),
// interpolated log-linearly in density and linearly in speed of sound; exact at the
// table rows (ρ(20,000 ft) = 0.0012673 slug/ft³). Throws std::invalid_argument outside
// [kMinAltitudeFt, kMaxAltitudeFt].
inline constexpr double kMinAltitudeFt = 0.0;
inline constexpr double kMaxAltitudeFt = 35000.0;
Atmosphere StandardAtmosphere(double altitude_ft);

// The airframe and engine data. Defaults: the thesis's F-4E fits (Appendix A) and
// the data the thesis does not give, with their sources:
struct AircraftParameters {
  // Weight (lb). The thesis gives none. 41,500 lb is the F-4E's commonly quoted loaded
  // (combat) weight; change it for a heavier or lighter configuration.
  double weight_lb = 41500.0;
  // Reference wing area (ft²): 530 ft², the F-4's published wing area.
  double wing_area_ft2 = 530.0;
  // Drag polar C_D = C_D0 + k1 C_L² + k2 C_L⁴.
  double cd0 = 0.0185;
  double k1 = 0.1007;
  double k2 = 0.3261;
  // Full-afterburner thrust T = a + b·h + c·V, h in ft. The OCR prints
  // b = 0.7018; the sign must be negative to give A-2 (T = 8310.7 + 18.141 V at 20,000 ft).
  double thrust_a_lb = 22346.7;
  double thrust_b_lb_per_ft = -0.7018;
  double thrust_c_lb_per_ft_s = 18.141;
  // Lift-limited load factor n = n0 + (s0 − s1·h_kft)(V − v_ref) (A-6, h in thousands of ft).
  double lift_n0 = 0.16;
  double lift_slope_per_ft_s = 0.01422;
  double lift_slope_altitude_per_kft = 0.000304;
  double lift_reference_speed_ft_s = 250.0;
  // Pilot's sustained load limit (2-1).
  double pilot_load_limit = 5.0;
  // The fits hold only up to this Mach number (Appendix A).
  double max_mach = 0.9;
};

// The aircraft at one altitude. Immutable after construction; thread-safe to share.
class AircraftModel {
 public:
  // Throws std::invalid_argument for non-positive or non-finite parameters or an
  // altitude outside the standard-atmosphere table.
  AircraftModel(const AircraftParameters& parameters, double altitude_ft);

  const AircraftParameters& parameters() const { return parameters_; }
  const Atmosphere& atmosphere() const { return atmosphere_; }
  double altitude_ft() const { return atmosphere_.altitude_ft; }

  // T(V) = a + b h + c V, lb.
  double Thrust(double speed_ft_s) const;
  // n_lift(V).
  double LiftLimitedLoadFactor(double speed_ft_s) const;
  // n_max(V) = min(pilot limit, n_lift(V)).
  double MaxLoadFactor(double speed_ft_s) const;
  // u_max(V) = sqrt(n_max² − 1); 0 where n_max ≤ 1 (no level turn possible).
  double MaxTurnControl(double speed_ft_s) const;
  // ω = g u / V, rad/s.
  double TurnRate(double speed_ft_s, double turn_control) const;
  // Drag D = A3 V² + A4 (u²+1)/V² + A5 (u²+1)²/V⁶ with A3 = ½ρ S C_D0,
  // A4 = 2 k1 W²/(ρ S), A5 = 8 k2 W⁴/(ρ³ S³) (A-21 corrected, SPEC §1).
  double A3() const { return a3_; }
  double A4() const { return a4_; }
  double A5() const { return a5_; }
  double Drag(double speed_ft_s, double turn_control) const;
  // V̇ = (g/W)(T − D) (A-14; the OCR's "2/V" in A-9 is g/W).
  double SpeedRate(double speed_ft_s, double turn_control) const;

  // Domain of validity: the slowest speed that sustains a level turn (n_lift = 1)
  // and Mach max_mach at this altitude.
  double MinSpeed() const;
  double MaxSpeed() const;
  bool IsSpeedValid(double speed_ft_s) const;

 private:
  AircraftParameters parameters_;
  Atmosphere atmosphere_;
  double a3_ = 0.0, a4_ = 0.0, a5_ = 0.0;
};

}  // namespace pkbarrier

#endif  // PKBARRIER_AIRCRAFT_H_
