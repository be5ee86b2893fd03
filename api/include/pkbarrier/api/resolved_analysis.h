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
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/dispersal.h"
#include "pkbarrier/endpoints.h"
#include "pkbarrier/vv/dispersal.h"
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

// Intermediate core results of the analysis DAG (endpoints → dispersal → partition;
// a value function → capture_region outputs and simulate), shared between analyses
// through the service's cache: one slot per kind of intermediate, holding the model's own
// core type. Immutable once made; shared_ptr so a cache and several readers share one copy.
template <class... T>
using OneOf = std::variant<std::monostate, std::shared_ptr<const T>...>;
using DispersalIntermediate = OneOf<DispersalResult, VvDispersalResult>;
using ValueFunctionIntermediate = OneOf<capture::CaptureRegion, capture::VvCaptureRegion>;

enum class IntermediateSlot { kEndPoints, kDispersal, kValueFunction };

struct AnalysisIntermediates {
  // Of kind endpoints, or a partition's band (with variable velocity: the end points of
  // TerminalCvGame, i.e. the VV end points at the game's end speeds).
  std::shared_ptr<const EndPointSet> end_points;
  // Of kind dispersal, or a partition's.
  DispersalIntermediate dispersal;
  // Of kind capture_region, or the one a simulate's optimal strategy uses.
  ValueFunctionIntermediate value_function;

  bool Has(IntermediateSlot slot) const;
  // Only `slot` of this (the others empty).
  AnalysisIntermediates Pick(IntermediateSlot slot) const;
  // Sets the slots `from` has.
  void MergeFrom(const AnalysisIntermediates& from);
  bool Empty() const;
  // An estimate of the memory the intermediates hold (their trajectories, end points and
  // values), bytes: for the cache's byte bound.
  std::size_t Bytes() const;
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
