// ExpandBatch / ValidateBatch / RenderBatch: the request logic and documents of batches.
#include "pkbarrier/api/batch.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace pkbarrier::api {
namespace {

using nlohmann::json;

json Endpoints() {
  return {{"kind", "endpoints"},
          {"game", {{"pursuer", {{"speed_ft_s", 850}}}, {"evader", {{"speed_ft_s", 780}}}}},
          {"nu", {{"min", -1}, {"max", 0.4}, {"count", 5}}}};
}

std::vector<std::string> Fields(const std::vector<Violation>& violations) {
  std::vector<std::string> fields;
  for (const Violation& v : violations) fields.push_back(v.field);
  return fields;
}

TEST(ExpandBatch, ItemsAreTakenAsTheyAre) {
  const json body = {{"items", {Endpoints(), json{{"kind", "nope"}}}}};
  const auto items = ExpandBatch(body);
  ASSERT_TRUE(items) << items.error().front().rule;
  ASSERT_EQ(items.value().size(), 2u);
  EXPECT_EQ(items.value()[0], Endpoints());
  EXPECT_EQ(items.value()[1], (json{{"kind", "nope"}}));
}

TEST(ExpandBatch, SweepIsTheCartesianProductLastAxisFastest) {
  const json body = {{"base", Endpoints()},
                     {"sweep", {{"/game/evader/speed_ft_s", {700, 780}}, {"/game/pursuer/speed_ft_s", {800, 850, 900}}}}};
  const auto items = ExpandBatch(body);
  ASSERT_TRUE(items);
  ASSERT_EQ(items.value().size(), 6u);
  // nlohmann orders the sweep's members by name: evader (slow axis), then pursuer (fast).
  const std::vector<std::pair<int, int>> expected = {{700, 800}, {700, 850}, {700, 900},
                                                     {780, 800}, {780, 850}, {780, 900}};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const json& game = items.value()[i]["game"];
    EXPECT_EQ(game["evader"]["speed_ft_s"], expected[i].first) << i;
    EXPECT_EQ(game["pursuer"]["speed_ft_s"], expected[i].second) << i;
    EXPECT_EQ(items.value()[i]["nu"], Endpoints()["nu"]);  // the rest of the base is kept
  }
  // A pointer may create a member the base lacks.
  const auto created = ExpandBatch({{"base", Endpoints()}, {"sweep", {{"/game/target/pk", {0.5}}}}});
  ASSERT_TRUE(created);
  EXPECT_EQ(created.value()[0]["game"]["target"]["pk"], 0.5);
}

TEST(ExpandBatch, ShapeViolationsNameTheBodysFields) {
  const auto expect_fields = [](const json& body, std::vector<std::string> fields) {
    const auto r = ExpandBatch(body);
    ASSERT_FALSE(r) << body.dump();
    EXPECT_EQ(Fields(r.error()), fields) << body.dump();
  };
  expect_fields(json::array(), {""});
  expect_fields(json::object(), {""});
  expect_fields({{"items", {Endpoints()}}, {"base", Endpoints()}}, {""});
  expect_fields({{"items", {Endpoints()}}, {"extra", 1}}, {"/extra"});
  expect_fields({{"items", json::array()}}, {"/items"});
  expect_fields({{"items", Endpoints()}}, {"/items"});
  expect_fields({{"base", 1}, {"sweep", json::object()}}, {"/base", "/sweep"});
  expect_fields({{"base", Endpoints()}, {"sweep", {{"no-slash", {1}}}}}, {"/sweep/no-slash"});
  expect_fields({{"base", Endpoints()}, {"sweep", {{"", {1}}}}}, {"/sweep/"});
  expect_fields({{"base", Endpoints()}, {"sweep", {{"/nu/count", json::array()}}}}, {"/sweep/~1nu~1count"});
  expect_fields({{"base", Endpoints()}, {"sweep", {{"/kind/x", {1}}}}}, {"/sweep"});  // into a string
  json items = json::array();
  for (std::size_t i = 0; i <= kMaxBatchItems; ++i) items.push_back(Endpoints());
  expect_fields({{"items", items}}, {"/items"});
  json too_many = {{"base", Endpoints()}, {"sweep", {{"/nu/count", json::array()}, {"/nu/max", {0.1, 0.2}}}}};
  for (int i = 0; i < 501; ++i) too_many["sweep"]["/nu/count"].push_back(2 + i);
  expect_fields(too_many, {"/sweep"});
}

TEST(ValidateBatch, ItemViolationsArePrefixedWithTheirIndex) {
  const json body = {{"items", {Endpoints(), json{{"kind", "nope"}}, Endpoints()}}};
  const auto r = ValidateBatch(body, Budget{});
  ASSERT_FALSE(r);
  ASSERT_FALSE(r.error().violations.empty());
  for (const Violation& v : r.error().violations) EXPECT_EQ(v.field.rfind("/items/1", 0), 0u) << v.field;
  // A sweep's items are named by their index in the product.
  json sweep = {{"base", Endpoints()}, {"sweep", {{"/game/pursuer/speed_ft_s", {850, -1}}}}};
  const auto swept = ValidateBatch(sweep, Budget{});
  ASSERT_FALSE(swept);
  EXPECT_EQ(swept.error().violations.front().field, "/items/1/game/pursuer/speed_ft_s");
  // The body's own violations come first, and the items are still checked.
  const auto both = ValidateBatch({{"items", {json{{"kind", "nope"}}}}, {"extra", 1}}, Budget{});
  ASSERT_FALSE(both);
  ASSERT_GE(both.error().violations.size(), 2u);
  EXPECT_EQ(both.error().violations[0].field, "/extra");
  EXPECT_EQ(both.error().violations[1].field.rfind("/items/0", 0), 0u);
}

TEST(ValidateBatch, AtMost100ViolationsAndALineForTheRest) {
  json items = json::array();
  for (int i = 0; i < 300; ++i) items.push_back(json{{"kind", "nope"}, {"bogus", 1}});
  const auto r = ValidateBatch({{"items", items}}, Budget{});
  ASSERT_FALSE(r);
  ASSERT_EQ(r.error().violations.size(), kMaxBatchViolations + 1);
  EXPECT_EQ(r.error().violations.back().field, "");
  EXPECT_NE(r.error().violations.back().rule.find("more violations not listed"), std::string::npos);
  // The body's own violations go through the same cap (its unknown members, say).
  json body = {{"items", {Endpoints()}}};
  for (int i = 0; i < 300; ++i) body["x" + std::to_string(i)] = i;
  const auto own = ValidateBatch(body, Budget{});
  ASSERT_FALSE(own);
  EXPECT_EQ(own.error().violations.size(), kMaxBatchViolations + 1);
}

TEST(ValidateBatch, ValidItemsGiveOneRequestEach) {
  const json body = {{"base", Endpoints()}, {"sweep", {{"/nu/count", {3, 4}}}}};
  const auto r = ValidateBatch(body, Budget{});
  ASSERT_TRUE(r);
  EXPECT_EQ(r.value().size(), 2u);
}

TEST(RenderBatch, StateAndCountsFollowTheItems) {
  BatchItemView cached{"aa", "succeeded", "ok", std::nullopt, std::nullopt, std::nullopt};
  BatchItemView running{"bb", "running", "", "operations/1", 0.5, std::nullopt};
  BatchItemView failed{"cc", "failed", "", "operations/2", 1.0, json{{"status", 500}}};
  BatchItemView not_ok{"dd", "succeeded", "no_solution", "operations/3", 1.0, std::nullopt};
  const json doc = json::parse(RenderBatch("b1", "2024-01-01T00:00:00.000Z", {cached, running, failed, not_ok}));
  EXPECT_EQ(doc["name"], "batches/b1");
  EXPECT_EQ(doc["create_time"], "2024-01-01T00:00:00.000Z");
  EXPECT_FALSE(doc["done"].get<bool>());
  EXPECT_EQ(doc["state"], "running");
  EXPECT_EQ(doc["counts"], (json{{"total", 4}, {"not_ok_results", 1}, {"queued", 0}, {"running", 1},
                                 {"succeeded", 2}, {"failed", 1}, {"cancelled", 0}}));
  EXPECT_EQ(doc["items"][0], (json{{"index", 0}, {"result_hash", "aa"}, {"state", "succeeded"}, {"status", "ok"}}));
  EXPECT_EQ(doc["items"][1], (json{{"index", 1}, {"result_hash", "bb"}, {"state", "running"},
                                   {"operation", "operations/1"}, {"progress", 0.5}}));
  EXPECT_EQ(doc["items"][2]["error"], (json{{"status", 500}}));
  auto state_of = [](std::vector<BatchItemView> views) {
    return json::parse(RenderBatch("b", "t", views))["state"].get<std::string>();
  };
  BatchItemView queued{"ee", "queued", "", "operations/4", 0.0, std::nullopt};
  EXPECT_EQ(state_of({queued}), "queued");
  EXPECT_EQ(state_of({cached, not_ok}), "succeeded");
  EXPECT_EQ(state_of({failed}), "failed");
  EXPECT_EQ(state_of({cached, failed}), "partially_succeeded");
}

TEST(RenderBatchResultLine, SplicesTheResultTextIn) {
  const std::string result = R"({"status":"ok"})";
  EXPECT_EQ(RenderBatchResultLine(3, "aa", std::nullopt, "succeeded", &result, nullptr),
            R"({"index":3,"result_hash":"aa","state":"succeeded","result":{"status":"ok"}})");
  const json error = {{"status", 409}};
  EXPECT_EQ(RenderBatchResultLine(0, "bb", std::string("operations/x"), "cancelled", nullptr, &error),
            R"({"index":0,"result_hash":"bb","operation":"operations/x","state":"cancelled","error":{"status":409}})");
}

}  // namespace
}  // namespace pkbarrier::api
