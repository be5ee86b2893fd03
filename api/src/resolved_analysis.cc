// ResolvedAnalysis and its dependencies (resolved_analysis.h).
#include "pkbarrier/api/resolved_analysis.h"

#include <atomic>
#include <utility>

#include "canonical.h"
#include "pkbarrier/api/game_model.h"
#include "pkbarrier/api/digest.h"
#include "pkbarrier/api/version.h"

namespace pkbarrier::api {
namespace {

std::atomic<std::uint64_t> resolutions{0};

template <class T>
std::shared_ptr<const ResolvedAnalysis> Derived(AnalysisRequest request, T model) {
  return std::make_shared<const ResolvedAnalysis>(std::move(request), std::move(model));
}

}  // namespace

void CountGameResolution() { resolutions.fetch_add(1, std::memory_order_relaxed); }
std::uint64_t GameResolutionCount() { return resolutions.load(std::memory_order_relaxed); }

ResolvedAnalysis::ResolvedAnalysis(AnalysisRequest request, std::shared_ptr<const GameModel> model)
    : request_(std::move(request)), model_(std::move(model)), canonical_(Canonicalize(request_)) {
  std::string key = canonical_.dump();
  key += "\nschema=";
  key += kSchemaVersion;
  key += "\ncode=";
  key += kCodeVersion;
  hash_ = Sha256Hex(key);
}

std::vector<Dependency> DependenciesOf(const ResolvedAnalysis& analysis) {
  const AnalysisRequest& r = analysis.request();
  std::vector<Dependency> out;
  switch (r.kind) {
    case AnalysisKind::kPartition: {
      AnalysisRequest dispersal;
      dispersal.kind = AnalysisKind::kDispersal;
      dispersal.game = r.game;
      dispersal.integration = r.integration;
      dispersal.search = r.search;
      out.push_back({Derived(std::move(dispersal), analysis.shared_model()), IntermediateSlot::kDispersal});
      AnalysisRequest band;
      band.kind = AnalysisKind::kEndpoints;
      band.game = r.game;
      band.endpoints.nu = r.band.nu;  // and core's forward check, as the partition's band uses
      out.push_back({Derived(std::move(band), analysis.shared_model()), IntermediateSlot::kEndPoints});
      break;
    }
    case AnalysisKind::kSimulate:
    case AnalysisKind::kCaptureRegion: {
      if (r.kind == AnalysisKind::kSimulate && !r.simulate.UsesValueFunction()) break;
      AnalysisRequest computation;
      computation.kind = AnalysisKind::kCaptureRegion;
      computation.game = r.game;
      computation.capture_region.computation =
          r.kind == AnalysisKind::kSimulate ? r.simulate.value_function : r.capture_region.computation;
      std::shared_ptr<const GameModel> model = analysis.shared_model();
      if (r.game.model == VelocityModel::kVariable) {
        // The 5-D value function does not depend on the start speeds (they are coordinates
        // of its grid): every start speed on one grid shares the one at the axes' middles.
        const capture::VvCaptureGridSpec& g = computation.capture_region.computation.grid;
        computation.game.pursuer.speed_ft_s = 0.5 * (g.pursuer_speed_min_ft_s + g.pursuer_speed_max_ft_s);
        computation.game.evader.speed_ft_s = 0.5 * (g.evader_speed_min_ft_s + g.evader_speed_max_ft_s);
        model = model->WithSpeeds(computation.game);
      }
      auto dependency = Derived(std::move(computation), std::move(model));
      // A capture_region with the default outputs is its own value function's request.
      if (dependency->hash() != analysis.hash()) out.push_back({std::move(dependency), IntermediateSlot::kValueFunction});
      break;
    }
    case AnalysisKind::kEndpoints:
    case AnalysisKind::kTrajectories:
    case AnalysisKind::kDispersal:
      break;
  }
  return out;
}

}  // namespace pkbarrier::api
