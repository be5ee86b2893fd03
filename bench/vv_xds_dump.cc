// Writes the x_DS trajectories of the chapter VI (variable-velocity) and chapter V
// (constant-velocity) cases as CSV, for docs/VARIABLE_VELOCITY.md and its figure
// (tools/vv_figure.py). Usage: vv_xds_dump OUT_DIR
#include <cstdio>
#include <string>

#include "pkbarrier/vv/dispersal.h"

int main(int argc, char** argv) {
  using namespace pkbarrier;
  const std::string dir = argc > 1 ? argv[1] : ".";
  VvDispersalOptions options;
  options.integration.common.sample_spacing_s = 0.5;
  const VvDispersalResult vv = FindVvDispersalPoint(ChapterSixGame(), options);
  DispersalOptions cv_options;
  cv_options.integration.sample_spacing_s = 0.1;
  const DispersalResult cv = FindDispersalPoint(ChapterFiveGame(), cv_options);
  if (vv.status != Status::kOk || cv.status != Status::kOk) {
    std::fprintf(stderr, "no x_DS: %s / %s\n", vv.message.c_str(), cv.message.c_str());
    return 1;
  }
  FILE* f = std::fopen((dir + "/vv_xds.csv").c_str(), "w");
  if (!f) return 2;
  std::fprintf(f, "t_s,p_ft,q_ft,psi_rad,vp_ft_s,ve_ft_s,mach_p,mach_e,u_p,u_e,arc_p,arc_e,hamiltonian\n");
  auto row = [&](const VvTrajectoryPoint& p) {
    std::fprintf(f, "%.4f,%.3f,%.3f,%.6f,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f,%s,%s,%.2e\n", p.t_s, p.p_ft, p.q_ft,
                 p.relative_heading_rad, p.x[4], p.x[5], p.pursuer_mach, p.evader_mach, p.controls.pursuer,
                 p.controls.evader, VvControlArcToString(p.controls.pursuer_arc),
                 VvControlArcToString(p.controls.evader_arc), p.hamiltonian);
  };
  for (const VvTrajectoryPoint& p : vv.trajectory.samples) row(p);
  std::fclose(f);
  f = std::fopen((dir + "/vv_xds_events.csv").c_str(), "w");
  if (!f) return 2;
  std::fprintf(f, "event,t_s,p_ft,q_ft,psi_rad,vp_ft_s,ve_ft_s,mach_p,mach_e,u_p,u_e,arc_p,arc_e,hamiltonian\n");
  for (const VvTrajectoryEvent& e : vv.trajectory.events) {
    std::fprintf(f, "%s,", EventKindToString(e.kind));
    row(e.point);
  }
  std::fclose(f);
  f = std::fopen((dir + "/cv_xds.csv").c_str(), "w");
  if (!f) return 2;
  std::fprintf(f, "t_s,p_ft,q_ft,psi_rad\n");
  for (const TrajectoryPoint& p : cv.trajectory.samples) {
    std::fprintf(f, "%.4f,%.3f,%.3f,%.6f\n", p.t_s, p.p_ft, p.q_ft, p.relative_heading_rad);
  }
  std::fclose(f);
  std::printf("vv: nu %.9g t0 %.6f p %.6f q %.3g psi %.3g x5 %.4f x6 %.4f\n", vv.nu, vv.t0_s, vv.p_ft, vv.q_ft,
              vv.relative_heading_rad, vv.x_ds[4], vv.x_ds[5]);
  std::printf("vv lambda(t0):");
  for (int i = 0; i < 6; ++i) std::printf(" %.9g", vv.lambda_t0[i]);
  std::printf("\nvv ebody: lp %.9g lq %.9g lpsi %.9g lrot %.3g l5 %.9g l6 %.9g\n",
              vv.lambda_t0_ebody.position_heading.lambda_p, vv.lambda_t0_ebody.position_heading.lambda_q,
              vv.lambda_t0_ebody.position_heading.lambda_psi, vv.lambda_t0_ebody.position_heading.lambda_rotation,
              vv.lambda_t0_ebody.lambda_pursuer_speed, vv.lambda_t0_ebody.lambda_evader_speed);
  std::printf("vv |H|max %.3g |H_u|/scale max %.3g speeds P [%.2f, %.2f] E [%.2f, %.2f] candidates %zu\n",
              vv.trajectory.max_abs_hamiltonian, vv.trajectory.max_interior_control_residual,
              vv.trajectory.min_pursuer_speed_ft_s, vv.trajectory.max_pursuer_speed_ft_s,
              vv.trajectory.min_evader_speed_ft_s, vv.trajectory.max_evader_speed_ft_s, vv.candidates.size());
  std::printf("cv: nu %.9g t0 %.6f p %.6f\n", cv.arc.nu, cv.x_ds.t0_s, cv.x_ds.p_ft);
  return 0;
}
