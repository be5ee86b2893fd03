// Reading and canonicalising the level-set kinds capture_region and simulate (contract v1,
// api/README.md). Internal to pkbarrier::api; called by request.cc and canonical.cc.
#ifndef PKBARRIER_API_SRC_CAPTURE_REQUEST_H_
#define PKBARRIER_API_SRC_CAPTURE_REQUEST_H_

#include <nlohmann/json.hpp>

#include "pkbarrier/api/request.h"
#include "request_reader.h"

namespace pkbarrier::api {

// The top-level keys the two kinds read (for the "not used by kind" notes of other kinds).
inline const char* const kCaptureRegionKeys[] = {"grid", "scheme", "horizon_s", "convergence", "probe", "slices", "output"};
inline const char* const kSimulateKeys[] = {"start", "strategies", "capture_region", "horizon_s", "step_s",
                                            "sample_spacing_s"};

void ReadCaptureRegion(request_reader::Object& top, const GameRequest& game, bool game_ok, CaptureRegionRequest* r);
void ReadSimulate(request_reader::Object& top, const GameRequest& game, bool game_ok, SimulateRequest* r);

nlohmann::json CanonicalCaptureComputation(const CaptureComputationRequest& c);
nlohmann::json CanonicalCaptureRegion(const CaptureRegionRequest& r);
nlohmann::json CanonicalSimulate(const SimulateRequest& r);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_SRC_CAPTURE_REQUEST_H_
