// Hostile inputs against memory and time (issue 12, "Memory and time: every accepted request
// has a bound"): each case replays an item of the review against a real server and asserts
// the corrected answer and the process's peak RSS. The bounds are wide (several times what
// was measured, bench/RESULTS.md "Cost model: prediction against measurement") and far below
// what the old code reached (the item's figure, quoted with each test), so that a regression
// fails them and load does not. No test bounds a time.
#include <fstream>
#include <string>

#include "server/test_server.h"

namespace pkbarrier::server {
namespace {

// Bytes per MB of the bounds. AddressSanitizer's shadow memory and quarantine roughly
// triple a peak (tools/test.sh runs the suite under it too): its bounds are three times wider.
#if defined(__SANITIZE_ADDRESS__)
constexpr double kMB = 3e6;
#else
constexpr double kMB = 1e6;
#endif

// A field of /proc/self/status in bytes ("VmHWM:   123456 kB").
double ProcStatusBytes(const std::string& key) {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key + ":", 0) == 0) return std::stod(line.substr(key.size() + 1)) * 1024.0;
  }
  ADD_FAILURE() << key << " not in /proc/self/status";
  return 0.0;
}
double PeakRss() { return ProcStatusBytes("VmHWM"); }

const json kCvGame = {{"pursuer", {{"speed_ft_s", 850}}},
                      {"evader", {{"speed_ft_s", 780}}},
                      {"target", {{"pk", 5.0 / 9.0}}}};

// An analysis that answers at once (the batch cases measure validation, not numerics).
AnalysisFunction Instant() {
  return [](const api::ResolvedAnalysis&, const RunContext&) {
    return api::AnalysisResult{Status::kOk, "", json{{"status", "ok"}, {"message", ""}}, std::nullopt};
  };
}

void ExpectOverBudget(const httplib::Result& r, int status, const std::string& resource, const std::string& field) {
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, status) << r->body.substr(0, 2000);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
  const json p = json::parse(r->body);
  EXPECT_EQ(p["type"], "https://pkbarrier.dev/problems/over-budget");
  EXPECT_EQ(p["status"], status);
  EXPECT_EQ(p["resource"], resource);
  EXPECT_GT(p["predicted"].get<double>(), p["budget"].get<double>());
  bool named = false;
  for (const json& f : p["fields"]) named = named || f == field;
  EXPECT_TRUE(named) << field << " not in " << p["fields"].dump();
  EXPECT_NE(p["detail"].get<std::string>().find(field), std::string::npos) << p["detail"];
}

// "A rejected POST /v1/batches still costs memory: a 104 KB sweep body answered 400 raised the
// RSS from 360 to 1,183 MB ... a 1 MB base x 100 values peaked at 2.76 GB." Here a 1 MB base
// whose unknown member is a 500,000-element array (about 8 MB as a DOM) is swept over 1,000
// values: the old code held 1,000 copies (8 GB); the walk holds one. Bound: 300 MB.
TEST(HostileMemory, ARejectedSweepOfA1MBBaseHoldsOneItemAtATime) {
  TestServer s({}, Instant());
  auto c = s.Client();
  json base = {{"kind", "endpoints"}, {"game", kCvGame}, {"padding", json::array()}};
  for (int i = 0; i < 500000; ++i) base["padding"].push_back(0);
  json sweep = json::array();
  for (int i = 0; i < 1000; ++i) sweep.push_back(0.5 + 0.001 * i);
  const std::string body = json{{"base", base}, {"sweep", {{"/forward_check_s", sweep}}}}.dump();
  ASSERT_GT(body.size(), 1000000u);
  ASSERT_LT(body.size(), std::size_t{1} << 20);
  base = json();
  auto r = PostJson(c, "/v1/batches", body);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 400) << r->body.substr(0, 500);
  const json p = json::parse(r->body);
  EXPECT_EQ(p["errors"][0]["field"], "/items/0/padding");
  EXPECT_LE(p["errors"].size(), 101u);  // the violation cap, and its line for the rest
  EXPECT_LT(PeakRss(), 300 * kMB);
}

// The full 1,000-value sweep of a 1 MB valid base (a 10,000-value nu list, each value written
// with 100 digits): every item is built, validated and costed in turn. With the default
// budget the items' results sum past the batch budget (413 naming /items); with the batch
// budgets raised, all 1,000 are accepted (202), holding their resolved requests (about
// 0.2 MB each: the nu list and its canonical form). Bound: 700 MB (measured in
// bench/RESULTS.md).
std::string FullSweepOfA1MBBase() {
  std::string nu;
  for (int i = 0; i < 10000; ++i) {
    std::string v = "-" + std::to_string(1 + i % 3) + "." + std::to_string(100000 + i);
    v.resize(100, '1');  // significant digits past a double's: the same double, a long text
    nu += (i ? "," : "") + v;
  }
  std::string sweep;
  for (int i = 0; i < 1000; ++i) sweep += (i ? "," : "") + std::to_string(1 + i * 0.05);
  return R"({"base":{"kind":"endpoints","game":)" + kCvGame.dump() + R"(,"nu":[)" + nu +
         R"(]},"sweep":{"/forward_check_s":[)" + sweep + "]}}";
}

TEST(HostileMemory, TheFullSweepOfA1MBBaseIsRefusedByTheBatchBudgetWithoutCopies) {
  TestServer s({}, Instant());
  auto c = s.Client();
  const std::string body = FullSweepOfA1MBBase();
  ASSERT_GT(body.size(), 1000000u);
  ASSERT_LT(body.size(), std::size_t{1} << 20);
  auto r = PostJson(c, "/v1/batches", body);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 413) << r->body.substr(0, 500);
  const json p = json::parse(r->body);
  EXPECT_EQ(p["type"], "https://pkbarrier.dev/problems/over-budget");
  EXPECT_EQ(p["resource"], "output");
  EXPECT_TRUE(p["batch"].get<bool>());
  EXPECT_EQ(p["fields"], json::array({"/items"}));
  EXPECT_LT(PeakRss(), 300 * kMB);
}

TEST(HostileMemory, TheFullSweepOfA1MBBaseIsAcceptedWithinAStatedBound) {
  ServerConfig config;
  config.budget.max_batch_result_mb = 1e7;
  config.budget.max_batch_work_s = 1e10;
  config.queue_capacity = 2000;
  TestServer s(config, Instant());
  auto c = s.Client();
  auto r = PostJson(c, "/v1/batches", FullSweepOfA1MBBase());
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body.substr(0, 500);
  EXPECT_EQ(json::parse(r->body)["items"].size(), 1000u);
  EXPECT_LT(PeakRss(), 700 * kMB);
}

// "The largest trajectories request the rules allow (500 nu, horizon 3600 s, rtol 1e-13,
// max_steps 1e7, a +-1e6 ft box) ran 60 s, peaked at 3.7 GB and produced a 361 MB result."
// Refused at validation: 413, its predicted result size against the 64 MB budget. Bound: 100 MB.
TEST(HostileMemory, TheLargestTrajectoriesRequestIsRefusedBeforeItRuns) {
  TestServer s;
  auto c = s.Client();
  for (double spacing : {0.0, 29.0}) {
    const json doc = {
        {"kind", "trajectories"},
        {"game", kCvGame},
        {"nu", {{"min", -3}, {"max", 0.4}, {"count", 500}}},
        {"integration", {{"horizon_s", 3600}, {"rtol", 1e-13}, {"max_steps", 10000000}, {"sample_spacing_s", spacing}}},
        {"stop", {{"box", {{"p_min_ft", -1e6}, {"p_max_ft", 1e6}, {"q_min_ft", -1e6}, {"q_max_ft", 1e6}}}}}};
    ExpectOverBudget(PostJson(c, "/v1/analyses", doc.dump(), {{"Prefer", "wait=60"}}), 413, "output", "/nu");
  }
  EXPECT_TRUE(s.service().ListOperations(0, 10).empty());  // nothing was queued
  EXPECT_LT(PeakRss(), 100 * kMB);
}

// "scheme: {cfl: 1e-300} is valid and never progresses: it holds a worker until the 300 s
// deadline." Refused at validation: 422, its predicted time steps (the solver's own rule,
// max_steps of them) x the grid, naming /scheme/cfl. Bound: 100 MB.
TEST(HostileMemory, ACflOf1e300IsRefusedForItsPredictedTimeSteps) {
  TestServer s;
  auto c = s.Client();
  const json doc = {{"kind", "capture_region"}, {"game", kCvGame}, {"scheme", {{"cfl", 1e-300}}}};
  ExpectOverBudget(PostJson(c, "/v1/analyses", doc.dump(), {{"Prefer", "wait=60"}}), 422, "work", "/scheme/cfl");
  // In a simulate's value function too, under its own prefix.
  const json sim = {{"kind", "simulate"},
                    {"game", kCvGame},
                    {"capture_region", {{"scheme", {{"cfl", 1e-300}}}}},
                    {"start", {{"x_ft", -3000}, {"y_ft", 0}, {"psi_rad", 0}}}};  // optimal strategies by default
  ExpectOverBudget(PostJson(c, "/v1/analyses", sim.dump()), 422, "work", "/capture_region/scheme/cfl");
  EXPECT_LT(PeakRss(), 100 * kMB);
}

// The runtime guard: an operation whose real use passes its budget ends with the over-budget
// problem and keeps nothing. A run (here a stand-in analysis) writes a 5 MB document against
// a 1 MB result budget that the request's prediction (an endpoints list, a few kB) passed.
TEST(HostileMemory, AResultOverItsBudgetFailsTheOperationAndIsNotKept) {
  ServerConfig config;
  config.budget.max_result_mb = 1;
  TestServer s(config, [](const api::ResolvedAnalysis&, const RunContext&) {
    return api::AnalysisResult{Status::kOk, "", json{{"status", "ok"}, {"message", ""}, {"x", std::string(5000000, 'a')}},
                               std::nullopt};
  });
  auto c = s.Client();
  auto r = PostJson(c, "/v1/analyses", kEndpoints);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 202) << r->body;
  const json op = PollDone(c, r->get_header_value("Location"));
  EXPECT_EQ(op["metadata"]["state"], "failed");
  EXPECT_FALSE(op.contains("response"));
  EXPECT_EQ(op["error"]["type"], "https://pkbarrier.dev/problems/over-budget");
  EXPECT_EQ(op["error"]["resource"], "output");
  EXPECT_GT(op["error"]["measured"].get<double>(), 5e6);
  EXPECT_EQ(op["error"]["budget"].get<double>(), 1e6);
  EXPECT_LT(PeakRss(), 200 * kMB);
}

// The work budget is a flag: with --max-work-s 0.01 a one-trajectory request (60 s of game
// time, about 500 CVODE steps) still runs, and the same trajectory over 3600 s is refused
// before it runs (422, naming the list that drives it). Bound: 150 MB.
TEST(HostileMemory, ALowWorkBudgetAdmitsTheSmallRequestAndRefusesTheLong) {
  ServerConfig config;
  config.budget.max_work_s = 0.01;
  TestServer s(config);
  auto c = s.Client();
  const json small = json::parse(kTrajectories);
  auto ok = PostJson(c, "/v1/analyses", small.dump(), {{"Prefer", "wait=30"}});
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200) << ok->body.substr(0, 500);
  json big = small;
  big["integration"] = {{"horizon_s", 3600}, {"sample_spacing_s", 0}};
  big.erase("stop");
  ExpectOverBudget(PostJson(c, "/v1/analyses", big.dump()), 422, "work", "/end_points");
  EXPECT_LT(PeakRss(), 150 * kMB);
}

// "GET /v1/operations?page_size=1000 embeds full results (one 280 MB body; four in parallel
// peaked at 2.9 GB)." A listing carries no results: 20 succeeded operations of 2 MB results
// each list in a few kB, each with the hash that finds its result. Bound: 200 MB.
TEST(HostileMemory, AListingOfOperationsCarriesNoResults) {
  std::atomic<int> calls{0};
  TestServer s({}, [&calls](const api::ResolvedAnalysis&, const RunContext&) {
    ++calls;
    return api::AnalysisResult{Status::kOk, "", json{{"status", "ok"}, {"message", ""}, {"x", std::string(2000000, 'a')}},
                               std::nullopt};
  });
  auto c = s.Client();
  for (int i = 0; i < 20; ++i) {
    auto r = PostJson(c, "/v1/analyses", Endpoints(5 + i), {{"Prefer", "wait=30"}});
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200);
  }
  auto list = c.Get("/v1/operations?page_size=1000");
  ASSERT_TRUE(list);
  ASSERT_EQ(list->status, 200);
  EXPECT_LT(list->body.size(), 100000u);
  const json page = json::parse(list->body);
  ASSERT_EQ(page["operations"].size(), 20u);
  for (const json& op : page["operations"]) {
    EXPECT_EQ(op["metadata"]["state"], "succeeded");
    EXPECT_FALSE(op.contains("response"));
  }
  // The result is one GET away, and the operation itself still answers with it.
  const std::string hash = page["operations"][0]["metadata"]["result_hash"];
  auto result = c.Get(("/v1/results/" + hash).c_str());
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 200);
  EXPECT_GT(result->body.size(), 2000000u);
  const std::string name = page["operations"][0]["name"];
  auto one = c.Get(("/v1/" + name).c_str());
  ASSERT_TRUE(one);
  EXPECT_TRUE(json::parse(one->body).contains("response"));
  EXPECT_EQ(calls.load(), 20);
  EXPECT_LT(PeakRss(), 200 * kMB);
}

}  // namespace
}  // namespace pkbarrier::server
