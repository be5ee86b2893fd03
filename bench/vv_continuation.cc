// The variable-velocity dispersal point followed in ε, the strength of thrust and drag
// (vv/continuation.h; docs/VARIABLE_VELOCITY.md §5c): the chapter V point at ε = 0 (the
// singular-arc method), the branch of the ν-family root that starts at it, followed up
// from ε = 0.1 in both directions, and the branch of the chapter VI root (ε = 1) followed
// down. Writes OUT_DIR/vv_xds_continuation.csv and prints each branch's end.
// Usage: vv_continuation OUT_DIR [HORIZON_S]   (a few seconds; HORIZON_S: how far back a
// crossing may lie, default 120 s)
#include <cstdio>
#include <string>

#include "pkbarrier/vv/continuation.h"
#include "pkbarrier/vv/dispersal.h"

namespace {

using namespace pkbarrier;

void Write(std::FILE* f, const char* name, const VvDispersalBranch& b) {
  for (const VvBranchPoint& p : b.points) {
    std::fprintf(f, "%s,%.6f,%.12f,%.6f,%.4f,%.4f,%.3e,%.4f,%.4f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", name, p.epsilon,
                 p.nu, p.theta_rad, p.t0_s, p.p_ft, p.residual_rad, p.x[4], p.x[5], p.lambda[0], p.lambda[1],
                 p.lambda[2], p.lambda[3], p.lambda[4], p.lambda[5]);
  }
  const VvBranchPoint& a = b.points.front();
  const VvBranchPoint& z = b.points.back();
  std::printf("%s: %zu roots, eps %.4f (p %.2f) -> %.4f (p %.2f, nu %.9f, t0 %.3f); %s%s%s\n", name, b.points.size(),
              a.epsilon, a.p_ft, z.epsilon, z.p_ft, z.nu, z.t0_s, b.reached_end ? "reached the end" : "lost at eps ",
              b.reached_end ? "" : std::to_string(b.lost_at_epsilon).c_str(),
              b.reached_end ? "" : (": " + b.lost_reason).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  const VvGame game = ChapterSixGame();
  VvContinuationOptions follow;
  if (argc > 2) follow.integration.common.horizon_s = std::stod(argv[2]);
  std::FILE* f = std::fopen((dir + "/vv_xds_continuation.csv").c_str(), "w");
  if (!f) return 2;
  std::fprintf(f, "branch,epsilon,nu,theta_rad,t0_s,p_ft,psi_residual_rad,vp_ft_s,ve_ft_s,l1,l2,l3,l4,l5,l6\n");
  const VvDispersalResult cv = FindVvDispersalPoint(ScaleSpeedDynamics(game, 0.0));
  std::fprintf(f, "chapter_v,0,%.12f,%.6f,%.4f,%.4f,%.3e,%.4f,%.4f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", cv.nu,
               cv.end_point.theta_rad, cv.t0_s, cv.p_ft, cv.relative_heading_rad, cv.x_ds[4], cv.x_ds[5],
               cv.lambda_t0[0], cv.lambda_t0[1], cv.lambda_t0[2], cv.lambda_t0[3], cv.lambda_t0[4], cv.lambda_t0[5]);
  std::printf("chapter_v (eps 0, %s): nu %.9f p %.3f t0 %.4f\n", VvDispersalMethodToString(cv.method), cv.nu, cv.p_ft,
              cv.t0_s);
  // The ν search at ε = 0.1 finds one root near ch. V's (its start); from it, both ways.
  VvDispersalOptions search;
  search.nu_min = -0.2;
  search.nu_max = 0.0;
  search.nu_samples = 81;
  const VvDispersalResult start = FindVvDispersalPoint(ScaleSpeedDynamics(game, 0.1), search);
  if (start.status != Status::kOk) {
    std::fprintf(stderr, "no root at eps 0.1: %s\n", start.message.c_str());
    return 1;
  }
  Write(f, "chapter_v_down", FollowVvDispersalRoot(game, 0.1, 0.0, start.nu, start.t0_s, follow));
  Write(f, "chapter_v_up", FollowVvDispersalRoot(game, 0.1, 1.0, start.nu, start.t0_s, follow));
  const VvDispersalResult six = FindVvDispersalPoint(game);
  if (six.status != Status::kOk) return 1;
  Write(f, "chapter_vi_down", FollowVvDispersalRoot(game, 1.0, 0.0, six.nu, six.t0_s, follow));
  std::fclose(f);
  return 0;
}
