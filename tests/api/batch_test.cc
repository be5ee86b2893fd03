// ExpandBatch / ValidateBatch / RenderBatch: the request logic and documents of batches.
#include "pkbarrier/api/batch.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pkbarrier/api/summary.h"
#include "support/csv_reader.h"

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


// Ranges: from + k·step up to `to` (inclusive when on the grid), integers when from and step
// are, rounded to their decimal places otherwise.
TEST(ExpandBatch, RangesExpandInclusiveOfToOnTheGrid) {
  const auto values = [](const json& range) {
    const auto items = ExpandBatch({{"base", Endpoints()}, {"sweep", {{"/game/pursuer/speed_ft_s", range}}}});
    EXPECT_TRUE(items) << range.dump() << ": " << (items ? "" : items.error().front().field + " " + items.error().front().rule);
    json out = json::array();
    if (items) {
      for (const json& item : items.value()) out.push_back(item["game"]["pursuer"]["speed_ft_s"]);
    }
    return out;
  };
  EXPECT_EQ(values({{"from", 800}, {"to", 900}, {"step", 25}}), json({800, 825, 850, 875, 900}));
  EXPECT_TRUE(values({{"from", 800}, {"to", 900}, {"step", 25}})[1].is_number_integer());
  EXPECT_EQ(values({{"from", 800}, {"to", 890}, {"step", 25}}), json({800, 825, 850, 875}));  // 890 is off the grid
  EXPECT_EQ(values({{"from", 850}, {"to", 850}, {"step", 1}}), json({850}));
  // 0.1 + 2 × 0.1 is 0.30000000000000004 in doubles: rounded to one place, 0.3; and the
  // quotient (0.5 − 0.1)/0.1 = 3.9999999999999996 still counts 0.5 in.
  EXPECT_EQ(values({{"from", 0.1}, {"to", 0.5}, {"step", 0.1}}), json({0.1, 0.2, 0.3, 0.4, 0.5}));
  EXPECT_EQ(values({{"from", 0}, {"to", 1}, {"step", 0.3}}), json({0.0, 0.3, 0.6, 0.9}));
  EXPECT_EQ(values({{"from", 800.5}, {"to", 801}, {"step", 0.25}}), json({800.5, 800.75, 801.0}));
  EXPECT_EQ(values({{"from", 0}, {"to", 999}, {"step", 1}}).size(), kMaxBatchItems);
  // The tolerance never takes the last value past `to`: 1.0 would be, so it is `to`.
  const json near_to = values({{"from", 0}, {"to", 0.99999999995}, {"step", 0.1}});
  ASSERT_EQ(near_to.size(), 11u);
  EXPECT_EQ(near_to.back().get<double>(), 0.99999999995);
  // Huge magnitudes are not rounded (nothing after the point to round; ·10 would overflow).
  EXPECT_EQ(values({{"from", 1e308}, {"to", 1e308}, {"step", 0.5}}), json({1e308}));
  EXPECT_EQ(values({{"from", 2e307}, {"to", 2e307}, {"step", 0.1}}), json({2e307}));
  // A range beside a list: the product, last pointer fastest.
  const auto both = ExpandBatch({{"base", Endpoints()},
                                 {"sweep", {{"/game/evader/speed_ft_s", {700, 780}},
                                            {"/game/pursuer/speed_ft_s", {{"from", 800}, {"to", 900}, {"step", 50}}}}}});
  ASSERT_TRUE(both);
  ASSERT_EQ(both.value().size(), 6u);
  EXPECT_EQ(both.value()[4]["game"]["evader"]["speed_ft_s"], 780);
  EXPECT_EQ(both.value()[4]["game"]["pursuer"]["speed_ft_s"], 850);
}

TEST(ExpandBatch, BadRangesNameTheirField) {
  const auto fields = [](const json& range) {
    const auto r = ExpandBatch({{"base", Endpoints()}, {"sweep", {{"/game/pursuer/speed_ft_s", range}}}});
    EXPECT_FALSE(r) << range.dump();
    return r ? std::vector<std::string>{} : Fields(r.error());
  };
  const std::string f = "/sweep/~1game~1pursuer~1speed_ft_s";
  using V = std::vector<std::string>;
  EXPECT_EQ(fields({{"from", 800}, {"to", 900}, {"step", 0}}), V{f + "/step"});
  EXPECT_EQ(fields({{"from", 800}, {"to", 900}, {"step", -25}}), V{f + "/step"});
  EXPECT_EQ(fields({{"from", 900}, {"to", 800}, {"step", 25}}), V{f + "/to"});
  EXPECT_EQ(fields({{"from", "800"}, {"to", 900}, {"step", 25}}), V{f + "/from"});
  EXPECT_EQ(fields({{"from", 800}, {"to", nullptr}, {"step", true}}), (V{f + "/to", f + "/step"}));
  EXPECT_EQ(fields({{"from", 800}, {"step", 25}}), V{f + "/to"});
  EXPECT_EQ(fields({{"from", 800}, {"to", 900}, {"step", 25}, {"by", 1}}), V{f + "/by"});
  EXPECT_EQ(fields(json::object()), (V{f + "/from", f + "/to", f + "/step"}));
  // More values than the batch's cap: at the step, before anything is built.
  EXPECT_EQ(fields({{"from", 0}, {"to", 1000}, {"step", 1}}), V{f + "/step"});
  EXPECT_EQ(fields({{"from", -1e308}, {"to", 1e308}, {"step", 1e-300}}), V{f + "/step"});
  // A step below from's precision gives values that do not increase: at the step.
  EXPECT_EQ(fields({{"from", 1e16}, {"to", 1.0000000000000004e16}, {"step", 1.0}}), V{f + "/step"});
  const auto r = ExpandBatch({{"base", Endpoints()}, {"sweep", {{"/game/pursuer/speed_ft_s", {{"from", 0}, {"to", 1000}, {"step", 1}}}}}});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().front().rule.find("1000"), std::string::npos) << r.error().front().rule;
  // Within the cap alone, past it in the product: the sweep's rule.
  const auto product = ExpandBatch({{"base", Endpoints()},
                                    {"sweep", {{"/game/evader/speed_ft_s", {700, 780}},
                                               {"/game/pursuer/speed_ft_s", {{"from", 0}, {"to", 999}, {"step", 1}}}}}});
  ASSERT_FALSE(product);
  EXPECT_EQ(Fields(product.error()), V{"/sweep"});
}

TEST(BatchParametersOf, OneObjectPerItemKeyedByTheSweepsPointers) {
  const json body = {{"base", Endpoints()},
                     {"sweep", {{"/game/evader/speed_ft_s", {700, 780}},
                                {"/game/pursuer/speed_ft_s", {{"from", 800}, {"to", 900}, {"step", 50}}}}}};
  const BatchParameters p = BatchParametersOf(body);
  EXPECT_EQ(p.pointers, (std::vector<std::string>{"/game/evader/speed_ft_s", "/game/pursuer/speed_ft_s"}));
  const auto items = ExpandBatch(body);
  ASSERT_TRUE(items);
  ASSERT_EQ(p.items.size(), items.value().size());
  for (std::size_t i = 0; i < p.items.size(); ++i) {
    ASSERT_EQ(p.items[i].size(), 2u);
    for (const std::string& pointer : p.pointers) {
      EXPECT_EQ(p.items[i][pointer], items.value()[i][json::json_pointer(pointer)]) << i << pointer;
    }
  }
  const BatchParameters list = BatchParametersOf({{"items", {Endpoints(), Endpoints()}}});
  EXPECT_TRUE(list.pointers.empty());
  EXPECT_EQ(list.items, (std::vector<json>{json::object(), json::object()}));
}

std::vector<BatchSummaryRow> SummaryRows() {
  BatchSummaryRow ok;
  ok.result_hash = "aa";
  ok.state = "succeeded";
  ok.status = "ok";
  ok.params = {{"/game/pursuer/speed_ft_s", 825}, {"/game/target/type", "a,\"b\""}};
  ok.summary = {{"rear_p_ft", -2323.25}, {"front_p_ft", 2000.0}, {"x_ds_p_ft", -2323.25}, {"pq_area_ft2", nullptr},
                {"heading_band_width_rad", json::array()}, {"heading_band_max_width_rad", 0.1}};
  BatchSummaryRow not_ok = ok;
  not_ok.result_hash = "bb";
  not_ok.status = "no_solution";
  not_ok.params["/game/pursuer/speed_ft_s"] = 850.5;
  BatchSummaryRow running;
  running.result_hash = "cc";
  running.state = "running";
  running.params = {{"/game/pursuer/speed_ft_s", 875}};
  return {ok, not_ok, running};
}

TEST(RenderBatchSummary, RowsCarryParamsAndOnlyOkSummaries) {
  const std::vector<std::string> pointers = {"/game/pursuer/speed_ft_s", "/game/target/type"};
  const json doc = json::parse(RenderBatchSummary("b1", pointers, SummaryRows()));
  EXPECT_EQ(doc["batch"], "b1");
  EXPECT_EQ(doc["pointers"], pointers);
  EXPECT_EQ(doc["figures"], SummaryScalarFigures());
  EXPECT_EQ(doc["columns"][0], "item");
  EXPECT_EQ(doc["columns"].size(), 3 + pointers.size() + SummaryScalarFigures().size());
  ASSERT_EQ(doc["rows"].size(), 3u);
  EXPECT_EQ(doc["rows"][0]["item"], 0);
  EXPECT_EQ(doc["rows"][0]["params"]["/game/pursuer/speed_ft_s"], 825);
  EXPECT_EQ(doc["rows"][0]["summary"], SummaryRows()[0].summary);
  EXPECT_EQ(doc["rows"][1]["status"], "no_solution");
  EXPECT_TRUE(doc["rows"][1]["summary"].is_null());  // missing: the status is not ok
  EXPECT_TRUE(doc["rows"][2]["status"].is_null());
  EXPECT_EQ(doc["rows"][2]["state"], "running");
}

TEST(RenderBatchSummary, CsvIsRfc4180WithAHeader) {
  const std::vector<std::string> pointers = {"/game/pursuer/speed_ft_s", "/game/target/type"};
  const std::string csv = RenderBatchSummaryCsv(pointers, SummaryRows());
  const auto records = testing::ReadCsv(csv);
  ASSERT_EQ(records.size(), 4u);
  std::vector<std::string> header = {"item", "state", "status", "/game/pursuer/speed_ft_s", "/game/target/type"};
  for (const std::string& f : SummaryScalarFigures()) header.push_back(f);
  EXPECT_EQ(records[0], header);
  for (const auto& r : records) EXPECT_EQ(r.size(), header.size());
  const auto cell = [&](std::size_t row, const std::string& column) {
    for (std::size_t c = 0; c < header.size(); ++c) {
      if (header[c] == column) return records[row][c];
    }
    ADD_FAILURE() << column;
    return std::string();
  };
  EXPECT_EQ(cell(1, "item"), "0");
  EXPECT_EQ(cell(1, "status"), "ok");
  EXPECT_EQ(cell(1, "/game/pursuer/speed_ft_s"), "825");
  EXPECT_EQ(cell(1, "/game/target/type"), "a,\"b\"");  // quoted in the text, as it is here
  EXPECT_EQ(std::stod(cell(1, "rear_p_ft")), -2323.25);
  EXPECT_EQ(std::stod(cell(1, "heading_band_max_width_rad")), 0.1);
  EXPECT_EQ(cell(1, "pq_area_ft2"), "");             // null
  EXPECT_EQ(cell(1, "capture_volume_ft2_rad"), "");  // the kind lacks it
  EXPECT_EQ(cell(2, "status"), "no_solution");
  EXPECT_EQ(cell(2, "/game/pursuer/speed_ft_s"), "850.5");
  for (const std::string& f : SummaryScalarFigures()) EXPECT_EQ(cell(2, f), "") << f;
  EXPECT_EQ(cell(3, "state"), "running");
  EXPECT_EQ(cell(3, "status"), "");
  EXPECT_EQ(cell(3, "/game/target/type"), "");
}

TEST(SummaryOfDocument, TakesTheSummaryMemberOnly) {
  const json doc = {{"kind", "dispersal"},
                    {"summary", {{"x_ds_p_ft", -2323.25}}},
                    {"trajectories", {{{"summary", "not this one"}}}},
                    {"x_ds", {{"p_ft", -2323.25}}}};
  EXPECT_EQ(SummaryOfDocument(doc.dump()), json({{"x_ds_p_ft", -2323.25}}));
  EXPECT_TRUE(SummaryOfDocument(R"({"kind":"endpoints"})").is_null());
  EXPECT_TRUE(SummaryOfDocument("not json").is_null());
  EXPECT_TRUE(SummaryOfDocument("[1]").is_null());
}

}  // namespace
}  // namespace pkbarrier::api
