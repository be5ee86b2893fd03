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
//   vv_convergence study OUT.csv           the standard list (base, XY and ψ refined and
//                                          coarsened, 7 nodes on each speed axis, δ = 5°), τ = 40 s
//   vv_convergence long OUT.csv [CASE]     the base grid (or CASE) to τ = 80 s (the growth with τ)
//   vv_convergence windows OUT.csv         the base spacing on a narrowed ψ range and Y window,
//                                          and on a wider box
//   vv_convergence cases OUT.csv NAME…     the named cases of Cases() (vp9, ve9, delta10, …)
//   vv_convergence validate OUT.csv [N] [TAU] [CASE] [COARSER]
//                                          N start states (default 100) inside and outside the
//                                          slice at (850, 780) ft/s of the base grid (or CASE)
//                                          at τ = TAU (default 40 s), played forward for TAU
//                                          (SimulateVvEngagement): inside, P's optimal feedback
//                                          against every E strategy; outside, E's against every
//                                          P strategy (item 5a); and the VV partition's
//                                          crossings against the 5-D set (item 5b). With
//                                          COARSER, draws within the two grids' uncertainty
//                                          band are set apart (Validate's comment)
//   vv_convergence probe CASE TAU X Y PSI  one start state (ft, ft, rad) at (850, 780) ft/s: its
//                                          value on CASE at τ = TAU, and every pursuer strategy
//                                          flown against every evader strategy for TAU
//   vv_convergence respond TAU X Y PSI [W] P's hard left turn from that state against every
//                                          evader schedule of one to three constant segments
//                                          over five turn levels, or of four bang-bang ones,
//                                          switching on a 0.1 s grid in the first W s (default
//                                          5); no grid
// With PKB_VV_REGION_CACHE=DIR, validate and probe keep each solved region's values in DIR
// (NAME_TAU.f64, raw float64) and read them back instead of solving the same case again.
// Deterministic: the solver is bit-identical for any thread count; fixed seeds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "pkbarrier/capture/engagement.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/levelset/vv_game_hamiltonian.h"
#include "pkbarrier/vv/partition.h"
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
  // The windows (the spacing kept: nodes scale with the range): |ψ| ≤ psi_half_deg and
  // |Y| ≤ y_half_ft; the defaults are the base grid's box.
  double psi_half_deg = 90.0, y_half_ft = 6000.0;
  double x_min_ft = -9000.0, x_max_ft = -1000.0;
};

// Every case the study knows, by name: the base grid, refinements and coarsenings along
// one axis at a time (the cells in brackets; base: 400 ft, 5°, 145 ft/s per speed),
// δ, the windows (item 2: the base spacing on a smaller box) and the wide box (the base
// spacing on a larger one: X [−11000, 1000], |Y| ≤ 8000 ft, |ψ| ≤ 120°).
std::vector<std::pair<std::string, GridCase>> Cases() {
  std::vector<std::pair<std::string, GridCase>> out;
  auto add = [&](const std::string& name, const std::string& axis, auto change) {
    GridCase c;
    c.axis = axis;
    change(c);
    out.emplace_back(name, c);
  };
  add("base", "base", [](GridCase&) {});
  add("xy_fine", "xy", [](GridCase& c) { c.x_nodes = 31, c.y_nodes = 46; });  // 267 ft
  add("psi_fine", "psi", [](GridCase& c) { c.psi_nodes = 55; });               // 3.33°
  add("xy_coarse", "xy", [](GridCase& c) { c.x_nodes = 15, c.y_nodes = 22; });  // 571 ft
  add("psi_coarse", "psi", [](GridCase& c) { c.psi_nodes = 25; });              // 7.5°
  add("vp7", "vp", [](GridCase& c) { c.vp_nodes = 7; });                       // 97 ft/s
  add("vp9", "vp", [](GridCase& c) { c.vp_nodes = 9; });                       // 73 ft/s
  add("ve7", "ve", [](GridCase& c) { c.ve_nodes = 7; });
  add("ve9", "ve", [](GridCase& c) { c.ve_nodes = 9; });
  add("delta5", "delta", [](GridCase& c) { c.delta_deg = 5.0; });
  add("delta10", "delta", [](GridCase& c) { c.delta_deg = 10.0; });
  // The refinements that moved the rear bound most, together: ψ 3.33°, 7 × 7 speeds.
  add("psi_fine_speeds7", "combined", [](GridCase& c) { c.psi_nodes = 55, c.vp_nodes = 7, c.ve_nodes = 7; });
  // The validation grid (item 5a): (X, Y) at 267 ft and ψ at 2°, finer than every study
  // grid along both axes at once (3.2 M nodes), to resolve the states within two cells of
  // the default grid's boundary.
  add("xy_psi_fine", "combined", [](GridCase& c) { c.x_nodes = 31, c.y_nodes = 46, c.psi_nodes = 91; });
  add("xy_psi_finer", "combined", [](GridCase& c) { c.x_nodes = 41, c.y_nodes = 61, c.psi_nodes = 121; });
  // The short-horizon certificate (docs/VV_CONVERGENCE.md §(a)): 133 ft and 1°, 25 M nodes,
  // affordable for a few seconds of τ only.
  add("xy_psi_finest", "combined", [](GridCase& c) { c.x_nodes = 61, c.y_nodes = 91, c.psi_nodes = 181; });
  add("psi_window", "psi_window", [](GridCase& c) { c.psi_half_deg = 60.0, c.psi_nodes = 25; });
  add("y_window", "y_window", [](GridCase& c) { c.y_half_ft = 4800.0, c.y_nodes = 25; });
  add("wide_box", "wide_box", [](GridCase& c) {
    c.x_min_ft = -11000.0, c.x_max_ft = 1000.0, c.x_nodes = 31;
    c.y_half_ft = 8000.0, c.y_nodes = 41;
    c.psi_half_deg = 120.0, c.psi_nodes = 49;
  });
  return out;
}

// The band half-width (rad) at the X node nearest p = kBandPFt, NaN when there is none.
double BandHalfWidthAt(const PAxisCapture& axis, double p_ft) {
  const HeadingBandSample* nearest = nullptr;
  for (const HeadingBandSample& s : axis.heading_band) {
    if (!nearest || std::abs(s.p_ft - p_ft) < std::abs(nearest->p_ft - p_ft)) nearest = &s;
  }
  if (!nearest || std::abs(nearest->p_ft - p_ft) > 1.0) return NAN;
  return 0.5 * (nearest->heading_max_rad - nearest->heading_min_rad);
}

// The study's target: the chapter VI game's P_K contour with boresight tolerance δ.
CaptureTarget StudyTarget(const VvGame& game, double delta_deg) {
  CaptureTarget target;
  target.contour = game.target;
  target.boresight_tolerance_rad = delta_deg * kDeg;
  return target;
}

// The engagements of validate and probe: tau_s long, 0.01 s steps, first and last state only.
EngagementOptions ForwardRunOptions(double tau_s) {
  EngagementOptions opt;
  opt.horizon_s = tau_s;
  opt.step_s = 0.01;
  opt.sample_spacing_s = tau_s;
  return opt;
}

// The region of case `c` at τ = 0 (the target sampled on every speed block), and the
// solver options of one snapshot.
VvCaptureRegion Initial(const GridCase& c) {
  const VvGame game = ChapterSixGame();
  const CaptureTarget target = StudyTarget(game, c.delta_deg);
  VvCaptureGridSpec spec;
  spec.position_heading.x_nodes = c.x_nodes;
  spec.position_heading.y_nodes = c.y_nodes;
  spec.position_heading.psi_nodes = c.psi_nodes;
  spec.position_heading.psi_min_rad = -c.psi_half_deg * kDeg;
  spec.position_heading.psi_max_rad = c.psi_half_deg * kDeg;
  spec.position_heading.x_min_ft = c.x_min_ft;
  spec.position_heading.x_max_ft = c.x_max_ft;
  spec.position_heading.y_min_ft = -c.y_half_ft;
  spec.position_heading.y_max_ft = c.y_half_ft;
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
  levelset::LevelSetOptions solver = SnapshotSolver();
  const levelset::VvGameHamiltonian hamiltonian(game);
  long steps = 0;
  const auto start = std::chrono::steady_clock::now();
  for (double tau = 0.0; tau < horizon_s - 1e-9;) {
    // A snapshot every kSnapshotS, the last one at horizon_s.
    solver.horizon = std::min(kSnapshotS, horizon_s - tau);
    tau += solver.horizon;
    // Continues from the values of the previous snapshot (level_set_solver.h).
    const levelset::LevelSetSummary s =
        levelset::SolveReachableTube(region.grid, hamiltonian, solver, RunContext{}, &region.values);
    steps += s.steps;
    region.summary = s;
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const CaptureRegion slice = region.SliceAtSpeeds(game.pursuer_speed_tf_ft_s, game.evader_speed_tf_ft_s);
    const PAxisCapture a = PAxisInterval(slice);
    char line[512];
    std::string edges;  // the faces of the 5-D grid the capture set reaches (";"-separated)
    static const char* const kAxes[] = {"vp", "ve", "x", "y", "psi"};
    for (const GridEdgeReach& e : CaptureSetAtGridEdges(region.grid, region.values)) {
      edges += std::string(edges.empty() ? "" : ";") + kAxes[e.axis] + (e.upper ? "_max" : "_min");
    }
    std::snprintf(line, sizeof line, "%s,%d,%d,%d,%d,%d,%.1f,%.0f,%.0f,%zu,%.1f,%ld,%.1f,%.2f,%.2f,%d,%d,%.5f,%.6g,%s\n",
                  c.axis.c_str(), c.x_nodes, c.y_nodes, c.psi_nodes, c.vp_nodes, c.ve_nodes, c.delta_deg,
                  c.psi_half_deg, c.y_half_ft,
                  region.grid.size(), tau, steps, seconds, a.found ? a.rear_p_ft : NAN, a.found ? a.front_p_ft : NAN,
                  a.rear_at_grid_edge ? 1 : 0, a.front_at_grid_edge ? 1 : 0, BandHalfWidthAt(a, kBandPFt) / kDeg,
                  slice.CaptureVolume(), edges.c_str());
    csv << line << std::flush;
    std::printf("%s", line);
    std::fflush(stdout);
  }
  return region;
}

// The region of case `c` at τ = tau_s: solved by Run (its snapshots written to `csv_path`,
// if not empty), or read back from $PKB_VV_REGION_CACHE/NAME_TAU.f64 when that holds exactly
// the values of an earlier solve of the same case (raw float64 in grid order; written after
// each solve when the variable is set; keyed by the case's name, so valid for one build of
// this tool's Cases()). A cache hit leaves `csv_path` untouched.
VvCaptureRegion SolvedRegion(const std::string& name, const GridCase& c, double tau_s, const std::string& csv_path) {
  const char* dir = std::getenv("PKB_VV_REGION_CACHE");
  char tau_text[32];
  std::snprintf(tau_text, sizeof tau_text, "%g", tau_s);
  const std::string file = dir ? std::string(dir) + "/" + name + "_" + tau_text + ".f64" : std::string();
  if (!file.empty()) {
    std::ifstream in(file, std::ios::binary);
    if (in) {
      VvCaptureRegion region = Initial(c);
      const auto bytes = static_cast<std::streamsize>(region.values.size() * sizeof(double));
      in.read(reinterpret_cast<char*>(region.values.data()), bytes);
      if (in.gcount() == bytes && in.peek() == std::char_traits<char>::eof()) {
        std::printf("read the values of %s at τ = %g s from the region cache\n", name.c_str(), tau_s);
        return region;
      }
    }
  }
  std::ofstream csv(csv_path.empty() ? "/dev/null" : csv_path);
  VvCaptureRegion region = Run(c, tau_s, csv);
  if (!file.empty()) {
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(region.values.data()),
              static_cast<std::streamsize>(region.values.size() * sizeof(double)));
  }
  return region;
}

// One start state against every strategy pair: what `validate` asks of a state, and more
// (a strategy other than optimal that captures against every E strategy, or escapes every P one).
int Probe(const std::string& name, const GridCase& c, double tau_s, const EBodyState& s) {
  const VvCaptureRegion region = SolvedRegion(name, c, tau_s, "");
  const VvGame& game = region.game;
  const double vp = game.pursuer_speed_tf_ft_s, ve = game.evader_speed_tf_ft_s;
  std::printf("%s (%zu nodes), τ = %g s: state (%.1f, %.1f, %.5f): V = %.3f ft\n", name.c_str(), region.grid.size(),
              tau_s, s.x_ft, s.y_ft, s.psi_rad, region.ValueAt(s.x_ft, s.y_ft, s.psi_rad, vp, ve));
  EngagementOptions opt = ForwardRunOptions(tau_s);
  std::printf("rows: pursuer, columns: evader (");
  for (Strategy e : kAllStrategies) std::printf("%s ", StrategyToString(e));
  std::printf("); C captured at t (s), e escaped, o left the speed box\n");
  for (Strategy p : kAllStrategies) {
    std::printf("  %-13s", StrategyToString(p));
    for (Strategy e : kAllStrategies) {
      opt.pursuer = p;
      opt.evader = e;
      const EngagementResult r = SimulateVvEngagement(game, region.target, &region, s, vp, ve, opt, RunContext{});
      if (r.status != Status::kOk) {
        std::printf("  o     ");
      } else if (r.captured) {
        std::printf("  C%5.2f", r.capture_time_s);
      } else {
        std::printf("  e     ");
      }
    }
    std::printf("\n");
  }
  return 0;
}

// E's best reply to P's hard left turn, searched directly (no grid). E flies a piecewise
// constant u_e = level × u_max(V_e), its switches on a 0.1 s grid within the first
// `switch_window_s`: (i) every schedule of one to three segments over the levels
// {−1, −½, 0, ½, 1} (partial turns keep more speed: D grows with |u|), and (ii) every
// bang-bang schedule (±1) of four segments. The 5-D dynamics (vv_game_hamiltonian.h Dynamics)
// by RK4 at 0.01 s for tau_s. Per schedule: captured (l ≤ 0), escaped, or left the speed box
// (MinSpeed … MaxSpeed); for the schedules not captured, the largest min-over-time of l.
int Respond(double tau_s, const EBodyState& s0, double switch_window_s) {
  const VvGame game = ChapterSixGame();
  const CaptureTarget target = StudyTarget(game, GridCase{}.delta_deg);  // the study's δ = 2°
  const levelset::VvGameHamiltonian hamiltonian(game);
  const double box[2][2] = {{game.pursuer.aircraft().MinSpeed(), game.pursuer.aircraft().MaxSpeed()},
                            {game.evader.aircraft().MinSpeed(), game.evader.aircraft().MaxSpeed()}};
  constexpr double kDt = 0.01, kSlotS = 0.1;
  const int slots = static_cast<int>(std::lround(switch_window_s / kSlotS));
  long schedules = 0, captured = 0, escaped = 0, left_box = 0;
  double best_margin = -INFINITY, latest_capture_s = 0.0;
  std::string best;
  // One schedule: levels[i] from switch slot starts[i] (starts[0] = 0) on.
  auto fly = [&](const std::vector<double>& levels, const std::vector<int>& starts) {
    ++schedules;
    std::array<double, 5> x{game.pursuer_speed_tf_ft_s, game.evader_speed_tf_ft_s, s0.x_ft, s0.y_ft, s0.psi_rad};
    double margin = INFINITY, t_end = 0.0;
    int outcome = 0;  // 0 escaped, 1 captured, 2 left the box
    std::size_t segment = 0;
    for (int k = 0; k * kDt < tau_s - 1e-12; ++k) {
      while (segment + 1 < starts.size() && k * kDt >= starts[segment + 1] * kSlotS - 1e-12) ++segment;
      const double up = game.pursuer.MaxTurnControl(x[levelset::kVvPursuerSpeed]);
      const double ue = levels[segment] * game.evader.MaxTurnControl(x[levelset::kVvEvaderSpeed]);
      auto f = [&](const std::array<double, 5>& y) { return hamiltonian.Dynamics(y.data(), up, ue); };
      std::array<double, 5> k1 = f(x), y, k2, k3, k4;
      for (int d = 0; d < 5; ++d) y[d] = x[d] + 0.5 * kDt * k1[d];
      k2 = f(y);
      for (int d = 0; d < 5; ++d) y[d] = x[d] + 0.5 * kDt * k2[d];
      k3 = f(y);
      for (int d = 0; d < 5; ++d) y[d] = x[d] + kDt * k3[d];
      k4 = f(y);
      for (int d = 0; d < 5; ++d) x[d] += kDt / 6.0 * (k1[d] + 2.0 * k2[d] + 2.0 * k3[d] + k4[d]);
      t_end = (k + 1) * kDt;
      const double l = target.Evaluate(x[levelset::kVvX], x[levelset::kVvY], x[levelset::kVvPsi]);
      margin = std::min(margin, l);
      if (l <= 0.0) {
        outcome = 1;
        break;
      }
      if (!(x[0] >= box[0][0] && x[0] <= box[0][1] && x[1] >= box[1][0] && x[1] <= box[1][1])) {
        outcome = 2;
        break;
      }
    }
    (outcome == 1 ? captured : outcome == 0 ? escaped : left_box)++;
    if (outcome == 1) latest_capture_s = std::max(latest_capture_s, t_end);
    if (levels.size() == 1 && std::abs(levels[0]) == 1.0) {  // SimulateVvEngagement's hard_left/right
      std::printf("E hard %s throughout: %s after %.2f s\n", levels[0] > 0 ? "left" : "right",
                  outcome == 1 ? "captured" : outcome == 0 ? "escaped" : "left the speed box", t_end);
    }
    if (outcome != 1 && margin > best_margin) {
      best_margin = margin;
      std::string text = outcome == 0 ? "escaped:" : "left the speed box:";
      for (std::size_t i = 0; i < levels.size(); ++i) {
        char part[64];
        std::snprintf(part, sizeof part, " %+.1f from %.1f s", levels[i], starts[i] * kSlotS);
        text += part;
      }
      best = text;
    }
  };
  const double kLevels[] = {-1.0, -0.5, 0.0, 0.5, 1.0};
  for (double l0 : kLevels) {
    fly({l0}, {0});
    for (double l1 : kLevels) {
      if (l1 == l0) continue;
      for (int a = 1; a < slots; ++a) {
        fly({l0, l1}, {0, a});
        for (double l2 : kLevels) {
          if (l2 == l1) continue;
          for (int b = a + 1; b < slots; ++b) fly({l0, l1, l2}, {0, a, b});
        }
      }
    }
  }
  for (double sign : {-1.0, 1.0}) {
    for (int a = 1; a < slots; ++a) {
      for (int b = a + 1; b < slots; ++b) {
        for (int c = b + 1; c < slots; ++c) fly({sign, -sign, sign, -sign}, {0, a, b, c});
      }
    }
  }
  std::printf("P hard left from (%.1f, %.1f, %.5f) for %g s, E's switches within %g s; %ld E schedules: %ld "
              "captured, %ld escaped, %ld left the speed box; the latest capture after %.2f s\n",
              s0.x_ft, s0.y_ft, s0.psi_rad, tau_s, switch_window_s, schedules, captured, escaped, left_box,
              latest_capture_s);
  if (!best.empty()) std::printf("widest uncaptured margin: min l = %.1f ft, %s\n", best_margin, best.c_str());
  return 0;
}

// Item 5a: start states inside and outside the slice at (850, 780) ft/s of the base grid's
// region at τ = tau_s, played forward for tau_s (the reach set's meaning: capture within τ).
// With `coarser` (a case one refinement below grid_case along every refined axis), each draw
// is labelled only where the two grids decide it: u = |V − V_coarser| / (r − 1), r the ratio
// of X cells, is the distance from V to the order-1 Richardson limit; a draw with |V| ≤ u is
// inside the slice's uncertainty band, neither inside nor outside the converged slice, and is
// written to OUT.undecided.csv and replaced by the next draw.
int Validate(const std::string& path, int samples, double tau_s, const std::string& name, const GridCase& grid_case,
             const std::pair<std::string, GridCase>* coarser) {
  const VvCaptureRegion region = SolvedRegion(name, grid_case, tau_s, path + ".region.csv");
  std::optional<VvCaptureRegion> coarse_region;
  double ratio = 0.0;
  std::ofstream undecided_csv;
  int undecided = 0;
  if (coarser) {
    coarse_region.emplace(SolvedRegion(coarser->first, coarser->second, tau_s, ""));
    ratio = static_cast<double>(grid_case.x_nodes - 1) / static_cast<double>(coarser->second.x_nodes - 1);
    undecided_csv.open(path + ".undecided.csv");
    undecided_csv << "x_ft,y_ft,psi_rad,value_ft,coarser_value_ft,band_ft\n";
  }
  const VvGame& game = region.game;
  const double vp = game.pursuer_speed_tf_ft_s, ve = game.evader_speed_tf_ft_s;
  std::mt19937_64 rng(20261222);
  // Inside the (X, Y, ψ) box by a cell: no start on an extrapolated edge.
  std::uniform_real_distribution<double> ux(-8600, -1400), uy(-5600, 5600), upsi(-85 * kDeg, 85 * kDeg);
  EngagementOptions opt = ForwardRunOptions(tau_s);
  std::ofstream csv(path);
  csv << "x_ft,y_ft,psi_rad,value_ft,inside,near_boundary,role_strategy,opponent,status,outcome,capture_time_s\n";
  std::ofstream traces(path + ".disagreements.csv");
  traces << "x0_ft,y0_ft,psi0_rad,opponent,t_s,x_ft,y_ft,psi_rad,vp_ft_s,ve_ft_s,value_ft,target_ft,"
            "pursuer_turn_rate_rad_s,evader_turn_rate_rad_s\n";
  int inside_n = 0, outside_n = 0, agree = 0, disagree = 0, disagree_near = 0, left_model = 0;
  while (inside_n + outside_n < samples) {
    const EBodyState s{ux(rng), uy(rng), upsi(rng)};
    const double v = region.ValueAt(s.x_ft, s.y_ft, s.psi_rad, vp, ve);
    if (coarse_region) {
      const double vc = coarse_region->ValueAt(s.x_ft, s.y_ft, s.psi_rad, vp, ve);
      const double band = std::abs(v - vc) / (ratio - 1.0);
      if (std::abs(v) <= band) {
        char row[160];
        std::snprintf(row, sizeof row, "%.1f,%.1f,%.5f,%.3f,%.3f,%.3f\n", s.x_ft, s.y_ft, s.psi_rad, v, vc, band);
        undecided_csv << row;
        ++undecided;
        continue;
      }
    }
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
      if (in_model && r.captured != inside) {
        // The run that disagrees, again with a sample every 0.05 s: its path, the value of
        // the 5-D set along it and the turn rates flown, for the write-up.
        EngagementOptions traced = opt;
        traced.sample_spacing_s = 0.05;
        const EngagementResult t = SimulateVvEngagement(game, region.target, &region, s, vp, ve, traced, RunContext{});
        for (const EngagementSample& e : t.samples) {
          const double along = region.InGrid(e.ebody.x_ft, e.ebody.y_ft, e.ebody.psi_rad, e.pursuer_speed_ft_s,
                                             e.evader_speed_ft_s)
                                   ? region.ValueAt(e.ebody.x_ft, e.ebody.y_ft, e.ebody.psi_rad,
                                                    e.pursuer_speed_ft_s, e.evader_speed_ft_s)
                                   : NAN;
          std::snprintf(line, sizeof line, "%.1f,%.1f,%.5f,%s,%.2f,%.1f,%.1f,%.5f,%.2f,%.2f,%.3f,%.3f,%.5f,%.5f\n",
                        s.x_ft, s.y_ft, s.psi_rad, StrategyToString(other), e.t_s, e.ebody.x_ft, e.ebody.y_ft,
                        e.ebody.psi_rad, e.pursuer_speed_ft_s, e.evader_speed_ft_s, along, e.target_function_ft,
                        e.pursuer_turn_rate_rad_s, e.evader_turn_rate_rad_s);
          traces << line;
        }
      }
    }
  }
  if (coarse_region) {
    std::printf("draws inside the uncertainty band of %s against %s, replaced: %d\n", name.c_str(),
                coarser->first.c_str(), undecided);
  }
  std::printf("states: %d inside, %d outside; runs in the model: %d agree, %d disagree (%d of them within two "
              "cells of the boundary); runs that left the speed box: %d\n",
              inside_n, outside_n, agree, disagree, disagree_near, left_model);
  // Item 5b: the VV partition's q = 0 crossings (each a point of the barrier, at its own
  // speeds) against the 5-D region: on or inside its boundary within the grid's resolution
  // (V ≤ 0, or a sign change within two cells). Crossings more than tau_s back lie outside
  // what the set at τ = tau_s can say; they are counted apart.
  const VvPartitionResult partition = ComputeVvPartition(game);
  std::ofstream crossings(path + ".crossings.csv");
  crossings << "p_ft,psi_rad,t_s,vp_ft_s,ve_ft_s,value_ft,near_boundary,verdict\n";
  int on = 0, off = 0, beyond = 0, outside_grid = 0;
  const double offset = region.target.POffsetFt();
  for (const VvCrossingPoint& c : partition.crossings) {
    const double x = c.p_ft - offset;
    std::string verdict;
    double v = NAN;
    bool near = false;
    if (c.t_s < -tau_s) {
      verdict = "beyond_horizon";
      ++beyond;
    } else if (!region.InGrid(x, 0.0, c.relative_heading_rad, c.pursuer_speed_ft_s, c.evader_speed_ft_s)) {
      verdict = "outside_grid";
      ++outside_grid;
    } else {
      v = region.ValueAt(x, 0.0, c.relative_heading_rad, c.pursuer_speed_ft_s, c.evader_speed_ft_s);
      near = region.NearBoundary(x, 0.0, c.relative_heading_rad, c.pursuer_speed_ft_s, c.evader_speed_ft_s, 2);
      verdict = v <= 0.0 || near ? "on_or_inside" : "outside";
      ++(v <= 0.0 || near ? on : off);
    }
    char line[256];
    std::snprintf(line, sizeof line, "%.2f,%.5f,%.3f,%.2f,%.2f,%.3f,%d,%s\n", c.p_ft, c.relative_heading_rad, c.t_s,
                  c.pursuer_speed_ft_s, c.evader_speed_ft_s, v, near ? 1 : 0, verdict.c_str());
    crossings << line;
  }
  std::printf("partition crossings: %d on or inside the level-set boundary (within two cells), %d outside, %d more "
              "than %g s back, %d outside the grid\n",
              on, off, beyond, tau_s, outside_grid);
  return disagree == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s study|long|windows|cases|validate OUT.csv [NAME…|N [TAU_S [CASE]]], or probe|respond "
                 "(see the header)\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1], path = argv[2];
  const auto all = Cases();
  const auto find_case = [&all](const std::string& name) -> const GridCase* {
    const auto it = std::find_if(all.begin(), all.end(), [&](const auto& c) { return c.first == name; });
    if (it == all.end()) {
      std::fprintf(stderr, "unknown case %s\n", name.c_str());
      return nullptr;
    }
    return &it->second;
  };
  if (mode == "validate") {
    // validate OUT.csv [N [TAU_S [CASE [COARSER_CASE]]]]: the base grid unless a case is named.
    const std::string name = argc > 5 ? argv[5] : "base";
    const GridCase* grid_case = find_case(name);
    if (!grid_case) return 2;
    std::optional<std::pair<std::string, GridCase>> coarser;
    if (argc > 6) {
      const GridCase* c = find_case(argv[6]);
      if (!c) return 2;
      coarser.emplace(argv[6], *c);
    }
    return Validate(path, argc > 3 ? std::atoi(argv[3]) : 100, argc > 4 ? std::atof(argv[4]) : 40.0, name,
                    *grid_case, coarser ? &*coarser : nullptr);
  }
  if (mode == "respond") {
    // respond TAU_S X_FT Y_FT PSI_RAD [SWITCH_WINDOW_S]
    if (argc < 6) {
      std::fprintf(stderr, "usage: %s respond TAU_S X_FT Y_FT PSI_RAD [SWITCH_WINDOW_S]\n", argv[0]);
      return 2;
    }
    return Respond(std::atof(argv[2]), EBodyState{std::atof(argv[3]), std::atof(argv[4]), std::atof(argv[5])},
                   argc > 6 ? std::atof(argv[6]) : 5.0);
  }
  if (mode == "probe") {
    // probe CASE TAU_S X_FT Y_FT PSI_RAD
    if (argc < 7) {
      std::fprintf(stderr, "usage: %s probe CASE TAU_S X_FT Y_FT PSI_RAD\n", argv[0]);
      return 2;
    }
    const GridCase* grid_case = find_case(path);
    if (!grid_case) return 2;
    return Probe(path, *grid_case, std::atof(argv[3]),
                 EBodyState{std::atof(argv[4]), std::atof(argv[5]), std::atof(argv[6])});
  }
  std::ofstream csv(path);
  csv << "axis,x_nodes,y_nodes,psi_nodes,vp_nodes,ve_nodes,delta_deg,psi_half_deg,y_half_ft,nodes,tau_s,steps,"
         "seconds,rear_p_ft,front_p_ft,rear_at_edge,front_at_edge,band_half_width_deg_at_p0,slice_volume_ft2_rad,"
         "edges_reached\n";
  if (mode == "long") {
    const GridCase* grid_case = find_case(argc > 3 ? argv[3] : "base");
    if (!grid_case) return 2;
    Run(*grid_case, 80.0, csv);
    return 0;
  }
  // The cases to run: `cases OUT.csv NAME…`, or the study's standard list.
  std::vector<std::string> names;
  if (mode == "cases") {
    for (int i = 3; i < argc; ++i) names.emplace_back(argv[i]);
  } else if (mode == "study") {
    names = {"base", "xy_fine", "psi_fine", "xy_coarse", "psi_coarse", "vp7", "ve7", "delta5"};
  } else if (mode == "windows") {
    names = {"psi_window", "y_window", "wide_box"};
  } else {
    std::fprintf(stderr, "unknown mode %s\n", mode.c_str());
    return 2;
  }
  for (const std::string& name : names) {
    const GridCase* grid_case = find_case(name);
    if (!grid_case) return 2;
    Run(*grid_case, 40.0, csv);
  }
  return 0;
}
