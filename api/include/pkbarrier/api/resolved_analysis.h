// A validated analysis request, resolved once: the request with every default filled in,
// its canonical form, its content hash and the resolved game (the game model: constant or
// variable velocity, behind one interface). Validation (validation.h) builds it; the
// server's operation carries it to the worker and the cache; the runner (analysis.h) reads
// it. Nothing downstream re-parses, re-canonicalises or re-resolves the request.
//
// Immutable once built and shared by std::shared_ptr<const ResolvedAnalysis>: safe to
// read from any thread.
#ifndef PKBARRIER_API_RESOLVED_ANALYSIS_H_
#define PKBARRIER_API_RESOLVED_ANALYSIS_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/intermediates.h"
#include "pkbarrier/api/request.h"

namespace pkbarrier::api {

class GameModel;  // api/src/game_model.h: the resolved game, one implementation per VelocityModel

class ResolvedAnalysis {
 public:
  // `request` must have passed validation; `model` is its resolved game. Computes the
  // canonical form and the hash.
  ResolvedAnalysis(AnalysisRequest request, std::shared_ptr<const GameModel> model);

  const AnalysisRequest& request() const { return request_; }
  AnalysisKind kind() const { return request_.kind; }
  // Every default filled in, keys sorted, only the fields that apply to the kind.
  // Re-reading it gives the same request; two requests that differ only in omitted
  // defaults have the same canonical form.
  const nlohmann::json& canonical() const { return canonical_; }
  // SHA-256 hex of the compact canonical form, the schema version and the code version:
  // the cache key and the result's identity.
  const std::string& hash() const { return hash_; }
  const GameModel& model() const { return *model_; }
  const std::shared_ptr<const GameModel>& shared_model() const { return model_; }

 private:
  AnalysisRequest request_;
  std::shared_ptr<const GameModel> model_;
  nlohmann::json canonical_;
  std::string hash_;
};

// One intermediate result a request depends on: its own resolved request (whose hash is
// the cache key of the intermediate) and the slot it fills.
struct Dependency {
  std::shared_ptr<const ResolvedAnalysis> analysis;
  IntermediateSlot slot = IntermediateSlot::kEndPoints;
};

// A partition's dispersal (same game, search and integration) and its band's end points
// (same game, ν = the band's ν list, core's forward check); a simulate's value function
// (the capture_region of the same game and computation, default outputs; with variable
// velocity at the middle of its speed axes, since the 5-D value function does not depend
// on the start speeds: every start speed on one grid shares it); a capture_region's value
// function, when its outputs are not the defaults. The game is not resolved again.
std::vector<Dependency> DependenciesOf(const ResolvedAnalysis& analysis);

// The number of games resolved since the process started (a game model built from a
// request): validation resolves each request once, and nothing else resolves. For tests
// that follow a request through the service. Thread-safe.
std::uint64_t GameResolutionCount();

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_RESOLVED_ANALYSIS_H_
