#include "pkbarrier/levelset/level_set_solver.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <gtest/gtest.h>

#include "pkbarrier/levelset/cv_game_hamiltonian.h"
#include "test_util.h"

namespace pkbarrier::levelset {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Zero crossing of V on the right half of a 1-D grid (linear interpolation between the
// first node pair where V changes sign going outward from x = 0).
double RightCrossing(const Grid& grid, const std::vector<double>& v) {
  for (int i = grid.nodes(0) / 2; i + 1 < grid.nodes(0); ++i) {
    const double a = v[static_cast<std::size_t>(i)], b = v[static_cast<std::size_t>(i + 1)];
    if (a <= 0.0 && b > 0.0) return grid.Coordinate(0, i) + grid.spacing(0) * a / (a - b);
  }
  return std::nan("");
}

// ẋ = u, |u| ≤ 1, target |x| ≤ 1, l = |x| − 1: the tube at τ = T is |x| ≤ 1 + T and, away
// from the kink at x = 0, V = |x| − 1 − T exactly (piecewise linear: every scheme is exact
// on it, so only the kink's smearing and the min(0, ·) can move the crossing).
struct Reach1dCase {
  SpatialScheme spatial;
  TimeScheme time;
};

class Reach1dTest : public ::testing::TestWithParam<Reach1dCase> {};

// The crossing lies in linear data 2.5 from the kink: it should be exact to rounding plus
// the kink's influence, which is local; half a cell is the grid-resolution tolerance.
constexpr double kReach1dTolerance = 0.05;  // = dx/2 with dx = 0.1

TEST_P(Reach1dTest, TubeIsTheTargetGrownBySpeedTimesHorizon) {
  const Grid grid({{-4.0, 4.0, 81, BoundaryKind::kExtrapolate}});
  const IsotropicHamiltonian h(1, 1.0);
  std::vector<double> v = grid.Sample([](const Grid::Point& x) { return std::abs(x[0]) - 1.0; });
  LevelSetOptions o;
  o.spatial = GetParam().spatial;
  o.time = GetParam().time;
  o.horizon = 1.5;
  const LevelSetSummary s = SolveReachableTube(grid, h, o, RunContext{}, &v);
  ASSERT_EQ(s.status, Status::kOk) << s.message;
  EXPECT_EQ(s.termination, Termination::kHorizon);
  EXPECT_DOUBLE_EQ(s.t_reached, 1.5);
  const double right = RightCrossing(grid, v);
  std::printf("%s+%s: crossing %.6f (exact 2.5), %ld steps\n", SpatialSchemeToString(o.spatial),
              TimeSchemeToString(o.time), right, s.steps);
  EXPECT_CLOSE(right, 2.5, kReach1dTolerance);
  // Symmetry: the left crossing mirrors the right one (to rounding: ENO's tie-break between
  // equal divided differences favours the left stencil, which is not mirror-symmetric).
  std::vector<double> mirrored(v.rbegin(), v.rend());
  EXPECT_CLOSE(RightCrossing(grid, mirrored), right, 1e-6);
  // Far from the kink the value is the closed form.
  EXPECT_CLOSE(grid.Interpolate(v, {3.5}), 3.5 - 1.0 - 1.5, kReach1dTolerance);
}

INSTANTIATE_TEST_SUITE_P(Schemes, Reach1dTest,
                         ::testing::Values(Reach1dCase{SpatialScheme::kUpwind1, TimeScheme::kRk1},
                                           Reach1dCase{SpatialScheme::kEno2, TimeScheme::kRk2},
                                           Reach1dCase{SpatialScheme::kEno3, TimeScheme::kRk3},
                                           Reach1dCase{SpatialScheme::kWeno5, TimeScheme::kRk3}));

// 2-D: ẋ = u, ‖u‖ ≤ 1, target the disk r ≤ 0.5 (l = r − 0.5): the tube at T = 1 is r ≤ 1.5 and
// V = r − 1.5 outside the target. The boundary distance is compared through V on the exact
// circle; the curved front is not linear data, so the tolerance is a fraction of a cell.
constexpr double kReach2dTolerance = 0.05;  // = dx/2 with dx = 0.1

TEST(Reach2dTest, DiskGrowsBySpeedTimesHorizon) {
  const Grid grid({{-2.5, 2.5, 51, BoundaryKind::kExtrapolate}, {-2.5, 2.5, 51, BoundaryKind::kExtrapolate}});
  const IsotropicHamiltonian h(2, 1.0);
  for (Dissipation diss : {Dissipation::kGlobal, Dissipation::kLocal}) {
    std::vector<double> v = grid.Sample([](const Grid::Point& x) { return std::hypot(x[0], x[1]) - 0.5; });
    LevelSetOptions o;
    o.horizon = 1.0;
    o.dissipation = diss;
    const LevelSetSummary s = SolveReachableTube(grid, h, o, RunContext{}, &v);
    ASSERT_EQ(s.status, Status::kOk) << s.message;
    double worst = 0.0;
    for (int k = 0; k < 32; ++k) {
      const double a = 2.0 * kPi * k / 32.0 + 0.1;
      worst = std::max(worst, std::abs(grid.Interpolate(v, {1.5 * std::cos(a), 1.5 * std::sin(a)})));
    }
    std::printf("2-D disk (%s LF): max |V| on r = 1.5: %.4f\n", DissipationToString(diss), worst);
    EXPECT_LE(worst, kReach2dTolerance) << DissipationToString(diss);
  }
}

// A small air3D problem: 1 thread and 2 threads must give bit-identical values.
std::vector<double> SmallAir3d(int threads, Dissipation diss, LevelSetSummary* summary) {
  const Grid grid({{-6.0, 20.0, 27, BoundaryKind::kExtrapolate},
                   {-10.0, 10.0, 21, BoundaryKind::kExtrapolate},
                   {0.0, 2.0 * kPi, 24, BoundaryKind::kPeriodic}});
  const CvGameHamiltonian h = CvGameHamiltonian::FromAir3d(Air3dParameters{});
  std::vector<double> v = grid.Sample([](const Grid::Point& x) { return std::hypot(x[0], x[1]) - 5.0; });
  LevelSetOptions o;
  o.horizon = 0.5;
  o.threads = threads;
  o.dissipation = diss;
  *summary = SolveReachableTube(grid, h, o, RunContext{}, &v);
  return v;
}

TEST(LevelSetSolverTest, OneAndTwoThreadsAreBitIdentical) {
  for (Dissipation diss : {Dissipation::kGlobal, Dissipation::kLocal}) {
    LevelSetSummary s1, s2;
    const std::vector<double> v1 = SmallAir3d(1, diss, &s1);
    const std::vector<double> v2 = SmallAir3d(2, diss, &s2);
    ASSERT_EQ(s1.status, Status::kOk);
    ASSERT_EQ(s2.status, Status::kOk);
    EXPECT_EQ(s1.steps, s2.steps);
    ASSERT_EQ(v1.size(), v2.size());
    EXPECT_EQ(std::memcmp(v1.data(), v2.data(), v1.size() * sizeof(double)), 0) << DissipationToString(diss);
  }
}

// IsotropicHamiltonian that claims its α depends on the gradient and keeps a per-node cache
// (the squared distance from the origin, unused by H): the solver then takes its general
// paths (two passes for global dissipation, α per node for local, per-node cache, the
// default EvaluateLine), which must give what the fast path gives for the same H, bit for bit.
class GeneralPathIsotropic final : public Hamiltonian {
 public:
  explicit GeneralPathIsotropic(int dims, double speed) : iso_(dims, speed) {}
  int dims() const override { return iso_.dims(); }
  double Evaluate(const double* x, const double* p) const override { return iso_.Evaluate(x, p); }
  void PartialMaxMagnitudes(const double* x, const double* lo, const double* hi, double* alpha) const override {
    iso_.PartialMaxMagnitudes(x, lo, hi, alpha);
  }
  int NodeCacheSize() const override { return 1; }
  void FillNodeCache(const double* x, double* cache) const override {
    cache[0] = 0.0;
    for (int d = 0; d < dims(); ++d) cache[0] += x[d] * x[d];
  }
  double EvaluateCached(const double* x, const double*, const double* p) const override { return Evaluate(x, p); }

 private:
  IsotropicHamiltonian iso_;
};

TEST(LevelSetSolverTest, GeneralPathsEqualTheFastPathBitForBit) {
  const Grid grid({{-2.0, 2.0, 17, BoundaryKind::kExtrapolate},
                   {-2.0, 2.0, 12, BoundaryKind::kPeriodic},
                   {-1.0, 1.0, 9, BoundaryKind::kExtrapolate}});
  const std::vector<double> l =
      grid.Sample([](const Grid::Point& x) { return std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) - 0.7; });
  const IsotropicHamiltonian fast(3, 1.0);
  const GeneralPathIsotropic general(3, 1.0);
  for (Dissipation diss : {Dissipation::kGlobal, Dissipation::kLocal}) {
    LevelSetOptions o;
    o.horizon = 0.4;
    o.dissipation = diss;
    std::vector<double> reference = l;
    o.threads = 1;
    const LevelSetSummary s0 = SolveReachableTube(grid, fast, o, RunContext{}, &reference);
    ASSERT_EQ(s0.status, Status::kOk);
    for (int threads : {1, 2}) {
      std::vector<double> v = l;
      o.threads = threads;
      const LevelSetSummary s = SolveReachableTube(grid, general, o, RunContext{}, &v);
      ASSERT_EQ(s.status, Status::kOk);
      EXPECT_EQ(s.steps, s0.steps);
      EXPECT_EQ(std::memcmp(v.data(), reference.data(), v.size() * sizeof(double)), 0)
          << DissipationToString(diss) << " threads " << threads;
    }
  }
}

TEST(LevelSetSolverTest, CancellationReturnsCancelled) {
  const Grid grid({{-4.0, 4.0, 81, BoundaryKind::kExtrapolate}});
  const IsotropicHamiltonian h(1, 1.0);
  std::vector<double> v = grid.Sample([](const Grid::Point& x) { return std::abs(x[0]) - 1.0; });
  CancellationToken token;
  RunContext ctx;
  ctx.cancel = &token;
  int calls = 0;
  double last_fraction = 0.0;
  bool monotone = true;
  ctx.on_progress = [&](double f) {
    monotone = monotone && f >= last_fraction && f <= 1.0;
    last_fraction = f;
    if (++calls == 3) token.RequestCancel();
  };
  LevelSetOptions o;
  o.horizon = 1.5;
  const LevelSetSummary s = SolveReachableTube(grid, h, o, ctx, &v);
  EXPECT_EQ(s.status, Status::kCancelled);
  EXPECT_EQ(s.termination, Termination::kCancelled);
  EXPECT_EQ(s.steps, 3);
  EXPECT_GT(s.t_reached, 0.0);
  EXPECT_LT(s.t_reached, 1.5);
  EXPECT_TRUE(monotone);
}

TEST(LevelSetSolverTest, ProgressReachesOne) {
  const Grid grid({{-4.0, 4.0, 41, BoundaryKind::kExtrapolate}});
  const IsotropicHamiltonian h(1, 1.0);
  std::vector<double> v = grid.Sample([](const Grid::Point& x) { return std::abs(x[0]) - 1.0; });
  double last = 0.0;
  RunContext ctx;
  ctx.on_progress = [&](double f) { last = f; };
  LevelSetOptions o;
  o.horizon = 0.7;
  const LevelSetSummary s = SolveReachableTube(grid, h, o, ctx, &v);
  EXPECT_EQ(s.termination, Termination::kHorizon);
  EXPECT_EQ(last, 1.0);
}

// Zero speed: V never changes, so both criteria converge at the end of the first window.
TEST(LevelSetSolverTest, ConvergenceDetection) {
  const Grid grid({{-4.0, 4.0, 41, BoundaryKind::kExtrapolate}});
  const IsotropicHamiltonian h(1, 0.0);
  for (ConvergenceCriterion c : {ConvergenceCriterion::kValueChange, ConvergenceCriterion::kZeroLevelSet}) {
    std::vector<double> v = grid.Sample([](const Grid::Point& x) { return std::abs(x[0]) - 1.0; });
    LevelSetOptions o;
    o.horizon = 5.0;
    o.convergence = c;
    o.convergence_window = 0.5;
    const LevelSetSummary s = SolveReachableTube(grid, h, o, RunContext{}, &v);
    // With α = 0 the step is the whole remaining horizon: one step to τ = 5 (converged there).
    EXPECT_EQ(s.status, Status::kOk);
    EXPECT_TRUE(s.converged) << ConvergenceCriterionToString(c);
  }
  // Speed 1: the set keeps growing, so neither criterion fires. The zero-level-set window
  // must be longer than a cell's crossing time (dx/speed = 0.2) or a front that has not yet
  // passed a node looks converged.
  const IsotropicHamiltonian moving(1, 1.0);
  for (ConvergenceCriterion c : {ConvergenceCriterion::kValueChange, ConvergenceCriterion::kZeroLevelSet}) {
    std::vector<double> v = grid.Sample([](const Grid::Point& x) { return std::abs(x[0]) - 1.0; });
    LevelSetOptions o;
    o.horizon = 1.0;
    o.convergence = c;
    o.convergence_window = 0.3;
    const LevelSetSummary s = SolveReachableTube(grid, moving, o, RunContext{}, &v);
    EXPECT_FALSE(s.converged) << ConvergenceCriterionToString(c);
    EXPECT_EQ(s.termination, Termination::kHorizon);
  }
}

TEST(LevelSetSolverTest, NonFiniteValuesAreACflFailureNotAnException) {
  const Grid grid({{-4.0, 4.0, 41, BoundaryKind::kExtrapolate}});
  const IsotropicHamiltonian h(1, 1.0);
  std::vector<double> v = grid.Sample([](const Grid::Point& x) { return std::abs(x[0]) - 1.0; });
  v[10] = std::nan("");
  const LevelSetSummary s = SolveReachableTube(grid, h, LevelSetOptions{}, RunContext{}, &v);
  EXPECT_EQ(s.status, Status::kSolverFailure);
  EXPECT_EQ(s.termination, Termination::kCflFailure);
  EXPECT_EQ(s.steps, 0);
}

TEST(LevelSetSolverTest, BadArgumentsThrow) {
  const Grid grid({{-4.0, 4.0, 3, BoundaryKind::kExtrapolate}});
  const IsotropicHamiltonian h1(1, 1.0), h2(2, 1.0);
  std::vector<double> v(3, 1.0);
  EXPECT_THROW(SolveReachableTube(grid, h1, LevelSetOptions{}, RunContext{}, &v), std::invalid_argument);  // 3 < 4 nodes
  LevelSetOptions up;
  up.spatial = SpatialScheme::kUpwind1;
  EXPECT_THROW(SolveReachableTube(grid, h2, up, RunContext{}, &v), std::invalid_argument);
  std::vector<double> wrong(2, 1.0);
  EXPECT_THROW(SolveReachableTube(grid, h1, up, RunContext{}, &wrong), std::invalid_argument);
}

TEST(LevelSetOptionsTest, IsValidNamesFieldValueAndRule) {
  std::string error;
  EXPECT_TRUE(LevelSetOptions{}.IsValid(&error));
  LevelSetOptions o;
  o.cfl = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("cfl must be in (0, 1] (cfl = 1.5)"), std::string::npos) << error;
  o = LevelSetOptions{};
  o.horizon = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("horizon"), std::string::npos) << error;
  o = LevelSetOptions{};
  o.threads = -2;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("threads = -2"), std::string::npos) << error;
}

TEST(LevelSetEnumsTest, StringRoundTrips) {
  for (Termination t : {Termination::kHorizon, Termination::kConverged, Termination::kCancelled,
                        Termination::kCflFailure}) {
    Termination back = Termination::kHorizon;
    ASSERT_TRUE(StringToTermination(TerminationToString(t), &back));
    EXPECT_EQ(back, t);
  }
  for (ConvergenceCriterion c : {ConvergenceCriterion::kNone, ConvergenceCriterion::kValueChange,
                                 ConvergenceCriterion::kZeroLevelSet}) {
    ConvergenceCriterion back = ConvergenceCriterion::kNone;
    ASSERT_TRUE(StringToConvergenceCriterion(ConvergenceCriterionToString(c), &back));
    EXPECT_EQ(back, c);
  }
  Termination t = Termination::kConverged;
  EXPECT_FALSE(StringToTermination("timeout", &t));
  EXPECT_EQ(t, Termination::kConverged);
}

}  // namespace
}  // namespace pkbarrier::levelset
