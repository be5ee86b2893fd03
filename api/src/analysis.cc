// RunAnalysis: a resolved analysis → its kind's method on the resolved game model → the
// result document (contract v1, api/README.md).
#include "pkbarrier/api/analysis.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "pkbarrier/api/game_model.h"
#include "kinds.h"
#include "pkbarrier/api/errors.h"
#include "pkbarrier/api/json_output.h"
#include "pkbarrier/api/summary.h"
#include "pkbarrier/api/version.h"

namespace pkbarrier::api {

using nlohmann::json;

AnalysisResult RunAnalysis(const ResolvedAnalysis& analysis, const RunContext& run, const Budget& budget) {
  return RunAnalysisWith(analysis, run, AnalysisIntermediates{}, nullptr, budget);
}

AnalysisResult RunAnalysisWith(const ResolvedAnalysis& analysis, const RunContext& run,
                               const AnalysisIntermediates& given, AnalysisIntermediates* produced,
                               const Budget& budget) {
  const AnalysisRequest& r = analysis.request();
  const RunLimits limits = RunLimits::For(analysis, budget);
  const GameModel& model = analysis.model();
  AnalysisResult result;
  json& out = result.document;
  out["schema_version"] = kSchemaVersion;
  out["code_version"] = kCodeVersion;
  out["kind"] = AnalysisKindToString(r.kind);
  out["request"] = analysis.canonical();
  out["game"] = model.GameJson(r.kind, r.game);
  model.AddModelFields(&out);
  // The figures of merit, null until the kind finds them (summary.h).
  json start = nullptr;
  if (r.kind == AnalysisKind::kSimulate) {
    start = {{"x_ft", r.simulate.start.x_ft}, {"y_ft", r.simulate.start.y_ft}, {"psi_rad", r.simulate.start.psi_rad}};
    if (model.velocity_model() == VelocityModel::kVariable) {
      start["pursuer_speed_ft_s"] = r.game.pursuer.speed_ft_s;
      start["evader_speed_ft_s"] = r.game.evader.speed_ft_s;
    }
  }
  if (auto summary = EmptySummary(r.kind, start)) out["summary"] = std::move(*summary);
  // RunContext promises non-decreasing progress; some core calls restart it for inner
  // integrations (FindDispersalPoint's final trajectories), so forward only new maxima.
  double last_progress = 0.0;
  // The runtime guard of the work budget for every integrating kind: one allowance of
  // CVODE steps shared by all the run's integrations (core run_context.h StepAllowance).
  // Spent, core stops as if cancelled; the outcome is then the measured over-budget.
  StepAllowance steps(limits.max_integration_steps);
  RunContext monotone = run;
  monotone.steps = &steps;
  monotone.on_progress = [&run, &last_progress](double f) {
    if (!(f > last_progress)) return;
    last_progress = std::min(f, 1.0);
    run.Progress(last_progress);
  };
  Outcome outcome;
  try {
    switch (r.kind) {
      case AnalysisKind::kEndpoints:
        outcome = RunEndpoints(r, model.terminal_game(), monotone, given, produced, &out);
        break;
      case AnalysisKind::kTrajectories: outcome = model.Trajectories(r, limits, monotone, &out); break;
      case AnalysisKind::kDispersal: outcome = model.Dispersal(r, monotone, given, produced, &out); break;
      case AnalysisKind::kPartition: outcome = model.Partition(r, monotone, given, produced, &out); break;
      case AnalysisKind::kCaptureRegion:
        outcome = RunCaptureRegion(r, model, limits, monotone, given, produced, &out);
        break;
      case AnalysisKind::kSimulate: outcome = RunSimulate(r, model, limits, monotone, given, produced, &out); break;
    }
  } catch (const std::invalid_argument& e) {
    throw InternalError(std::string("core rejected a validated request (a validation bug): ") + e.what());
  }
  if (steps.Spent() && !outcome.over_budget) {
    const double taken = static_cast<double>(steps.taken());
    outcome = Outcome::Over(limits.Exceeded(
        Resource::kWork, limits.other_work_s + taken * limits.integration_step_s,
        FigureText(taken) + " CVODE steps, past the " + FigureText(limits.max_integration_steps) +
            " the budget leaves beside the predicted " + FigureText(limits.other_work_s) + " CPU-seconds of " +
            AnalysisKindToString(r.kind) + "'s other work (" + outcome.message + ")"));
  }
  result.status = outcome.status;
  result.message = std::move(outcome.message);
  result.over_budget = std::move(outcome.over_budget);
  out["status"] = StatusToString(result.status);
  out["message"] = result.message;
  RequireFinite(out);
  return result;
}

}  // namespace pkbarrier::api
