// The parts of the kinds that are one method for every game model: the end points, the
// trajectory list (the model supplies its integrator), a partition's inputs, and the
// level-set documents (the model supplies its value function and engagement). Internal to
// pkbarrier::api; reentrant.
#ifndef PKBARRIER_API_SRC_KINDS_H_
#define PKBARRIER_API_SRC_KINDS_H_

#include <functional>
#include <memory>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/game_model.h"
#include "pkbarrier/endpoints.h"

namespace pkbarrier::api {

// Kind endpoints: FindEndPoints on the model's terminal game (the VV end points are those
// of TerminalCvGame), the envelope and the optional loci.
Outcome RunEndpoints(const AnalysisRequest& r, const CvGame& game, const RunContext& run,
                     const AnalysisIntermediates& given, AnalysisIntermediates* produced, nlohmann::json* out);

// One integrated trajectory: its JSON (TrajectoryJson) and status.
struct IntegratedTrajectory {
  nlohmann::json document;
  Status status = Status::kOk;
};
// Integrates one trajectory backward from `end_point`.
using TrajectoryIntegrator =
    std::function<IntegratedTrajectory(const EndPoint& end_point, const BackwardOptions& options, const RunContext& run)>;

// Kind trajectories: the end points (by ν list or by selector) on `game`, each integrated by
// `integrate`; at most kMaxTrajectories, the rest counted in trajectories_omitted. Held to
// `limits`: the list stops, over budget, once its compact JSON passes the output budget (the
// CVODE steps of the work budget are the run's StepAllowance, `run.steps`: once it is
// spent the list stops as cancelled and RunAnalysis reports the over-budget).
Outcome RunTrajectoryList(const AnalysisRequest& r, const CvGame& game, const TrajectoryIntegrator& integrate,
                          const RunLimits& limits, const RunContext& run, nlohmann::json* out);

// A partition's inputs, the DAG made explicit: the dispersal result (from `given` when the
// cache had it, else find()), then — only when there is an x_DS — the band's end points
// (from `given`, else FindEndPoints on `game` in run.Within(0.4, 0.45)); what was used goes
// to `produced`. The partition itself then runs in run.Within(0.45, 1.0).
template <class Dispersal, class Find>
std::shared_ptr<const EndPointSet> PartitionInputs(const AnalysisIntermediates& given, AnalysisIntermediates* produced,
                                                   Find find, const CvGame& game, const std::vector<double>& band_nus,
                                                   const EndPointOptions& end_point_options, const RunContext& run,
                                                   std::shared_ptr<const Dispersal>* dispersal) {
  if (const auto* cached = std::get_if<std::shared_ptr<const Dispersal>>(&given.dispersal)) *dispersal = *cached;
  if (!*dispersal) *dispersal = std::make_shared<const Dispersal>(find());
  std::shared_ptr<const EndPointSet> end_points = given.end_points;
  if (!end_points && (*dispersal)->status == Status::kOk) {
    end_points = std::make_shared<const EndPointSet>(FindEndPoints(game, band_nus, end_point_options, run.Within(0.4, 0.45)));
  }
  if (produced) {
    if ((*dispersal)->status != Status::kCancelled) produced->dispersal = *dispersal;
    if (end_points && end_points->status != Status::kCancelled) produced->end_points = end_points;
  }
  return end_points;
}

// The level-set kinds on the model's value function and engagement. The solve is held to
// limits.max_level_set_steps (LevelSetOptions::max_steps lowered to it: the solver stops
// with a status, and the run is over budget), and a capture_region's isosurface to the
// output budget (checked on the mesh, before its JSON is built).
Outcome RunCaptureRegion(const AnalysisRequest& r, const GameModel& model, const RunLimits& limits,
                         const RunContext& run, const AnalysisIntermediates& given, AnalysisIntermediates* produced,
                         nlohmann::json* out);
Outcome RunSimulate(const AnalysisRequest& r, const GameModel& model, const RunLimits& limits, const RunContext& run,
                    const AnalysisIntermediates& given, AnalysisIntermediates* produced, nlohmann::json* out);

// The level-set output rounding (documented in api/README.md): values and positions to a
// thousandth of a foot, angles to a microradian — far below any grid's resolution, and it
// keeps the documents compact (nlohmann writes the shortest round-trip form of each double).
// Quanta as their inverses: round(v·k)/k is the double nearest the decimal, which prints short.
inline constexpr double kFtQuantum = 1e3;
inline constexpr double kRadQuantum = 1e6;
double Round(double v, double inverse_quantum);
// The faces of a grid that a capture set reaches (capture::CaptureSetAtGridEdges), each named
// as its axis's entry in `axis_names` (one per grid axis, in grid order) with "_min" or
// "_max": {"x", "y", "psi"} gives "x_min", …, "psi_max".
std::vector<std::string> GridEdgeNames(const std::vector<capture::GridEdgeReach>& edges,
                                       const std::vector<std::string>& axis_names);
// A grid axis {min, max, nodes, spacing, periodic}.
nlohmann::json AxisJson(const levelset::Grid& g, int d, double inverse_quantum);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_SRC_KINDS_H_
