// POST /v1/batches (a sweep and its results stream, bad items) and GET /v1/batches/{id}.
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


}  // namespace
}  // namespace pkbarrier::server
