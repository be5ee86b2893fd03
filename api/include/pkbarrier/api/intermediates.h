// The intermediate core results of the analysis DAG (endpoints → dispersal → partition; a
// value function → capture_region outputs and simulate), which analyses share through the
// service's cache: one slot per kind of intermediate, each holding the game model's own core
// type. Immutable once made; shared_ptr so a cache and several readers share one copy (safe
// to read from any thread).
#ifndef PKBARRIER_API_INTERMEDIATES_H_
#define PKBARRIER_API_INTERMEDIATES_H_

#include <cstddef>
#include <memory>
#include <variant>

#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/dispersal.h"
#include "pkbarrier/endpoints.h"
#include "pkbarrier/vv/dispersal.h"

namespace pkbarrier::api {

template <class... T>
using OneOf = std::variant<std::monostate, std::shared_ptr<const T>...>;
using DispersalIntermediate = OneOf<DispersalResult, VvDispersalResult>;
using ValueFunctionIntermediate = OneOf<capture::CaptureRegion, capture::VvCaptureRegion>;

enum class IntermediateSlot { kEndPoints, kDispersal, kValueFunction };
// "end_points", "dispersal", "value_function" (the service's log names the slot it reused).
const char* IntermediateSlotToString(IntermediateSlot slot);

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

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_INTERMEDIATES_H_
