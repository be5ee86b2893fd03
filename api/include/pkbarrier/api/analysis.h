// Running a validated analysis request and building its result document (contract v1,
// api/README.md).
#ifndef PKBARRIER_API_ANALYSIS_H_
#define PKBARRIER_API_ANALYSIS_H_

#include <memory>

#include <nlohmann/json.hpp>

#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/dispersal.h"
#include "pkbarrier/endpoints.h"
#include "pkbarrier/vv/dispersal.h"

#include "pkbarrier/run_context.h"
#include "pkbarrier/api/request.h"

namespace pkbarrier::api {

// Runs the core computation for `request` and returns the result document:
// {"schema_version", "code_version", "kind", "status", "message", "request" (canonical),
//  "game" (resolved), ...kind payload}. A numerical method without an answer is a
// result with status != "ok" and a message, never an exception.
//
// Throws InternalError (errors.h) when core throws std::invalid_argument (a request
// that passed validation violated a core precondition: a bug in validation) or when a
// non-finite number would be written. Callers map it to an internal error (CLI exit 3,
// HTTP 500); it is deliberately not a "solver_failure" result, which would blame the
// numerics for a bug and would be cached.
//
// Reentrant: it allocates its own integrators; `run` is borrowed for the call (its
// callbacks run on the calling thread). The returned document passed RequireFinite.
nlohmann::json RunAnalysis(const AnalysisRequest& request, const RunContext& run);

// Intermediate core results of the analysis DAG (endpoints → dispersal → partition),
// shared between analyses through the service's cache. Immutable once made; shared_ptr
// so a cache and several readers can hold one copy.
struct AnalysisIntermediates {
  std::shared_ptr<const DispersalResult> dispersal;  // of kind dispersal, or a partition's (CV)
  // The same with variable_velocity: another core type, so a CV result never stands in
  // for a VV one or the reverse (their cache keys differ by the model as well).
  std::shared_ptr<const VvDispersalResult> vv_dispersal;
  // Of kind endpoints, or a partition's band (with variable_velocity: the end points of
  // TerminalCvGame, i.e. the VV end points at the game's end speeds).
  std::shared_ptr<const EndPointSet> end_points;
  // The value function of kind capture_region, or the one a simulate's optimal strategy uses.
  std::shared_ptr<const capture::CaptureRegion> capture_region;
  // The same for the variable_velocity model: the 5-D value function.
  std::shared_ptr<const capture::VvCaptureRegion> vv_capture_region;

  bool Empty() const { return !dispersal && !vv_dispersal && !end_points && !capture_region && !vv_capture_region; }
};

// The requests whose results a partition depends on: its dispersal (same game, search
// and integration) and its band's end points (same game, ν = the band's ν list, default
// forward check). Their result hashes are the cache keys of the intermediates.
AnalysisRequest DispersalRequestFor(const AnalysisRequest& partition);
AnalysisRequest BandEndPointsRequestFor(const AnalysisRequest& partition);
// The capture_region request (same game and computation, default outputs) whose value
// function a simulate with an optimal strategy uses, or a capture_region with other outputs
// (slices, probes, values) renders: one value function per computation. With
// variable_velocity the value function does not depend on the start speeds (they are
// coordinates of its grid), so the request's speeds are set to the middle of its speed axes:
// every start speed on the same grid shares it.
AnalysisRequest CaptureRegionRequestFor(const AnalysisRequest& simulate_or_capture_region);

// RunAnalysis that takes the intermediates in `given` instead of computing them (they
// must be the results of the requests above, or of `request` itself for kinds endpoints
// and dispersal; or of CaptureRegionRequestFor for simulate, or of `request` itself for
// capture_region) and reports in `*produced` (may be null) the ones it used or computed.
// Same document as RunAnalysis, bit for bit.
nlohmann::json RunAnalysisWith(const AnalysisRequest& request, const RunContext& run,
                               const AnalysisIntermediates& given, AnalysisIntermediates* produced);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_ANALYSIS_H_
