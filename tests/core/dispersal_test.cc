#include "pkbarrier/dispersal.h"

#include <cmath>

#include <gtest/gtest.h>

#include "test_util.h"

namespace pkbarrier {
namespace {

// Table I prints λ(t0) to two significant figures: ±1e-5 (the tolerance).
constexpr double kTableITolerance = 1e-5;

const DispersalResult& ChapterFive() {
  static const DispersalResult r = FindDispersalPoint(ChapterFiveGame());
  return r;
}

TEST(DispersalTest, ReproducesTableI) {
  const DispersalResult& r = ChapterFive();
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_CLOSE(r.lambda_t0[0], -0.00046, kTableITolerance);
  EXPECT_CLOSE(r.lambda_t0[1], +0.00044, kTableITolerance);
  // The mirror: λ1 equal, λ2, λ3, λ4 of opposite sign (SPEC §4: the printed "+.00044"
  // for trajectory 2 is a typo).
  EXPECT_CLOSE(r.lambda_t0_mirror[0], -0.00046, kTableITolerance);
  EXPECT_CLOSE(r.lambda_t0_mirror[1], -0.00044, kTableITolerance);
  for (int i = 1; i < 4; ++i) EXPECT_CLOSE(r.lambda_t0_mirror[i], -r.lambda_t0[i], 1e-9 * (1 + std::abs(r.lambda_t0[i])));
  EXPECT_CLOSE(r.lambda_t0_ebody.lambda_p, r.lambda_t0_ebody_mirror.lambda_p, 1e-12);
  EXPECT_CLOSE(r.lambda_t0_ebody.lambda_q, -r.lambda_t0_ebody_mirror.lambda_q, 1e-12);
  EXPECT_CLOSE(r.lambda_t0_ebody.lambda_rotation, 0.0, 1e-9);
}

// x_DS lies on the p axis, co-heading, and the independently integrated mirror
// trajectory arrives at the same (p, q, ψ).
TEST(DispersalTest, DispersalPointIsWhereTheMirrorImagesMeet) {
  const DispersalResult& r = ChapterFive();
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_CLOSE(r.x_ds.q_ft, 0.0, 1e-6);
  EXPECT_CLOSE(r.x_ds.relative_heading_rad, 0.0, 1e-9);
  const TrajectoryEvent* m = r.mirror.QCrossing(1);
  ASSERT_NE(m, nullptr);
  EXPECT_CLOSE(m->point.p_ft, r.x_ds.p_ft, 1e-6);
  EXPECT_CLOSE(m->point.relative_heading_rad, 0.0, 1e-9);
  EXPECT_LT(r.x_ds.p_ft, -2000.0);  // behind the rear vertex of the P_K = 5/9 contour
  EXPECT_GT(r.x_ds.p_ft, -3000.0);
  EXPECT_LT(r.x_ds.t0_s, r.arc.enter_time_s - r.dwell_s + 1e-12);
}

// The tangency: λ3 = 0 and λ̇3 = 0 together (5-8, 5-9), on the Kelley branch (5-10, B-15),
// and on the arc λ3 stays 0 while P flies straight (5-11).
TEST(DispersalTest, SingularArcConditionsHold) {
  const DispersalResult& r = ChapterFive();
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_LT(r.arc.nu, 0.0);
  EXPECT_LE(r.arc.lambda3_residual, 1e-12);
  const Costate rate = CvCostateRate(ChapterFiveGame(), r.arc.x_enter, r.arc.lambda_enter);
  EXPECT_CLOSE(rate[2], 0.0, 1e-9);
  EXPECT_TRUE(r.arc.kelley_ok);
  EXPECT_CLOSE(r.arc.kelley_cosine, -1.0, 1e-9);
  int on_arc = 0;
  for (const TrajectoryPoint& s : r.trajectory.samples) {
    if (s.t_s < r.arc.enter_time_s && s.t_s > r.arc.enter_time_s - r.dwell_s) {
      ++on_arc;
      EXPECT_DOUBLE_EQ(s.u_p, 0.0);
      EXPECT_CLOSE(s.lambda[2], 0.0, 1e-9);
      EXPECT_CLOSE(s.x[2], r.arc.x_enter[2], 1e-12);
    }
  }
  EXPECT_GT(on_arc, 5);
  const double scale = std::abs(r.lambda_t0[0]) * 850.0 + std::abs(r.lambda_t0[1]) * 850.0 + 1.0 * 0.18;
  EXPECT_LE(r.trajectory.max_abs_hamiltonian, 1e-8 * scale);
  EXPECT_LE(r.mirror.max_abs_hamiltonian, 1e-8 * scale);
}

// Tightening every tolerance 100× moves x_DS by < 1e-3 ft and λ(t0) by < 1e-9.
TEST(DispersalTest, ConvergesWhenTolerancesTighten) {
  DispersalOptions fine;
  fine.integration.rtol = 1e-12;
  fine.integration.atol_position_ft /= 100.0;
  fine.integration.atol_heading_rad /= 100.0;
  fine.integration.atol_costate /= 100.0;
  const DispersalResult b = FindDispersalPoint(ChapterFiveGame(), fine);
  const DispersalResult& a = ChapterFive();
  ASSERT_EQ(b.status, Status::kOk) << b.message;
  EXPECT_CLOSE(b.x_ds.p_ft, a.x_ds.p_ft, 1e-3);
  EXPECT_CLOSE(b.arc.nu, a.arc.nu, 1e-8);
  EXPECT_CLOSE(b.dwell_s, a.dwell_s, 1e-6);
  for (int i = 0; i < 4; ++i) EXPECT_CLOSE(b.lambda_t0[i], a.lambda_t0[i], 1e-9 * (1 + std::abs(a.lambda_t0[i])));
}

// Thesis ch. VII: with the evader's load limit reduced to about 2.5 g no singular arc can
// be found; the result says so with a reason and carries no point.
TEST(DispersalTest, NoSingularArcAtTwoAndAHalfG) {
  CvGame g = ChapterFiveGame();
  g.evader_u_max = std::sqrt(2.5 * 2.5 - 1.0);
  const DispersalResult r = FindDispersalPoint(g);
  EXPECT_EQ(r.status, Status::kNoSolution);
  EXPECT_NE(r.message.find("no singular arc"), std::string::npos);
  EXPECT_TRUE(r.trajectory.samples.empty());
}

TEST(DispersalTest, CancellationIsReported) {
  CancellationToken token;
  token.RequestCancel();
  RunContext run;
  run.cancel = &token;
  const DispersalResult r = FindDispersalPoint(ChapterFiveGame(), {}, run);
  EXPECT_EQ(r.status, Status::kCancelled);
}

// A CVODE failure inside the searches is a solver_failure, not "no singular arc".
TEST(DispersalTest, IntegrationFailureIsASolverFailure) {
  DispersalOptions o;
  o.integration.max_steps = 1;
  const DispersalResult r = FindDispersalPoint(ChapterFiveGame(), o);
  EXPECT_EQ(r.status, Status::kSolverFailure);
  EXPECT_NE(r.message.find("max_steps"), std::string::npos);
}

// Progress reaches 1 and never decreases.
TEST(DispersalTest, ProgressIsMonotone) {
  double last = 0.0;
  bool monotone = true;
  RunContext run;
  run.on_progress = [&](double f) {
    monotone = monotone && f >= last;
    last = f;
  };
  ASSERT_EQ(FindDispersalPoint(ChapterFiveGame(), {}, run).status, Status::kOk);
  EXPECT_TRUE(monotone);
  EXPECT_DOUBLE_EQ(last, 1.0);
}

TEST(DispersalTest, RejectsInvalidOptions) {
  DispersalOptions o;
  o.nu_max = 0.5;
  EXPECT_THROW(FindDispersalPoint(ChapterFiveGame(), o), std::invalid_argument);
}

}  // namespace
}  // namespace pkbarrier
