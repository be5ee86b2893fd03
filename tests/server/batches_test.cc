// POST /v1/batches (a sweep and its results stream, bad items) and GET /v1/batches/{id}.
#include <cmath>

#include "support/command_run.h"
#include "support/csv_reader.h"
#include "test_server.h"

namespace pkbarrier::server {
namespace {

TEST(Server, BatchSweepOf12Items) {
  TestServer s;
  auto c = s.Client();
  json batch = {{"base", json::parse(kEndpoints)},
                {"sweep",
                 {{"/game/pursuer/speed_ft_s", {800, 850, 900}},
                  {"/game/evader/load_factor_max", {2.5, 4}},
                  {"/game/target/contour_semi_minor_ft", {1800, 2000}}}}};
  auto r = PostJson(c, "/v1/batches", batch.dump());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const json created = json::parse(r->body);
  EXPECT_EQ(created["items"].size(), 12u);
  const std::string location = r->get_header_value("Location");
  auto lines = c.Get((location + "/results").c_str());
  ASSERT_EQ(lines->status, 200);
  EXPECT_EQ(lines->get_header_value("Content-Type"), "application/x-ndjson");
  std::size_t n = 0, start = 0;
  std::set<double> speeds;
  while (start < lines->body.size()) {
    const std::size_t end = lines->body.find('\n', start);
    const json line = json::parse(lines->body.substr(start, end - start));
    EXPECT_EQ(line["index"], n);
    EXPECT_EQ(line["state"], "succeeded");
    speeds.insert(line["result"]["request"]["game"]["pursuer"]["speed_ft_s"].get<double>());
    ++n;
    start = end + 1;
  }
  EXPECT_EQ(n, 12u);
  EXPECT_EQ(speeds.size(), 3u);
  const json status = json::parse(c.Get(location.c_str())->body);
  EXPECT_TRUE(status["done"].get<bool>());
  EXPECT_EQ(status["state"], "succeeded");
  EXPECT_EQ(status["counts"]["succeeded"], 12);
  // A bad item names its index.
  json bad = {{"items", {json::parse(kEndpoints), json{{"kind", "nope"}}}}};
  auto rejected = PostJson(c, "/v1/batches", bad.dump());
  ExpectProblem(rejected, 400);
  EXPECT_EQ(json::parse(rejected->body)["errors"][0]["field"].get<std::string>().rfind("/items/1", 0), 0u);
  json too_many = {{"base", json::parse(kEndpoints)}, {"sweep", {{"/nu/count", json::array()}}}};
  for (int i = 0; i < 1001; ++i) too_many["sweep"]["/nu/count"].push_back(2 + i);
  ExpectProblem(PostJson(c, "/v1/batches", too_many.dump()), 400);
}


// The figures of merit recomputed from a partition's full document (api/README.md
// "Summary"), independently of api/src/summary.cc.
json PartitionFigures(const json& doc) {
  json f = {{"rear_p_ft", nullptr}, {"front_p_ft", nullptr}, {"pq_area_ft2", nullptr}, {"x_ds_p_ft", nullptr},
            {"heading_band_max_width_rad", nullptr}};
  if (doc["dispersal"]["status"] == "ok") f["x_ds_p_ft"] = doc["dispersal"]["x_ds"]["p_ft"];
  if (doc["status"] != "ok") return f;
  const json& axis = doc["p_axis"];
  f["front_p_ft"] = axis["front_p_ft"];
  if (axis.contains("rear_p_ft")) f["rear_p_ft"] = axis["rear_p_ft"];
  if (doc.contains("pq_projection")) {
    const json& poly = doc["pq_projection"];
    double twice = 0.0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const json& a = poly[i];
      const json& b = poly[(i + 1) % poly.size()];
      twice += a["p_ft"].get<double>() * b["q_ft"].get<double>() - b["p_ft"].get<double>() * a["q_ft"].get<double>();
    }
    f["pq_area_ft2"] = 0.5 * std::abs(twice);
  }
  double widest = -1.0;
  for (const json& bin : axis["heading_band"]) {
    if (bin["count"].get<int>() > 0) {
      widest = std::max(widest, bin["heading_max_rad"].get<double>() - bin["heading_min_rad"].get<double>());
    }
  }
  if (widest >= 0.0) f["heading_band_max_width_rad"] = widest;
  return f;
}

void ExpectSameFigure(const json& actual, const json& expected, const std::string& what) {
  if (expected.is_null()) {
    EXPECT_TRUE(actual.is_null()) << what << ": " << actual;
  } else {
    ASSERT_TRUE(actual.is_number()) << what << ": " << actual;
    EXPECT_NEAR(actual.get<double>(), expected.get<double>(), 1e-9 * std::max(1.0, std::abs(expected.get<double>())))
        << what;
  }
}

// GET /v1/batches/{id}/summary of a sweep with a range: one row per item with its swept
// values, and the figures of merit equal to those recomputed from each item's full
// document; the same rows as CSV (Accept: text/csv); missing values for a status not ok.
TEST(Server, BatchSummaryOfARangeSweep) {
  TestServer s;
  auto c = s.Client();
  json base = {{"kind", "partition"},
               {"game", {{"pursuer", {{"speed_ft_s", 850}}}, {"evader", {{"speed_ft_s", 780}}}, {"target", {{"pk", 5.0 / 9.0}}}}}};
  const json body = {{"base", base},
                     {"sweep",
                      {{"/game/evader/load_factor_max", {2.5, 5}},  // 2.5: no singular arc (ch. VII), no_solution
                       {"/game/pursuer/speed_ft_s", {{"from", 825}, {"to", 875}, {"step", 25}}}}}};
  auto r = PostJson(c, "/v1/batches", body.dump());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string location = r->get_header_value("Location");
  // The full documents, from the results stream (it ends when every item is done).
  auto lines = c.Get((location + "/results").c_str());
  ASSERT_EQ(lines->status, 200);
  std::vector<json> documents;
  std::size_t start = 0;
  while (start < lines->body.size()) {
    const std::size_t end = lines->body.find('\n', start);
    documents.push_back(json::parse(lines->body.substr(start, end - start))["result"]);
    start = end + 1;
  }
  ASSERT_EQ(documents.size(), 6u);
  auto got = c.Get((location + "/summary").c_str());
  ASSERT_TRUE(got);
  ASSERT_EQ(got->status, 200) << got->body;
  EXPECT_EQ(got->get_header_value("Content-Type"), "application/json");
  const json summary = json::parse(got->body);
  EXPECT_EQ("batches/" + summary["batch"].get<std::string>(), location.substr(std::string("/v1/").size()));
  const std::vector<std::string> pointers = {"/game/evader/load_factor_max", "/game/pursuer/speed_ft_s"};
  EXPECT_EQ(summary["pointers"], pointers);
  ASSERT_EQ(summary["rows"].size(), 6u);
  const std::vector<double> speeds = {825, 850, 875};
  int ok = 0, not_ok = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    const json& row = summary["rows"][i];
    const json& doc = documents[i];
    EXPECT_EQ(row["item"], i);
    EXPECT_EQ(row["state"], "succeeded");
    EXPECT_EQ(row["status"], doc["status"]);
    EXPECT_EQ(row["params"]["/game/pursuer/speed_ft_s"].get<double>(), speeds[i % 3]);
    for (const std::string& p : pointers) {
      EXPECT_EQ(row["params"][p].get<double>(), doc["request"][json::json_pointer(p)].get<double>()) << i << p;
    }
    if (doc["status"] != "ok") {
      ++not_ok;
      EXPECT_TRUE(row["summary"].is_null()) << i;
      continue;
    }
    ++ok;
    const json expected = PartitionFigures(doc);
    for (const auto& [name, value] : expected.items()) ExpectSameFigure(row["summary"][name], value, name);
    EXPECT_EQ(row["summary"], doc["summary"]);
  }
  EXPECT_EQ(ok, 3);
  EXPECT_EQ(not_ok, 3);

  // The same as CSV, by Accept and by ?format=csv.
  auto csv = c.Get((location + "/summary").c_str(), httplib::Headers{{"Accept", "text/csv"}});
  ASSERT_EQ(csv->status, 200);
  EXPECT_EQ(csv->get_header_value("Content-Type").rfind("text/csv", 0), 0u);
  EXPECT_EQ(c.Get((location + "/summary?format=csv").c_str())->body, csv->body);
  EXPECT_EQ(c.Get((location + "/summary").c_str(), httplib::Headers{{"Accept", "application/json, text/csv;q=0.5"}})->body,
            got->body);
  // Content negotiation by the most specific matching range's q (RFC 9110 §12.5.1), a
  // parameter named exactly q (any case), a tie or nothing acceptable: JSON.
  const std::vector<std::pair<std::string, bool>> accepts = {
      {"application/json;q=0, */*", true},
      {"text/*, text/csv;q=0", false},
      {"text/*;q=0.9, text/csv;q=0.1, application/json;q=0.5", false},
      {"text/csv;seq=1;q=0.1, application/json;q=0.5", false},
      {"text/csv;Q=0.1, application/json;q=0.5", false},
      {"TEXT/CSV", true},
      {"*/*", false},
      {"text/*", true},
      {"text/csv;q=0.5, application/json;q=0.5", false},
      {"text/csv;q=bad", false},
  };
  for (const auto& [accept, wants_csv] : accepts) {
    auto negotiated = c.Get((location + "/summary").c_str(), httplib::Headers{{"Accept", accept}});
    ASSERT_EQ(negotiated->status, 200) << accept;
    EXPECT_EQ(negotiated->body, wants_csv ? csv->body : got->body) << accept;
  }
  const auto records = testing::ReadCsv(csv->body);
  ASSERT_EQ(records.size(), 7u);
  // A standard reader, Python's csv module (RFC 4180 dialect), reads the same records.
  const testing::CommandRun python = testing::RunWithStdin(
      "python3 -c 'import csv, json; print(json.dumps(list(csv.reader(open(0, newline=\"\"), strict=True))))'", csv->body,
      "summary_csv");
  ASSERT_EQ(python.exit_code, 0) << python.output;
  EXPECT_EQ(json::parse(python.output), json(records));
  const std::vector<std::string> header = summary["columns"].get<std::vector<std::string>>();
  EXPECT_EQ(records[0], header);
  EXPECT_EQ(std::vector<std::string>(header.begin(), header.begin() + 5),
            (std::vector<std::string>{"item", "state", "status", pointers[0], pointers[1]}));
  for (std::size_t i = 1; i < records.size(); ++i) {
    ASSERT_EQ(records[i].size(), header.size());
    const json& row = summary["rows"][i - 1];
    EXPECT_EQ(records[i][0], std::to_string(i - 1));
    EXPECT_EQ(records[i][2], row["status"].get<std::string>());
    EXPECT_EQ(std::stod(records[i][4]), row["params"][pointers[1]].get<double>());
    for (std::size_t col = 5; col < header.size(); ++col) {
      const json& figure = row["summary"].is_object() && header[col] != "time_to_capture_s" && row["summary"].contains(header[col])
                               ? row["summary"][header[col]]
                               : json(nullptr);
      if (figure.is_null()) {
        EXPECT_EQ(records[i][col], "") << i << header[col];
      } else {
        EXPECT_EQ(std::stod(records[i][col]), figure.get<double>()) << i << header[col];
      }
    }
  }
  // Bad input: an unknown batch, a bad format, bad ranges naming the field.
  ExpectProblem(c.Get("/v1/batches/nope/summary"), 404);
  ExpectProblem(c.Get((location + "/summary?format=xml").c_str()), 400);
  json bad = body;
  bad["sweep"]["/game/pursuer/speed_ft_s"]["step"] = 0;
  auto refused = PostJson(c, "/v1/batches", bad.dump());
  ExpectProblem(refused, 400);
  EXPECT_EQ(json::parse(refused->body)["errors"][0]["field"], "/sweep/~1game~1pursuer~1speed_ft_s/step");
  bad["sweep"]["/game/pursuer/speed_ft_s"] = {{"from", 900}, {"to", 800}, {"step", 25}};
  refused = PostJson(c, "/v1/batches", bad.dump());
  ExpectProblem(refused, 400);
  EXPECT_EQ(json::parse(refused->body)["errors"][0]["field"], "/sweep/~1game~1pursuer~1speed_ft_s/to");
  bad["sweep"]["/game/pursuer/speed_ft_s"] = {{"from", 0}, {"to", 5000}, {"step", 1}};
  refused = PostJson(c, "/v1/batches", bad.dump());
  ExpectProblem(refused, 400);
  EXPECT_EQ(json::parse(refused->body)["errors"][0]["field"], "/sweep/~1game~1pursuer~1speed_ft_s/step");
}

}  // namespace
}  // namespace pkbarrier::server
