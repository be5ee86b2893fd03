// Variable-velocity benchmarks (issue 5; bench/RESULTS.md records the figures):
//   one 60 s VV backward trajectory at rtol 1e-10   ≤ 1 ms
// and, for scale, the whole VV dispersal analysis (the ν search of vv/dispersal.h).
// Run: build/bench/bench_vv --benchmark_repetitions=15 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "pkbarrier/endpoints.h"
#include "pkbarrier/vv/dispersal.h"

namespace pkbarrier {
namespace {

// The chapter VI end point at ν = −0.09: it stays inside the speed validity for the
// whole 60 s (bound and interior arcs for both players, corner-speed crossings).
void BM_VvBackwardTrajectory60s(benchmark::State& state) {
  const VvGame game = ChapterSixGame();
  const EndPoint ep = EndPointsForNu(TerminalCvGame(game), HalfPlane::kUpper, -0.09).at(0);
  VvBackwardOptions options;
  options.common.rtol = 1e-10;
  options.common.horizon_s = 60.0;
  options.common.sample_spacing_s = static_cast<double>(state.range(0)) / 1000.0;
  VvBackwardIntegrator integrator;
  const VvState x = ToVvState(ep.x, game.pursuer_speed_tf_ft_s, game.evader_speed_tf_ft_s);
  const VvCostate l = ToVvCostate(ep.lambda);
  long events = 0, steps = 0;
  bool full = true;
  for (auto _ : state) {
    const VvTrajectory tr = integrator.Integrate(game, x, l, ep.controls, options);
    events = static_cast<long>(tr.events.size());
    steps = tr.steps;
    full = full && tr.termination == Termination::kHorizon;
    benchmark::DoNotOptimize(tr.samples.data());
  }
  if (!full) state.SkipWithError("the trajectory did not reach the 60 s horizon");
  state.counters["events"] = static_cast<double>(events);
  state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_VvBackwardTrajectory60s)->Arg(0)->Arg(100)->Unit(benchmark::kMicrosecond);

void BM_VvDispersalAnalysis(benchmark::State& state) {
  const VvGame game = ChapterSixGame();
  int trajectories = 0;
  for (auto _ : state) {
    const VvDispersalResult r = FindVvDispersalPoint(game);
    trajectories = r.trajectories_integrated;
    benchmark::DoNotOptimize(r.p_ft);
  }
  state.counters["trajectories"] = trajectories;
}
BENCHMARK(BM_VvDispersalAnalysis)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pkbarrier

BENCHMARK_MAIN();
