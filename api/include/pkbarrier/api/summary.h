// Figures of merit (issue 15): the `summary` object of a result document and its scalar
// columns in a batch summary (api/README.md "Summary" defines every figure: the set, the
// slice, the units, how it is computed and at what resolution).
//
//   "summary": {"rear_p_ft", "front_p_ft", "heading_band_width_rad": [{"p_ft", "width_rad"}],
//               "heading_band_max_width_rad", "pq_area_ft2", "capture_volume_ft2_rad",
//               "x_ds_p_ft", "time_to_capture_s": [{"start": {...}, "t_s"}]}
//
// A figure the kind does not have is omitted; one it has but did not find (no capture, a
// status other than ok) is null (a list: empty). Kinds endpoints and trajectories have none
// and carry no summary.
//
// Pure functions of their arguments: safe from any thread.
#ifndef PKBARRIER_API_SUMMARY_H_
#define PKBARRIER_API_SUMMARY_H_

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/request.h"

namespace pkbarrier::api {

// The scalar figures, in the order of the batch summary's columns: the summary's own scalar
// fields, then "time_to_capture_s", the t_s of its first reference start (simulate: the
// run's own start).
const std::vector<std::string>& SummaryScalarFigures();

// Whether a document of `kind` has figure `name` (one of SummaryScalarFigures or the two lists).
bool KindHasFigure(AnalysisKind kind, const std::string& name);

// The summary of a `kind` document before anything was found: each of its figures null (a
// list empty; simulate's time_to_capture_s has its start with t_s null); nullopt when the
// kind has no figures. `start` (simulate): the run's start state, with the start speeds
// for variable_velocity.
std::optional<nlohmann::json> EmptySummary(AnalysisKind kind, const nlohmann::json& start = nullptr);

// The value of scalar figure `name` (SummaryScalarFigures) in `summary`: a number, or
// nullopt when it is null or absent.
std::optional<double> ScalarFigure(const nlohmann::json& summary, const std::string& name);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_SUMMARY_H_
