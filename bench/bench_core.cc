// Core benchmarks for the speed targets (bench/RESULTS.md records the figures):
//   one 60 s backward trajectory at rtol 1e-10   ≤ 0.2 ms
//   a 200-ν end-point sweep                     ≤ 20 ms
//   the whole dispersal analysis                ≤ 50 ms
// Run: build/bench/bench_core --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "pkbarrier/dispersal.h"
#include "pkbarrier/endpoints.h"
#include "pkbarrier/partition.h"

namespace pkbarrier {
namespace {

// A trajectory with P and E switches: the chapter V end point at ν = −0.3, 60 s back.
void BM_BackwardTrajectory60s(benchmark::State& state) {
  const CvGame game = ChapterFiveGame();
  const EndPoint ep = EndPointsForNu(game, HalfPlane::kUpper, -0.3).at(0);
  BackwardOptions options;
  options.rtol = 1e-10;
  options.horizon_s = 60.0;
  options.sample_spacing_s = static_cast<double>(state.range(0)) / 1000.0;
  BackwardIntegrator integrator;
  long events = 0;
  for (auto _ : state) {
    const Trajectory tr = integrator.Integrate(game, ep.x, ep.lambda, ep.controls, options);
    events = static_cast<long>(tr.events.size());
    benchmark::DoNotOptimize(tr.samples.data());
  }
  state.counters["events"] = static_cast<double>(events);
}
BENCHMARK(BM_BackwardTrajectory60s)->Arg(0)->Arg(100)->Unit(benchmark::kMicrosecond);

void BM_EndPointSweep200(benchmark::State& state) {
  const CvGame game = ChapterFiveGame();
  std::vector<double> nus;
  for (int i = 0; i < 200; ++i) nus.push_back(-3.0 + 3.4 * i / 199.0);
  std::size_t points = 0;
  for (auto _ : state) {
    const EndPointSet set = FindEndPoints(game, nus);
    points = set.points.size();
    benchmark::DoNotOptimize(set.points.data());
  }
  state.counters["end_points"] = static_cast<double>(points);
}
BENCHMARK(BM_EndPointSweep200)->Unit(benchmark::kMillisecond);

void BM_DispersalAnalysis(benchmark::State& state) {
  const CvGame game = ChapterFiveGame();
  int trajectories = 0;
  for (auto _ : state) {
    const DispersalResult r = FindDispersalPoint(game);
    trajectories = r.trajectories_integrated;
    benchmark::DoNotOptimize(r.x_ds.p_ft);
  }
  state.counters["trajectories"] = trajectories;
}
BENCHMARK(BM_DispersalAnalysis)->Unit(benchmark::kMillisecond);

void BM_Partition(benchmark::State& state) {
  const CvGame game = ChapterFiveGame();
  for (auto _ : state) {
    const PartitionResult r = ComputePartition(game);
    benchmark::DoNotOptimize(r.rear_p_ft);
  }
}
BENCHMARK(BM_Partition)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pkbarrier

BENCHMARK_MAIN();
