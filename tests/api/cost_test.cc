// The cost model and the budget (cost.h): what validation refuses before anything runs, and
// the runtime guard that ends a run whose real use passes its budget (issue 12).
#include "pkbarrier/api/cost.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/batch.h"
#include "pkbarrier/api/validation.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

const json kGame = {{"pursuer", {{"speed_ft_s", 850}}},
                    {"evader", {{"speed_ft_s", 780}}},
                    {"target", {{"pk", 5.0 / 9.0}}}};

std::shared_ptr<const ResolvedAnalysis> Valid(const json& doc) {
  auto r = ValidateAnalysisRequest(doc);
  if (!r) throw std::runtime_error("invalid test request: " + doc.dump());
  return r.value();
}

bool Names(const std::vector<std::string>& fields, const std::string& field) {
  for (const std::string& f : fields) {
    if (f == field) return true;
  }
  return false;
}

// The largest trajectories request the rules allow (issue 12: it ran 60 s, peaked at 3.7 GB
// and wrote a 361 MB result): 500 nu, horizon 3600 s, rtol 1e-13, max_steps 1e7, a +-1e6 ft box.
json LargestTrajectories(double sample_spacing_s) {
  return {{"kind", "trajectories"},
          {"game", kGame},
          {"nu", {{"min", -3}, {"max", 0.4}, {"count", 500}}},
          {"integration",
           {{"horizon_s", 3600}, {"rtol", 1e-13}, {"max_steps", 10000000}, {"sample_spacing_s", sample_spacing_s}}},
          {"stop", {{"box", {{"p_min_ft", -1e6}, {"p_max_ft", 1e6}, {"q_min_ft", -1e6}, {"q_max_ft", 1e6}}}}}};
}

TEST(CostModel, ACflOf1e300IsRefusedForItsPredictedTimeSteps) {
  const json doc = {{"kind", "capture_region"}, {"game", kGame}, {"scheme", {{"cfl", 1e-300}}}};
  ASSERT_TRUE(ValidateAnalysisRequest(doc)) << "valid by the field rules";
  const auto r = AdmitAnalysisRequest(doc, Budget{});
  ASSERT_FALSE(r);
  ASSERT_TRUE(r.error().over_budget);
  const OverBudget& o = *r.error().over_budget;
  EXPECT_EQ(o.resource, Resource::kWork);
  EXPECT_FALSE(o.measured);
  EXPECT_GT(o.figure, o.budget);
  EXPECT_EQ(o.fields.front(), "/scheme/cfl");
  EXPECT_NE(o.Detail().find("time steps"), std::string::npos) << o.Detail();
}

TEST(CostModel, TheLargestTrajectoriesRequestIsRefusedForItsResultSize) {
  // Spacing 0 (events only) and the finest spacing the sample rule allows.
  for (double spacing : {0.0, 29.0}) {
    const auto r = AdmitAnalysisRequest(LargestTrajectories(spacing), Budget{});
    ASSERT_FALSE(r) << spacing;
    ASSERT_TRUE(r.error().over_budget) << spacing;
    const OverBudget& o = *r.error().over_budget;
    EXPECT_EQ(o.resource, Resource::kOutput);
    // Measured: 361 MB (issue 12); the default budget is 64 MB.
    EXPECT_GT(o.figure, 100e6);
    EXPECT_TRUE(Names(o.fields, "/nu")) << o.Detail();
    EXPECT_TRUE(Names(o.fields, "/integration/horizon_s")) << o.Detail();
  }
  // A generous output budget leaves the memory to refuse it (422; measured peak: 3.7 GB).
  Budget b;
  b.max_output_bytes = 1e12;
  const auto r = AdmitAnalysisRequest(LargestTrajectories(29.0), b);
  ASSERT_FALSE(r);
  ASSERT_TRUE(r.error().over_budget);
  EXPECT_EQ(r.error().over_budget->resource, Resource::kMemory);
  EXPECT_GT(r.error().over_budget->figure, 2e9);
}

TEST(CostModel, EveryExampleIsAdmittedByTheDefaultBudget) {
  for (const char* name : {"chapter5_capture_region", "chapter5_dispersal", "chapter5_partition", "chapter5_simulate",
                           "chapter6_capture_region", "chapter6_dispersal", "chapter7_evader_2_5g"}) {
    std::ifstream in(std::string(PKB_SOURCE_DIR) + "/examples/" + name + ".json");
    ASSERT_TRUE(in) << name;
    std::stringstream body;
    body << in.rdbuf();
    const auto r = AdmitAnalysisRequest(body.str(), Limits{}, Budget{});
    EXPECT_TRUE(r) << name << ": " << (r ? "" : r.error().over_budget ? r.error().over_budget->Detail() : "invalid");
  }
}

// The design study's batches (examples/design_study.sh, docs/DESIGN_STUDY.md): each is valid
// and admitted whole by the default budgets, with the items of its sweep's product.
TEST(CostModel, EveryExampleBatchIsAdmittedByTheDefaultBudget) {
  // P's load limit 3:7:0.5 (9 values) x 3 P_K; the same x 2 evader limits; 3:7:1 (5) x 2.
  const std::pair<const char*, std::size_t> batches[] = {
      {"design_study_pk", 9 * 3}, {"design_study_evader", 9 * 2}, {"design_study_evader_levelset", 5 * 2}};
  for (const auto& [name, items] : batches) {
    std::ifstream in(std::string(PKB_SOURCE_DIR) + "/examples/" + name + ".batch.json");
    ASSERT_TRUE(in) << name;
    const json body = json::parse(in);
    const auto r = ValidateBatch(body, Budget{});
    ASSERT_TRUE(r) << name << ": " << (r.error().over_budget ? r.error().over_budget->Detail() : "invalid");
    EXPECT_EQ(r.value().size(), items) << name;
  }
}

TEST(CostModel, PredictionsGrowWithTheFieldsThatDriveThem) {
  json small = {{"kind", "endpoints"}, {"game", kGame}, {"nu", {{"min", -3}, {"max", 0.4}, {"count", 10}}}};
  json large = small;
  large["nu"]["count"] = 1000;
  const Cost a = EstimateCost(*Valid(small)), b = EstimateCost(*Valid(large));
  EXPECT_GT(b.output.value, 50.0 * a.output.value);
  EXPECT_GT(b.work.value, 50.0 * a.work.value);
  json coarse = {{"kind", "capture_region"}, {"game", kGame}};
  json fine = coarse;
  fine["scheme"] = {{"cfl", 0.05}};
  EXPECT_GT(EstimateCost(*Valid(fine)).work.value, 5.0 * EstimateCost(*Valid(coarse)).work.value);
}

// The runtime guard: RunAnalysis held to a budget the prediction passes (the server admits
// nothing like it; here the prediction is skipped) stops at the budget with a measured
// over-budget instead of running on.
TEST(RuntimeGuard, TrajectoriesStopAtTheWorkBudgetsCvodeSteps) {
  const json doc = {{"kind", "trajectories"}, {"game", kGame}, {"nu", {-0.05, -0.5}},
                    {"integration", {{"horizon_s", 600}, {"sample_spacing_s", 0}}}};
  Budget b;
  b.max_work_s = 1e-3;  // a few hundred CVODE steps
  const AnalysisResult r = RunAnalysis(*Valid(doc), {}, b);
  ASSERT_TRUE(r.over_budget);
  EXPECT_TRUE(r.over_budget->measured);
  EXPECT_EQ(r.over_budget->resource, Resource::kWork);
  EXPECT_NE(r.over_budget->basis.find("CVODE steps"), std::string::npos) << r.over_budget->basis;
  // Unlimited, the same request runs to its end.
  EXPECT_FALSE(RunAnalysis(*Valid(doc), {}, Budget::Unlimited()).over_budget);
}

// Dispersal and partition draw on the same allowance as a trajectory list (every
// integration of the run takes its CVODE steps from one StepAllowance), in both models.
TEST(RuntimeGuard, DispersalAndPartitionStopAtTheWorkBudgetsCvodeSteps) {
  for (const char* model : {"constant_velocity", "variable_velocity"}) {
    for (const char* kind : {"dispersal", "partition"}) {
      json game = kGame;
      game["model"] = model;
      const json doc = {{"kind", kind}, {"game", game}};
      const auto analysis = Valid(doc);
      // A budget that leaves 10 CVODE steps beside the predicted other work: one
      // integration of the search takes more.
      const RunLimits reference = RunLimits::For(*analysis, Budget{});
      ASSERT_GT(reference.integration_step_s, 0.0) << model << " " << kind;
      Budget b;
      b.max_work_s = reference.other_work_s + 10.5 * reference.integration_step_s;
      const RunLimits limits = RunLimits::For(*analysis, b);
      EXPECT_EQ(limits.max_integration_steps, 10.0) << model << " " << kind;
      const AnalysisResult r = RunAnalysis(*analysis, {}, b);
      ASSERT_TRUE(r.over_budget) << model << " " << kind << ": " << r.message;
      EXPECT_TRUE(r.over_budget->measured);
      EXPECT_EQ(r.over_budget->resource, Resource::kWork);
      EXPECT_GT(r.over_budget->figure, b.max_work_s) << model << " " << kind;
      EXPECT_NE(r.over_budget->basis.find("CVODE steps"), std::string::npos) << r.over_budget->basis;
      EXPECT_NE(r.over_budget->basis.find(kind), std::string::npos) << r.over_budget->basis;
    }
  }
  // With the default budget the same requests run to their answer (the chapter V x_DS).
  const AnalysisResult ok = RunAnalysis(*Valid({{"kind", "dispersal"}, {"game", kGame}}), {}, Budget{});
  EXPECT_FALSE(ok.over_budget);
  EXPECT_EQ(ok.status, Status::kOk) << ok.message;
}

TEST(RuntimeGuard, TrajectoriesStopAtTheOutputBudget) {
  const json doc = {{"kind", "trajectories"}, {"game", kGame}, {"nu", {-0.05, -0.5}},
                    {"integration", {{"horizon_s", 60}, {"sample_spacing_s", 0.01}}}};
  Budget b;
  b.max_output_bytes = 100e3;  // one trajectory of 6001 samples is ~1 MB
  const AnalysisResult r = RunAnalysis(*Valid(doc), {}, b);
  ASSERT_TRUE(r.over_budget);
  EXPECT_EQ(r.over_budget->resource, Resource::kOutput);
  EXPECT_GT(r.over_budget->figure, b.max_output_bytes);
}

TEST(RuntimeGuard, ALevelSetSolveStopsAtTheWorkBudgetsTimeSteps) {
  const json doc = {{"kind", "capture_region"},
                    {"game",
                     {{"pursuer", {{"speed_ft_s", 5}, {"turn_rate_rad_s", 1}}},
                      {"evader", {{"speed_ft_s", 5}, {"turn_rate_rad_s", 1}}},
                      {"target", {{"type", "circle"}, {"radius_ft", 5}}}}},
                    {"grid",
                     {{"x_ft", {{"min", -6}, {"max", 20}, {"nodes", 27}}},
                      {"y_ft", {{"min", -10}, {"max", 10}, {"nodes", 21}}},
                      {"psi_nodes", 24}}},
                    {"horizon_s", 2.8}};
  Budget b;
  b.max_work_s = 1e-4;  // a few time steps of this grid
  const AnalysisResult r = RunAnalysis(*Valid(doc), {}, b);
  ASSERT_TRUE(r.over_budget);
  EXPECT_EQ(r.over_budget->resource, Resource::kWork);
  EXPECT_NE(r.over_budget->basis.find("level-set time steps"), std::string::npos) << r.over_budget->basis;
  EXPECT_FALSE(RunAnalysis(*Valid(doc), {}, Budget{}).over_budget);
}

}  // namespace
}  // namespace pkbarrier::api
