#include "pkbarrier/aircraft.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "pkbarrier/game.h"
#include "test_util.h"

namespace pkbarrier {
namespace {

// SPEC §1 check values are printed to 4–5 significant figures.
constexpr double kCheckValueTolerance = 1e-4;

AircraftModel F4eAt20k() { return AircraftModel(AircraftParameters{}, 20000.0); }

TEST(AircraftTest, PursuerAt850IsPilotLimited) {
  const AircraftModel m = F4eAt20k();
  EXPECT_CLOSE(m.MaxLoadFactor(850.0), 5.0, 1e-12);
  EXPECT_CLOSE(m.MaxTurnControl(850.0), 4.8990, kCheckValueTolerance);
  EXPECT_CLOSE(m.TurnRate(850.0, m.MaxTurnControl(850.0)), 0.18544, kCheckValueTolerance);
}

TEST(AircraftTest, EvaderAt780IsLiftLimited) {
  const AircraftModel m = F4eAt20k();
  EXPECT_CLOSE(m.LiftLimitedLoadFactor(780.0), 4.4742, kCheckValueTolerance);
  EXPECT_CLOSE(m.MaxLoadFactor(780.0), 4.4742, kCheckValueTolerance);
  EXPECT_CLOSE(m.MaxTurnControl(780.0), 4.3610, kCheckValueTolerance);
  EXPECT_CLOSE(m.TurnRate(780.0, m.MaxTurnControl(780.0)), 0.17989, kCheckValueTolerance);
  // At the pilot limit it would be ≈ 0.2021 rad/s (thesis: "about 0.2").
  EXPECT_CLOSE(m.TurnRate(780.0, std::sqrt(24.0)), 0.2021, kCheckValueTolerance);
}

TEST(AircraftTest, LiftLimitAt20kMatchesA7) {
  const AircraftModel m = F4eAt20k();
  for (double v : {400.0, 600.0, 800.0}) {
    EXPECT_CLOSE(m.LiftLimitedLoadFactor(v), -1.875 + 0.00814 * v, 1e-12);
  }
}

TEST(AircraftTest, ThrustAt20kMatchesA2) {
  const AircraftModel m = F4eAt20k();
  for (double v : {500.0, 850.0}) EXPECT_CLOSE(m.Thrust(v), 8310.7 + 18.141 * v, 1e-9);
}

TEST(AircraftTest, StandardAtmosphereRowsAndInterpolation) {
  EXPECT_CLOSE(StandardAtmosphere(20000.0).density_slug_ft3, 0.0012673, 1e-12);
  EXPECT_CLOSE(StandardAtmosphere(0.0).density_slug_ft3, 0.0023769, 1e-12);
  const double mid = StandardAtmosphere(22500.0).density_slug_ft3;
  EXPECT_LT(mid, 0.0012673);
  EXPECT_GT(mid, 0.0010663);
  EXPECT_THROW(StandardAtmosphere(-1.0), std::invalid_argument);
  EXPECT_THROW(StandardAtmosphere(40000.0), std::invalid_argument);
  EXPECT_THROW(StandardAtmosphere(NAN), std::invalid_argument);
}

// The A3–A5 form of the drag against the drag polar evaluated directly:
// D = ½ρV²S (C_D0 + k1 C_L² + k2 C_L⁴), C_L = nW/(½ρV²S). This checks the corrected
// A5 = 8 k2 W⁴/(ρ³S³) (the OCR's 2 k2 W⁴/(ρS) fails it by orders of magnitude).
TEST(AircraftTest, DragCoefficientsReproduceThePolar) {
  const AircraftModel m = F4eAt20k();
  const AircraftParameters& p = m.parameters();
  const double rho = m.atmosphere().density_slug_ft3;
  for (double v : {450.0, 700.0, 900.0}) {
    for (double u : {0.0, 2.0, 4.5}) {
      const double qs = 0.5 * rho * v * v * p.wing_area_ft2;
      const double cl = std::sqrt(u * u + 1.0) * p.weight_lb / qs;
      const double direct = qs * (p.cd0 + p.k1 * cl * cl + p.k2 * std::pow(cl, 4));
      EXPECT_CLOSE(m.Drag(v, u), direct, 1e-9 * direct);
    }
  }
  EXPECT_CLOSE(m.SpeedRate(800.0, 0.0), kGravityFtS2 / p.weight_lb * (m.Thrust(800.0) - m.Drag(800.0, 0.0)), 1e-12);
}

TEST(AircraftTest, DomainOfValidity) {
  const AircraftModel m = F4eAt20k();
  EXPECT_CLOSE(m.LiftLimitedLoadFactor(m.MinSpeed()), 1.0, 1e-12);
  EXPECT_CLOSE(m.MaxSpeed(), 0.9 * 1036.94, 1e-9);
  EXPECT_TRUE(m.IsSpeedValid(850.0));
  EXPECT_FALSE(m.IsSpeedValid(300.0));
  EXPECT_FALSE(m.IsSpeedValid(1000.0));
  EXPECT_FALSE(m.IsSpeedValid(NAN));
  EXPECT_DOUBLE_EQ(m.MaxTurnControl(300.0), 0.0);  // below n_lift = 1: no level turn
}

TEST(AircraftTest, RejectsNonPhysicalParameters) {
  AircraftParameters p;
  p.weight_lb = -1.0;
  EXPECT_THROW(AircraftModel(p, 20000.0), std::invalid_argument);
  p = AircraftParameters{};
  p.wing_area_ft2 = NAN;
  EXPECT_THROW(AircraftModel(p, 20000.0), std::invalid_argument);
}

TEST(AircraftTest, TurnLimitOverrides) {
  const AircraftModel m = F4eAt20k();
  EXPECT_CLOSE(MaxTurnControlFor(m, {TurnLimit::Kind::kLoadFactor, 2.5}, 780.0), std::sqrt(5.25), 1e-15);
  const double u = MaxTurnControlFor(m, {TurnLimit::Kind::kTurnRate, 0.1}, 780.0);
  EXPECT_CLOSE(m.TurnRate(780.0, u), 0.1, 1e-15);
  EXPECT_CLOSE(MaxTurnControlFor(m, {}, 780.0), m.MaxTurnControl(780.0), 0.0);
  EXPECT_THROW(MaxTurnControlFor(m, {TurnLimit::Kind::kLoadFactor, 1.0}, 780.0), std::invalid_argument);
  EXPECT_THROW(MaxTurnControlFor(m, {TurnLimit::Kind::kTurnRate, -0.1}, 780.0), std::invalid_argument);
}

}  // namespace
}  // namespace pkbarrier
