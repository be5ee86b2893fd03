// The intermediates' slots (intermediates.h).
#include "pkbarrier/api/intermediates.h"

namespace pkbarrier::api {
namespace {

// The bytes a trajectory's samples and events hold.
template <class Trajectory>
std::size_t TrajectoryBytes(const Trajectory& t) {
  return t.samples.size() * sizeof(t.samples[0]) + t.events.size() * sizeof(t.events[0]);
}

}  // namespace

const char* IntermediateSlotToString(IntermediateSlot slot) {
  switch (slot) {
    case IntermediateSlot::kEndPoints: return "end_points";
    case IntermediateSlot::kDispersal: return "dispersal";
    case IntermediateSlot::kValueFunction: return "value_function";
  }
  return "unknown";
}

bool AnalysisIntermediates::Has(IntermediateSlot slot) const {
  switch (slot) {
    case IntermediateSlot::kEndPoints: return end_points != nullptr;
    case IntermediateSlot::kDispersal: return dispersal.index() != 0;
    case IntermediateSlot::kValueFunction: return value_function.index() != 0;
  }
  return false;
}

AnalysisIntermediates AnalysisIntermediates::Pick(IntermediateSlot slot) const {
  AnalysisIntermediates one;
  switch (slot) {
    case IntermediateSlot::kEndPoints: one.end_points = end_points; break;
    case IntermediateSlot::kDispersal: one.dispersal = dispersal; break;
    case IntermediateSlot::kValueFunction: one.value_function = value_function; break;
  }
  return one;
}

void AnalysisIntermediates::MergeFrom(const AnalysisIntermediates& from) {
  if (from.end_points) end_points = from.end_points;
  if (from.dispersal.index() != 0) dispersal = from.dispersal;
  if (from.value_function.index() != 0) value_function = from.value_function;
}

bool AnalysisIntermediates::Empty() const {
  return !Has(IntermediateSlot::kEndPoints) && !Has(IntermediateSlot::kDispersal) && !Has(IntermediateSlot::kValueFunction);
}

std::size_t AnalysisIntermediates::Bytes() const {
  std::size_t bytes = 0;
  if (const auto* d = std::get_if<std::shared_ptr<const DispersalResult>>(&dispersal)) {
    bytes += sizeof(DispersalResult) + (*d)->candidates.size() * sizeof(SingularArcCandidate) +
             TrajectoryBytes((*d)->trajectory) + TrajectoryBytes((*d)->mirror);
  }
  if (const auto* d = std::get_if<std::shared_ptr<const VvDispersalResult>>(&dispersal)) {
    bytes += sizeof(VvDispersalResult) + (*d)->candidates.size() * sizeof(VvDispersalCandidate) +
             (*d)->singular_arc.candidates.size() * sizeof(SingularArcCandidate) + TrajectoryBytes((*d)->trajectory) +
             TrajectoryBytes((*d)->mirror);
  }
  if (const auto* c = std::get_if<std::shared_ptr<const capture::CaptureRegion>>(&value_function)) {
    bytes += sizeof(capture::CaptureRegion) + (*c)->values.size() * sizeof(double);
  }
  if (const auto* c = std::get_if<std::shared_ptr<const capture::VvCaptureRegion>>(&value_function)) {
    bytes += sizeof(capture::VvCaptureRegion) + (*c)->values.size() * sizeof(double);
  }
  if (end_points) {
    bytes += sizeof(EndPointSet) + end_points->points.size() * sizeof(EndPoint) +
             end_points->nus_without_root.size() * sizeof(double);
  }
  return bytes;
}

}  // namespace pkbarrier::api
