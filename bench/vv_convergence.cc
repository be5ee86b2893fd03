// The convergence study of the variable-velocity capture region at the thesis's end speeds
// (850, 780) ft/s (issue 14 item 3; docs/VV_CONVERGENCE.md): the chapter VI game in 5-D on a
// base grid and on grids refined (and coarsened) along one axis at a time — (X, Y), ψ, V_p,
// V_e — and with the boresight tolerance δ varied, each solved to τ = 40 s with the state
// recorded every 10 s (the solve continued from the values of the previous snapshot), so
// that both the grid dependence and the growth with the horizon are visible.
//
// Per grid and snapshot, of the 3-D slice at (850, 780) ft/s: the p-axis rear and front
// bounds (PAxisInterval), the heading band's half-width at q = 0 and p = 0 (X = −5000 ft, a
// node of every X grid here), the slice's capture volume, and the nodes, steps and seconds.
//
// Usage:
//   vv_convergence study OUT.csv [quick]   the grids (quick: the base and two refinements, to
//                                          τ = 20 s; the full study: about 30 min on 2 cores)
//   vv_convergence long OUT.csv            the base grid to τ = 80 s (the growth with τ)
//   vv_convergence validate OUT.csv [N]    N start states (default 100) inside and outside the
//                                          base grid's τ = 40 s slice at (850, 780) ft/s, played
//                                          forward (SimulateVvEngagement) for 40 s: inside, P's
//                                          optimal feedback against every E strategy; outside,
//                                          E's against every P strategy (item 5a)
// Deterministic: the solver is bit-identical for any thread count; fixed seeds.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "pkbarrier/capture/engagement.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/levelset/vv_game_hamiltonian.h"
#include "pkbarrier/vv/game.h"

namespace {

using namespace pkbarrier;
using namespace pkbarrier::capture;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kSnapshotS = 10.0;  // τ between recorded states
constexpr double kBandPFt = 0.0;     // where the heading band's width is read (p, ft)

struct GridCase {
  std::string axis;  // which axis this case varies ("base" for the base grid)
  int x_nodes = 21, y_nodes = 31, psi_nodes = 37, vp_nodes = 5, ve_nodes = 5;
  double delta_deg = 2.0;
};

// The band half-width (rad) at the X node nearest p = kBandPFt, NaN when there is none.
double BandHalfWidthAt(const PAxisCapture& axis, double p_ft) {
  const HeadingBandSample* nearest = nullptr;
  for (const HeadingBandSample& s : axis.heading_band) {
    if (!nearest || std::abs(s.p_ft - p_ft) < std::abs(nearest->p_ft - p_ft)) nearest = &s;
  }
  if (!nearest || std::abs(nearest->p_ft - p_ft) > 1.0) return NAN;
  return 0.5 * (nearest->heading_max_rad - nearest->heading_min_rad);
}

// The region of case `c` at τ = 0 (the target sampled on every speed block), and the
// solver options of one snapshot.
VvCaptureRegion Initial(const GridCase& c) {
  const VvGame game = ChapterSixGame();
  CaptureTarget target;
  target.contour = game.target;
  target.boresight_tolerance_rad = c.delta_deg * kDeg;
  VvCaptureGridSpec spec;
  spec.position_heading.x_nodes = c.x_nodes;
  spec.position_heading.y_nodes = c.y_nodes;
  spec.position_heading.psi_nodes = c.psi_nodes;
  spec.pursuer_speed_nodes = c.vp_nodes;
  spec.evader_speed_nodes = c.ve_nodes;
  VvCaptureRegion region(game, target, spec.MakeGrid(game));
  region.values = region.grid.Sample([&target](const levelset::Grid::Point& x) {
    return target.Evaluate(x[levelset::kVvX], x[levelset::kVvY], x[levelset::kVvPsi]);
  });
  return region;
}

levelset::LevelSetOptions SnapshotSolver() {
  levelset::LevelSetOptions solver;
  solver.horizon = kSnapshotS;
  solver.convergence = levelset::ConvergenceCriterion::kNone;  // the growth is what is measured
  return solver;
}

// Solves case `c` to `horizon_s`, a CSV row per snapshot; returns the region at the end.
VvCaptureRegion Run(const GridCase& c, double horizon_s, std::ofstream& csv) {
  const VvGame game = ChapterSixGame();
  VvCaptureRegion region = Initial(c);
  const levelset::LevelSetOptions solver = SnapshotSolver();
  const levelset::VvGameHamiltonian hamiltonian(game);
  long steps = 0;
  const auto start = std::chrono::steady_clock::now();
  for (double tau = kSnapshotS; tau <= horizon_s + 1e-9; tau += kSnapshotS) {
    // Continues from the values of the previous snapshot (level_set_solver.h).
    const levelset::LevelSetSummary s =
        levelset::SolveReachableTube(region.grid, hamiltonian, solver, RunContext{}, &region.values);
    steps += s.steps;
    region.summary = s;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const CaptureRegion slice = region.SliceAtSpeeds(game.pursuer_speed_tf_ft_s, game.evader_speed_tf_ft_s);
    const PAxisCapture a = PAxisInterval(slice);
    char line[512];
    std::snprintf(line, sizeof line, "%s,%d,%d,%d,%d,%d,%.1f,%zu,%.1f,%ld,%.1f,%.2f,%.2f,%d,%d,%.5f,%.6g\n",
                  c.axis.c_str(), c.x_nodes, c.y_nodes, c.psi_nodes, c.vp_nodes, c.ve_nodes, c.delta_deg,
                  region.grid.size(), tau, steps, seconds, a.found ? a.rear_p_ft : NAN, a.found ? a.front_p_ft : NAN,
                  a.rear_at_grid_edge ? 1 : 0, a.front_at_grid_edge ? 1 : 0, BandHalfWidthAt(a, kBandPFt) / kDeg,
                  slice.CaptureVolume());
    csv << line << std::flush;
    std::printf("%s", line);
    std::fflush(stdout);
  }
  return region;
}

// Item 5a: start states inside and outside the slice at (850, 780) ft/s of the base grid's
// τ = 40 s region, played forward for 40 s (the reach set's meaning: capture within τ).
int Validate(const std::string& path, int samples) {
  std::ofstream solve_csv(path + ".region.csv");
  const VvCaptureRegion region = Run(GridCase{"base"}, 40.0, solve_csv);
  const VvGame& game = region.game;
  const double vp = game.pursuer_speed_tf_ft_s, ve = game.evader_speed_tf_ft_s;
  std::mt19937_64 rng(20261222);
  // Inside the (X, Y, ψ) box by a cell: no start on an extrapolated edge.
  std::uniform_real_distribution<double> ux(-8600, -1400), uy(-5600, 5600), upsi(-85 * kDeg, 85 * kDeg);
  EngagementOptions opt;
  opt.horizon_s = 40.0;
  opt.step_s = 0.01;
  opt.sample_spacing_s = 40.0;
  std::ofstream csv(path);
  csv << "x_ft,y_ft,psi_rad,value_ft,inside,near_boundary,role_strategy,opponent,status,outcome,capture_time_s\n";
  int inside_n = 0, outside_n = 0, agree = 0, disagree = 0, disagree_near = 0, left_model = 0;
  while (inside_n + outside_n < samples) {
    const EBodyState s{ux(rng), uy(rng), upsi(rng)};
    const double v = region.ValueAt(s.x_ft, s.y_ft, s.psi_rad, vp, ve);
    const bool inside = v <= 0.0;
    if (inside ? inside_n >= samples / 2 : outside_n >= samples - samples / 2) continue;
    (inside ? inside_n : outside_n)++;
    const bool near = region.NearBoundary(s.x_ft, s.y_ft, s.psi_rad, vp, ve, 2);
    for (Strategy other : kAllStrategies) {
      opt.pursuer = inside ? Strategy::kOptimal : other;
      opt.evader = inside ? other : Strategy::kOptimal;
      const EngagementResult r = SimulateVvEngagement(game, region.target, &region, s, vp, ve, opt, RunContext{});
      const bool in_model = r.status == Status::kOk;
      if (!in_model) {
        ++left_model;
      } else if (r.captured == inside) {
        ++agree;
      } else {
        ++disagree;
        if (near) ++disagree_near;
      }
      char line[320];
      std::snprintf(line, sizeof line, "%.1f,%.1f,%.5f,%.3f,%d,%d,%s,%s,%s,%s,%.3f\n", s.x_ft, s.y_ft, s.psi_rad, v,
                    inside ? 1 : 0, near ? 1 : 0, inside ? "pursuer_optimal" : "evader_optimal",
                    StrategyToString(other), StatusToString(r.status), r.captured ? "captured" : "escaped",
                    r.captured ? r.capture_time_s : 0.0);
      csv << line;
    }
  }
  std::printf("states: %d inside, %d outside; runs in the model: %d agree, %d disagree (%d of them within two "
              "cells of the boundary); runs that left the speed box: %d\n",
              inside_n, outside_n, agree, disagree, disagree_near, left_model);
  return disagree == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s study|long|validate OUT.csv [quick|N]\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1], path = argv[2];
  if (mode == "validate") return Validate(path, argc > 3 ? std::atoi(argv[3]) : 100);
  std::ofstream csv(path);
  csv << "axis,x_nodes,y_nodes,psi_nodes,vp_nodes,ve_nodes,delta_deg,nodes,tau_s,steps,seconds,rear_p_ft,"
         "front_p_ft,rear_at_edge,front_at_edge,band_half_width_deg_at_p0,slice_volume_ft2_rad\n";
  if (mode == "long") {
    Run(GridCase{"base"}, 80.0, csv);
    return 0;
  }
  if (mode != "study") {
    std::fprintf(stderr, "unknown mode %s\n", mode.c_str());
    return 2;
  }
  const bool quick = argc > 3 && std::string(argv[3]) == "quick";
  std::vector<GridCase> cases;
  const GridCase base{"base"};
  cases.push_back(base);
  auto vary = [&](const std::string& axis, auto change) {
    GridCase c = base;
    c.axis = axis;
    change(c);
    cases.push_back(c);
  };
  vary("xy", [](GridCase& c) { c.x_nodes = 31, c.y_nodes = 46; });  // 267 ft cells (400 ft)
  vary("psi", [](GridCase& c) { c.psi_nodes = 55; });                 // 3.33° (5°)
  if (!quick) {
    vary("xy", [](GridCase& c) { c.x_nodes = 15, c.y_nodes = 22; });  // 571 ft
    vary("psi", [](GridCase& c) { c.psi_nodes = 25; });               // 7.5°
    vary("vp", [](GridCase& c) { c.vp_nodes = 7; });                  // 97 ft/s (145)
    vary("vp", [](GridCase& c) { c.vp_nodes = 9; });                  // 73 ft/s
    vary("ve", [](GridCase& c) { c.ve_nodes = 7; });
    vary("ve", [](GridCase& c) { c.ve_nodes = 9; });
    vary("delta", [](GridCase& c) { c.delta_deg = 5.0; });
    vary("delta", [](GridCase& c) { c.delta_deg = 10.0; });
  }
  for (const GridCase& c : cases) Run(c, quick ? 20.0 : 40.0, csv);
  return 0;
}
