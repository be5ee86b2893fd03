// Level-set solver benchmarks for issue 4's speed targets (bench/RESULTS.md records the
// figures). air3D "game of two identical cars" as in tests/core/levelset/merz_air3d_test.cc:
// v_a = v_b = 5, |a|, |b| ≤ 1, target the disk of radius 5, x ∈ [−6, 20], y ∈ [−10, 10],
// ψ ∈ [0, 2π) periodic, WENO5 + TVD-RK3, global Lax–Friedrichs, to τ = 2.8:
//   51×40×50 on 2 threads    ≤ 2 s
//   101×78×100 on 2 threads  ≤ 20 s
// Arguments: nx, ny, nψ, threads. Counter point_updates_per_s = nodes × RK stages × steps / wall s.
// BM_VvChapterSix: the 5-D variable-velocity game (levelset/vv_game_hamiltonian.h), the
// chapter VI F-4E pair, X [−9000, −1000] × Y ±6000 × ψ ±90° (extrapolated) × V_p × V_e over
// the validity boxes, δ = 2°, WENO5 + RK3, global LF, to τ = 2 (arguments nx, ny, nψ, nVp, nVe,
// threads).
// Run: build/bench/bench_levelset --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//      (add --benchmark_filter=BM_Air3d/51 to leave out the 60 s fine grid)
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>

#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/levelset/cv_game_hamiltonian.h"
#include "pkbarrier/levelset/level_set_solver.h"

namespace pkbarrier::levelset {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kAir3dHorizon = 2.8;

void BM_Air3d(benchmark::State& state) {
  const Grid grid({{-6.0, 20.0, static_cast<int>(state.range(0)), BoundaryKind::kExtrapolate},
                   {-10.0, 10.0, static_cast<int>(state.range(1)), BoundaryKind::kExtrapolate},
                   {0.0, 2.0 * kPi, static_cast<int>(state.range(2)), BoundaryKind::kPeriodic}});
  const CvGameHamiltonian h = CvGameHamiltonian::FromAir3d(Air3dParameters{});
  const std::vector<double> target =
      grid.Sample([](const Grid::Point& x) { return std::hypot(x[0], x[1]) - 5.0; });
  LevelSetOptions options;
  options.spatial = SpatialScheme::kWeno5;
  options.time = TimeScheme::kRk3;
  options.dissipation = Dissipation::kGlobal;
  options.horizon = kAir3dHorizon;
  options.threads = static_cast<int>(state.range(3));
  long steps = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::vector<double> v = target;
    state.ResumeTiming();
    const LevelSetSummary summary = SolveReachableTube(grid, h, options, RunContext{}, &v);
    steps = summary.steps;
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["steps"] = static_cast<double>(steps);
  // Each iteration does nodes × 3 stages × steps point updates.
  state.counters["point_updates_per_s"] = benchmark::Counter(
      static_cast<double>(grid.size()) * 3.0 * static_cast<double>(steps), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Air3d)
    ->Args({51, 40, 50, 2})
    ->Args({51, 40, 50, 1})
    ->Args({101, 78, 100, 2})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

void BM_VvChapterSix(benchmark::State& state) {
  const VvGame game = ChapterSixGame();
  capture::CaptureTarget target;
  target.contour = game.target;
  capture::VvCaptureGridSpec spec;
  spec.position_heading.x_nodes = static_cast<int>(state.range(0));
  spec.position_heading.y_nodes = static_cast<int>(state.range(1));
  spec.position_heading.psi_nodes = static_cast<int>(state.range(2));
  spec.pursuer_speed_nodes = static_cast<int>(state.range(3));
  spec.evader_speed_nodes = static_cast<int>(state.range(4));
  LevelSetOptions options;
  options.horizon = 2.0;
  options.threads = static_cast<int>(state.range(5));
  long steps = 0;
  std::size_t nodes = 0;
  for (auto _ : state) {
    const capture::VvCaptureRegion r = capture::ComputeVvCaptureRegion(game, target, spec, options, RunContext{});
    steps = r.summary.steps;
    nodes = r.grid.size();
    benchmark::DoNotOptimize(r.values.data());
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["point_updates_per_s"] = benchmark::Counter(
      static_cast<double>(nodes) * 3.0 * static_cast<double>(steps), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_VvChapterSix)->Args({21, 31, 36, 5, 5, 2})->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace pkbarrier::levelset

BENCHMARK_MAIN();
