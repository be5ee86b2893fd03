// The level-set capture region of the thesis's chapter V game against the backward-
// integration partition (issue 4): the convergence study, the cross-check of the p-axis
// interval and heading band, and the validation by closed-loop engagements. Writes CSV for
// docs/LEVELSET.md (tools/levelset_figure.py draws the figure).
//
//   capture_study convergence OUT.csv [quick|main|scale]   grids, δ, angle scale, ψ domain, scheme
//   capture_study band OUT.csv                  level-set band vs core ComputePartition
//   capture_study validate OUT.csv [N]          N sampled states (default 100), simulate
//   capture_study disputed OUT.csv              states between the two bands' edges, simulate
//   capture_study vv OUT.csv [nx ny npsi nvp nve]  the chapter VI game in 5-D (default grid:
//                                                VvCaptureGridSpec{}): time, memory, the slice at
//                                                (850, 780) ft/s vs the CV region at those speeds
//
// Everything is deterministic (fixed seeds; the solver is bit-identical for any thread count).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>
#include <sys/resource.h>
#include <vector>

#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/engagement.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/game.h"
#include "pkbarrier/partition.h"
#include "pkbarrier/vv/game.h"

namespace {

using namespace pkbarrier;
using namespace pkbarrier::capture;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// The chapter V game as the level-set kinds resolve it (api ResolveLevelSetGame).
levelset::CvGameParameters ChapterFive() { return LevelSetGame(ChapterFiveGame()); }

struct Config {
  std::string label;
  double x_min = -9000, x_max = -1000, dx = 200;
  double y_half = 6000, dy = 200;
  double psi_half_deg = 90, dpsi_deg = 1;  // psi_half_deg = 180: periodic
  double delta_deg = 2, scale_ft = 5000;
  levelset::SpatialScheme spatial = levelset::SpatialScheme::kWeno5;
  levelset::TimeScheme time = levelset::TimeScheme::kRk3;
};

struct Outcome {
  CaptureRegion region;
  PAxisCapture axis;
  double seconds = 0.0;
};

Outcome Solve(const Config& c) {
  CaptureTarget target;
  target.contour = ChapterFiveGame().target;
  target.boresight_tolerance_rad = c.delta_deg * kDeg;
  target.angle_scale_ft = c.scale_ft;
  CaptureGridSpec g;
  g.x_min_ft = c.x_min;
  g.x_max_ft = c.x_max;
  g.x_nodes = static_cast<int>(std::lround((c.x_max - c.x_min) / c.dx)) + 1;
  g.y_min_ft = -c.y_half;
  g.y_max_ft = c.y_half;
  g.y_nodes = static_cast<int>(std::lround(2 * c.y_half / c.dy)) + 1;
  if (c.psi_half_deg >= 180) {
    g.psi_periodic = true;
    g.psi_nodes = static_cast<int>(std::lround(360 / c.dpsi_deg));
  } else {
    g.psi_periodic = false;
    g.psi_min_rad = -c.psi_half_deg * kDeg;
    g.psi_max_rad = c.psi_half_deg * kDeg;
    g.psi_nodes = static_cast<int>(std::lround(2 * c.psi_half_deg / c.dpsi_deg)) + 1;
  }
  levelset::LevelSetOptions o;
  o.spatial = c.spatial;
  o.time = c.time;
  o.horizon = 40.0;
  o.convergence = levelset::ConvergenceCriterion::kZeroLevelSet;
  // Two seconds: the rear front creeps at well under a cell per second late in the solve,
  // and a 1 s window stopped some runs early (visible as a smaller set at a later stop).
  o.convergence_window = 2.0;
  const auto start = std::chrono::steady_clock::now();
  Outcome out{ComputeCaptureRegion(ChapterFive(), target, g, o, RunContext{}), {}, 0.0};
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.axis = PAxisInterval(out.region);
  return out;
}

double BandHalfWidthAt(const PAxisCapture& axis, double p) {
  double best = 0.0, distance = 1e300;
  for (const HeadingBandSample& s : axis.heading_band) {
    if (std::abs(s.p_ft - p) < distance) {
      distance = std::abs(s.p_ft - p);
      best = 0.5 * (s.heading_max_rad - s.heading_min_rad);
    }
  }
  return best;
}

long PeakRssKb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

// `set`: "quick" (the base grid only), "main" (δ, angle scale, ψ and space refinement, the
// ψ domain, the box, the scheme, at s = 5000 ft/rad), "scale" (the refinements again at
// larger angle scales, where the answer stops depending on s).
int Convergence(const std::string& path, const std::string& set) {
  std::vector<Config> configs;
  Config base;
  base.label = "base";
  if (set != "scale") configs.push_back(base);
  if (set == "scale") {
    for (double scale : {20000.0, 80000.0}) {
      const std::string tag = "_s" + std::to_string(static_cast<int>(scale / 1000)) + "k";
      Config c = base;
      c.scale_ft = scale;
      if (scale != 20000.0) {
        c.label = "base" + tag;
        configs.push_back(c);
      }
      c.label = "space_100ft" + tag;
      c.dx = c.dy = 100;
      configs.push_back(c);
      c = base;
      c.scale_ft = scale;
      c.dpsi_deg = 0.5;
      c.label = "psi_half_deg" + tag;
      configs.push_back(c);
      c.delta_deg = 1.0;
      c.label = "psi_half_deg_delta1" + tag;
      configs.push_back(c);
    }
  }
  if (set == "main") {
    for (double d : {3.0, 4.0}) {
      Config c = base;
      c.label = "delta" + std::to_string(static_cast<int>(d));
      c.delta_deg = d;
      configs.push_back(c);
    }
    for (double s : {1000.0, 20000.0}) {
      Config c = base;
      c.label = "scale" + std::to_string(static_cast<int>(s));
      c.scale_ft = s;
      configs.push_back(c);
    }
    {
      Config c = base;
      c.label = "psi_half_deg";
      c.dpsi_deg = 0.5;
      configs.push_back(c);
      c.label = "psi_half_deg_delta1";
      c.delta_deg = 1.0;
      configs.push_back(c);
    }
    {
      Config c = base;
      c.label = "space_100ft";
      c.dx = c.dy = 100;
      configs.push_back(c);
    }
    {
      Config c = base;
      c.label = "periodic_psi";
      c.psi_half_deg = 180;
      configs.push_back(c);
    }
    {
      Config c = base;
      c.label = "wide_domain";
      c.x_min = -11000;
      c.x_max = 1000;
      c.y_half = 8000;
      configs.push_back(c);
    }
    {
      Config c = base;
      c.label = "eno2_rk2";
      c.spatial = levelset::SpatialScheme::kEno2;
      c.time = levelset::TimeScheme::kRk2;
      configs.push_back(c);
    }
  }
  std::ofstream csv(path);
  csv << "label,x_nodes,y_nodes,psi_nodes,dx_ft,dpsi_deg,psi_half_deg,delta_deg,scale_ft,scheme,converged,"
         "converged_at_s,steps,rear_p_ft,front_p_ft,band_half_width_deg_at_p0,capture_volume_ft2_rad,seconds\n";
  for (const Config& c : configs) {
    const Outcome o = Solve(c);
    const levelset::Grid& g = o.region.grid;
    const std::string scheme = std::string(levelset::SpatialSchemeToString(c.spatial)) + "+" +
                               levelset::TimeSchemeToString(c.time);
    char line[512];
    std::snprintf(line, sizeof line, "%s,%d,%d,%d,%g,%g,%g,%g,%g,%s,%d,%.3f,%ld,%.1f,%.1f,%.2f,%.4g,%.1f\n",
                  c.label.c_str(), g.nodes(0), g.nodes(1), g.nodes(2), c.dx, c.dpsi_deg, c.psi_half_deg, c.delta_deg,
                  c.scale_ft, scheme.c_str(), o.region.summary.converged ? 1 : 0, o.region.summary.converged_at,
                  o.region.summary.steps, o.axis.found ? o.axis.rear_p_ft : std::nan(""),
                  o.axis.found ? o.axis.front_p_ft : std::nan(""), BandHalfWidthAt(o.axis, 0.0) / kDeg,
                  o.region.CaptureVolume(), o.seconds);
    csv << line;
    csv.flush();
    std::printf("%s", line);
    std::fflush(stdout);
  }
  std::printf("peak RSS %ld kB\n", PeakRssKb());
  return 0;
}

int Band(const std::string& path) {
  const PartitionResult partition = ComputePartition(ChapterFiveGame());
  const Outcome o = Solve(Config{});
  std::ofstream csv(path);
  csv << "source,p_ft,heading_min_deg,heading_max_deg\n";
  for (const HeadingBandBin& b : partition.band) {
    if (b.count == 0) continue;
    csv << "partition," << 0.5 * (b.p_min_ft + b.p_max_ft) << "," << b.heading_min_rad / kDeg << ","
        << b.heading_max_rad / kDeg << "\n";
  }
  for (const HeadingBandSample& s : o.axis.heading_band) {
    csv << "levelset," << s.p_ft << "," << s.heading_min_rad / kDeg << "," << s.heading_max_rad / kDeg << "\n";
  }
  csv << "interval_partition," << partition.rear_p_ft << ",," << "\n";
  csv << "interval_partition," << partition.front_p_ft << ",," << "\n";
  csv << "interval_levelset," << o.axis.rear_p_ft << ",," << "\n";
  csv << "interval_levelset," << o.axis.front_p_ft << ",," << "\n";
  // The p–q projection (Fig 10): the partition's polygon and the level set's min over ψ.
  std::string projection_path = path;
  projection_path.replace(projection_path.rfind(".csv"), 4, "_projection.csv");
  std::ofstream pq(projection_path);
  pq << "source,p_ft,q_ft,value_ft\n";
  for (const PqPoint& v : partition.projection) pq << "partition," << v.p_ft << "," << v.q_ft << ",\n";
  const Slice2d projection = Projection(o.region);
  for (std::size_t r = 0; r < projection.rows.size(); ++r) {
    for (std::size_t c = 0; c < projection.columns.size(); ++c) {
      pq << "levelset," << projection.columns[c] << "," << projection.rows[r] << ","
         << projection.value[r * projection.columns.size() + c] << "\n";
    }
  }
  std::printf("partition [%.1f, %.1f] (%s); level set [%.1f, %.1f] in %.1f s\n", partition.rear_p_ft,
              partition.front_p_ft, StatusToString(partition.status), o.axis.rear_p_ft, o.axis.front_p_ft, o.seconds);
  return 0;
}

int Validate(const std::string& path, int samples) {
  const Outcome o = Solve(Config{});
  const CaptureRegion& region = o.region;
  const levelset::CvGameParameters game = ChapterFive();
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> ux(-8800, -1200), uy(-5800, 5800), upsi(-85 * kDeg, 85 * kDeg);
  std::ofstream csv(path);
  csv << "x_ft,y_ft,psi_rad,value_ft,inside,near_boundary,role_strategy,opponent,outcome,capture_time_s\n";
  int inside_n = 0, outside_n = 0;
  int inside_all = 0, outside_all = 0, misses = 0, misses_near = 0;
  EngagementOptions opt;
  opt.horizon_s = 60.0;
  opt.step_s = 0.01;
  opt.sample_spacing_s = 60.0;
  // Half inside, half outside the computed region (uniform sampling alone would put ~90% outside).
  while (inside_n + outside_n < samples) {
    const EBodyState s{ux(rng), uy(rng), upsi(rng)};
    const double v = region.ValueAt(s.x_ft, s.y_ft, s.psi_rad);
    const bool inside = v <= 0.0;
    if (inside ? inside_n >= samples / 2 : outside_n >= samples - samples / 2) continue;
    (inside ? inside_n : outside_n)++;
    const bool near = region.NearBoundary(s.x_ft, s.y_ft, s.psi_rad, 2);
    bool all = true;
    for (Strategy other : kAllStrategies) {
      opt.pursuer = inside ? Strategy::kOptimal : other;
      opt.evader = inside ? other : Strategy::kOptimal;
      const EngagementResult r = SimulateEngagement(game, region.target, &region, s, opt, RunContext{});
      const bool expected = r.captured == inside;
      all = all && expected;
      char line[256];
      std::snprintf(line, sizeof line, "%.1f,%.1f,%.5f,%.3f,%d,%d,%s,%s,%s,%.3f\n", s.x_ft, s.y_ft, s.psi_rad, v,
                    inside ? 1 : 0, near ? 1 : 0, inside ? "pursuer_optimal" : "evader_optimal", StrategyToString(other),
                    r.captured ? "captured" : "escaped", r.captured ? r.capture_time_s : 0.0);
      csv << line;
    }
    if (all) {
      (inside ? inside_all : outside_all)++;
    } else {
      ++misses;
      if (near) ++misses_near;
    }
  }
  std::printf("region %.1f s; inside %d: captured against every E strategy %d; outside %d: escaped against every P "
              "strategy %d; states with a miss %d (within two cells of the boundary %d)\n",
              o.seconds, inside_n, inside_all, outside_n, outside_all, misses, misses_near);
  return misses == misses_near ? 0 : 1;
}

// Where the two bands disagree: states on q = 0 between the level-set band's edge and the
// partition's, played out with each side's optimal feedback against every strategy of the other.
int Disputed(const std::string& path) {
  const PartitionResult partition = ComputePartition(ChapterFiveGame());
  const Outcome o = Solve(Config{});
  const levelset::CvGameParameters game = ChapterFive();
  EngagementOptions opt;
  opt.horizon_s = 60.0;
  opt.step_s = 0.005;
  opt.sample_spacing_s = 60.0;
  std::ofstream csv(path);
  csv << "p_ft,psi_deg,levelset_edge_deg,partition_edge_deg,value_ft,pursuer,evader,outcome,capture_time_s\n";
  for (const HeadingBandBin& bin : partition.band) {
    if (bin.count == 0) continue;
    const double p = 0.5 * (bin.p_min_ft + bin.p_max_ft);
    const double ls_edge = BandHalfWidthAt(o.axis, p) / kDeg, part_edge = bin.heading_max_rad / kDeg;
    if (part_edge - ls_edge < 1.5) continue;  // within about a ψ cell: not disputed
    const double psi = 0.5 * (ls_edge + part_edge) * kDeg;
    const EBodyState s{p - o.region.target.POffsetFt(), 0.0, psi};
    for (int side = 0; side < 2; ++side) {
      for (Strategy other : kAllStrategies) {
        opt.pursuer = side == 0 ? Strategy::kOptimal : other;
        opt.evader = side == 0 ? other : Strategy::kOptimal;
        const EngagementResult r = SimulateEngagement(game, o.region.target, &o.region, s, opt, RunContext{});
        char line[256];
        std::snprintf(line, sizeof line, "%.1f,%.2f,%.2f,%.2f,%.2f,%s,%s,%s,%.3f\n", p, psi / kDeg, ls_edge, part_edge,
                      o.region.ValueAt(s.x_ft, s.y_ft, s.psi_rad), StrategyToString(opt.pursuer),
                      StrategyToString(opt.evader), r.captured ? "captured" : "escaped",
                      r.captured ? r.capture_time_s : 0.0);
        csv << line;
        std::printf("%s", line);
      }
    }
  }
  return 0;
}

}  // namespace

// The chapter VI game on a VvCaptureGridSpec (the default, or nx ny npsi nvp nve on the
// default ranges): solve time, peak RSS, and the (850, 780) ft/s slice against the CV region
// at those speeds on the same (X, Y, ψ) grid. One CSV row per region.
int VvStudy(const std::string& path, int argc, char** argv) {
  const VvGame game = ChapterSixGame();
  CaptureTarget target;
  target.contour = game.target;
  VvCaptureGridSpec spec;
  if (argc >= 8) {
    spec.position_heading.x_nodes = std::atoi(argv[3]);
    spec.position_heading.y_nodes = std::atoi(argv[4]);
    spec.position_heading.psi_nodes = std::atoi(argv[5]);
    spec.pursuer_speed_nodes = std::atoi(argv[6]);
    spec.evader_speed_nodes = std::atoi(argv[7]);
  }
  levelset::LevelSetOptions solver;
  solver.horizon = 40.0;
  solver.convergence = levelset::ConvergenceCriterion::kZeroLevelSet;
  solver.convergence_window = 2.0;
  const auto t0 = std::chrono::steady_clock::now();
  const VvCaptureRegion vv = ComputeVvCaptureRegion(game, target, spec, solver, RunContext{});
  const double vv_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const CaptureRegion slice = vv.SliceAtSpeeds(game.pursuer_speed_tf_ft_s, game.evader_speed_tf_ft_s);
  const auto t1 = std::chrono::steady_clock::now();
  const CaptureRegion cv =
      ComputeCaptureRegion(LevelSetGame(TerminalCvGame(game)), target, spec.position_heading, solver, RunContext{});
  const double cv_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  std::ofstream out(path);
  out << "region,nodes,seconds,steps,converged,t_reached,rear_p_ft,front_p_ft,volume_ft2_rad,peak_rss_mib\n";
  auto row = [&](const char* name, const CaptureRegion& r, std::size_t nodes, double seconds) {
    const PAxisCapture a = PAxisInterval(r);
    out << name << "," << nodes << "," << seconds << "," << r.summary.steps << "," << r.summary.converged << ","
        << r.summary.t_reached << "," << (a.found ? a.rear_p_ft : NAN) << "," << (a.found ? a.front_p_ft : NAN)
        << "," << r.CaptureVolume() << "," << static_cast<double>(usage.ru_maxrss) / 1024.0 << "\n";
    std::printf("%-9s nodes %zu  %.1f s  steps %ld  converged %d at %.2f  rear p %.1f ft  front p %.1f ft  "
                "volume %.4g ft^2 rad\n",
                name, nodes, seconds, r.summary.steps, r.summary.converged ? 1 : 0, r.summary.t_reached,
                a.found ? a.rear_p_ft : NAN, a.found ? a.front_p_ft : NAN, r.CaptureVolume());
  };
  row("vv_slice", slice, vv.grid.size(), vv_s);
  row("cv", cv, cv.grid.size(), cv_s);
  std::printf("peak RSS %.0f MiB; VV speed box Vp [%.1f, %.1f] x %d, Ve [%.1f, %.1f] x %d ft/s\n",
              static_cast<double>(usage.ru_maxrss) / 1024.0, vv.grid.axis(0).min, vv.grid.axis(0).max, vv.grid.nodes(0),
              vv.grid.axis(1).min, vv.grid.axis(1).max, vv.grid.nodes(1));
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s convergence|band|validate OUT.csv [quick|N]\n", argv[0]);
    return 2;
  }
  const std::string mode = argv[1], path = argv[2];
  if (mode == "convergence") return Convergence(path, argc > 3 ? argv[3] : "main");
  if (mode == "band") return Band(path);
  if (mode == "disputed") return Disputed(path);
  if (mode == "vv") return VvStudy(path, argc, argv);
  if (mode == "validate") return Validate(path, argc > 3 ? std::atoi(argv[3]) : 100);
  std::fprintf(stderr, "unknown mode %s\n", mode.c_str());
  return 2;
}
