// The request types' names and derived values (request.h).
#include "pkbarrier/api/request.h"

namespace pkbarrier::api {

const char* AnalysisKindToString(AnalysisKind kind) {
  switch (kind) {
    case AnalysisKind::kEndpoints: return "endpoints";
    case AnalysisKind::kTrajectories: return "trajectories";
    case AnalysisKind::kDispersal: return "dispersal";
    case AnalysisKind::kPartition: return "partition";
    case AnalysisKind::kCaptureRegion: return "capture_region";
    case AnalysisKind::kSimulate: return "simulate";
  }
  return "unknown";
}

bool StringToAnalysisKind(std::string_view name, AnalysisKind* kind) {
  for (AnalysisKind k : kAllAnalysisKinds) {
    if (name == AnalysisKindToString(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

bool IsLevelSetKind(AnalysisKind kind) { return kind == AnalysisKind::kCaptureRegion || kind == AnalysisKind::kSimulate; }

const char* VelocityModelToString(VelocityModel model) {
  return model == VelocityModel::kVariable ? "variable_velocity" : "constant_velocity";
}

bool StringToVelocityModel(std::string_view name, VelocityModel* model) {
  for (VelocityModel m : kAllVelocityModels) {
    if (name == VelocityModelToString(m)) {
      *model = m;
      return true;
    }
  }
  return false;
}

double TargetRequest::SemiMinorFt() const {
  return given_as_pk ? SemiMinorFromPk(contour_model, pk) : contour_semi_minor_ft;
}

}  // namespace pkbarrier::api
