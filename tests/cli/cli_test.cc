// `pkbarrier` as a subprocess: exit codes 0/1/2/3, the result on stdout, violations on
// stderr, stdin input, the subcommand dispatcher.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <utility>

#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "cli_runner.h"
#include "test_util.h"

namespace pkbarrier::testing {
namespace {

using nlohmann::json;

// Thesis chapter V values, as quoted in the issue (their precision: the last digit).
constexpr double kNuStarTolerance = 1e-3;
constexpr double kLambdaTolerance = 1e-5;
constexpr double kXdsTolerance_ft = 5.0;
// front_p_ft is the contour's semi-minor axis from pk = 0.5555555555555556 (one sqrt).
constexpr double kFrontTolerance_ft = 1e-9;

bool EndsWithNewline(const std::string& s) { return !s.empty() && s.back() == '\n'; }

TEST(Cli, ChapterFiveDispersal) {
  const CliRun run = RunCli("analyze " + Quote(DataFile("chapter5_dispersal.request.json")));
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out.substr(0, 300);
  EXPECT_TRUE(EndsWithNewline(run.out));
  EXPECT_EQ(run.out.rfind("{\n  \"", 0), 0u);  // pretty, 2-space indent
  const json r = run.Json();
  EXPECT_EQ(r["status"], "ok");
  EXPECT_EQ(r["kind"], "dispersal");
  EXPECT_EQ(r["schema_version"], "1");
  EXPECT_EQ(r["code_version"], "0.1.0");
  EXPECT_CLOSE(r["nu_star"].get<double>(), -0.0485, kNuStarTolerance);
  EXPECT_CLOSE(r["lambda_t0"][0].get<double>(), -0.00046, kLambdaTolerance);
  EXPECT_CLOSE(r["lambda_t0"][1].get<double>(), 0.00044, kLambdaTolerance);
  EXPECT_CLOSE(r["lambda_t0_mirror"][1].get<double>(), -0.00044, kLambdaTolerance);
  EXPECT_CLOSE(r["x_ds"]["p_ft"].get<double>(), -2323.0, kXdsTolerance_ft);
  ASSERT_EQ(r["trajectories"].size(), 2u);
  EXPECT_EQ(r["trajectories"][0]["end_point"]["half_plane"], "upper");
  EXPECT_EQ(r["trajectories"][1]["end_point"]["half_plane"], "lower");
  EXPECT_EQ(r["trajectories"][1]["end_point"]["nu"], -r["nu_star"].get<double>());  // the mirror's multiplier
  for (const json& t : r["trajectories"]) EXPECT_EQ(t["termination"], "q_crossing");
  EXPECT_TRUE(r["singular_arc"]["kelley_ok"].get<bool>());
  EXPECT_EQ(r["request"]["search"]["nu_samples"], 60);  // the canonical request, defaults filled
}

TEST(Cli, ChapterFivePartition) {
  const CliRun run = RunCli("analyze " + Quote(DataFile("chapter5_partition.request.json")));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json r = run.Json();
  EXPECT_EQ(r["status"], "ok");
  EXPECT_CLOSE(r["p_axis"]["rear_p_ft"].get<double>(), -2323.0, kXdsTolerance_ft);
  EXPECT_CLOSE(r["p_axis"]["front_p_ft"].get<double>(), 2000.0, kFrontTolerance_ft);
  EXPECT_FALSE(r["p_axis"]["heading_band"].empty());
  EXPECT_FALSE(r["p_axis"]["crossings"].empty());
  EXPECT_GT(r["pq_projection"].size(), 3u);
  EXPECT_EQ(r["dispersal"]["status"], "ok");
  EXPECT_GT(r["bup_circle"]["radius_ft"].get<double>(), 0.0);
}

TEST(Cli, Endpoints) {
  const CliRun run = RunCli("analyze " + Quote(DataFile("cli_endpoints.request.json")));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json r = run.Json();
  EXPECT_EQ(r["kind"], "endpoints");
  ASSERT_FALSE(r["end_points"].empty());
  bool upper = false, lower = false;
  for (const json& ep : r["end_points"]) {
    upper = upper || ep["half_plane"] == "upper";
    lower = lower || ep["half_plane"] == "lower";
    EXPECT_GE(ep["nu"].get<double>(), -1.0);
    EXPECT_LE(ep["nu"].get<double>(), 0.4 + 1e-12);
  }
  EXPECT_TRUE(upper && lower);
}

TEST(Cli, Trajectories) {
  const CliRun run = RunCli("analyze " + Quote(DataFile("cli_trajectories.request.json")));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json r = run.Json();
  ASSERT_EQ(r["trajectories"].size(), 2u);
  for (const json& t : r["trajectories"]) {
    EXPECT_EQ(t["status"], "ok");
    EXPECT_EQ(t["termination"], "q_crossing");
    ASSERT_GT(t["samples"].size(), 1u);
    EXPECT_EQ(t["samples"][0]["t_s"], 0.0);
    EXPECT_EQ(t["samples"][0]["x"].size(), 4u);
  }
  // (ν, upper) and (−ν, lower) are mirror images (the tan-form multiplier flips sign):
  // equal p, opposite q at t_f and at every sample.
  const json& up = r["trajectories"][0];
  const json& down = r["trajectories"][1];
  EXPECT_CLOSE(up["end_point"]["q_ft"].get<double>(), -down["end_point"]["q_ft"].get<double>(), 1e-9);
  ASSERT_EQ(up["samples"].size(), down["samples"].size());
  for (std::size_t i = 0; i < up["samples"].size(); ++i) {
    EXPECT_CLOSE(up["samples"][i]["p_ft"].get<double>(), down["samples"][i]["p_ft"].get<double>(), 1e-5);
    EXPECT_CLOSE(up["samples"][i]["q_ft"].get<double>(), -down["samples"][i]["q_ft"].get<double>(), 1e-5);
  }
}

TEST(Cli, Air3dCaptureRegion) {
  // The game of two identical cars at 51×40×50, WENO5 + RK3 to t = 2.8 (issue 4's oracle case).
  const CliRun run = RunCli("analyze " + Quote(DataFile("air3d_capture_region.request.json")));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json r = run.Json();
  EXPECT_EQ(r["kind"], "capture_region");
  EXPECT_EQ(r["status"], "ok") << r["message"];
  // Merz's barrier tip on ψ = π lies at x = 17.8204: V vanishes there within Merz's max
  // tolerance of the acceptance (0.5), and the circle's centre is captured.
  EXPECT_LE(std::abs(r["probe_values"][0].get<double>()), 0.5);
  EXPECT_LT(r["probe_values"][1].get<double>(), 0.0);
  // On ψ = 0 (same heading) only the capture circle itself is captured: p ∈ [−5, 5] within a cell.
  const double cell = r["grid"]["x_ft"]["spacing"].get<double>();
  EXPECT_CLOSE(r["p_axis"]["rear_p_ft"].get<double>(), -5.0, cell);
  EXPECT_CLOSE(r["p_axis"]["front_p_ft"].get<double>(), 5.0, cell);
  EXPECT_GT(r["isosurface"]["triangle_count"].get<int>(), 1000);
}

TEST(Cli, Chapter6CaptureRegionOnTheFiveDimensionalGrid) {
  // The variable-velocity game (both F-4E, thrust and drag) on a coarse 5-D grid; the outputs
  // are the slice at the start speeds 850 / 780 ft/s.
  const CliRun run = RunCli("analyze " + Quote(DataFile("chapter6_capture_region.request.json")));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json r = run.Json();
  EXPECT_EQ(r["model"], "variable_velocity");
  EXPECT_EQ(r["status"], "ok") << r["message"];
  EXPECT_EQ(r["slice_speeds"]["pursuer_ft_s"], 850.0);
  EXPECT_EQ(r["grid"]["evader_speed_ft_s"]["nodes"], 5);
  // 1000 ft behind the contour's front vertex, same heading: inside the terminal set, captured;
  // far off to the side with P heading away: not.
  EXPECT_LT(r["probe_values"][0].get<double>(), 0.0);
  EXPECT_GT(r["probe_values"][1].get<double>(), 0.0);
  EXPECT_LT(r["p_axis"]["rear_p_ft"].get<double>(), 1000.0);
  EXPECT_GT(r["isosurface"]["triangle_count"].get<int>(), 100);
}

TEST(Cli, StdinIsReadForDashAndForNoArgument) {
  const std::string file = DataFile("chapter5_dispersal.request.json");
  const CliRun dash = RunCli("analyze -", file);
  ASSERT_EQ(dash.exit_code, 0) << dash.err;
  const CliRun none = RunCli("analyze", file);
  ASSERT_EQ(none.exit_code, 0) << none.err;
  const CliRun by_name = RunCli("analyze " + Quote(file));
  EXPECT_EQ(dash.Json()["nu_star"], by_name.Json()["nu_star"]);
  EXPECT_EQ(none.out, by_name.out);
}

TEST(Cli, InvalidRequestExits2WithOneLinePerViolationAndAProblem) {
  const CliRun run = RunCli("analyze " + Quote(DataFile("invalid_speed.request.json")));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("pkbarrier: invalid request: /game/pursuer/speed_ft_s: must be a finite number > 0 (got -850)\n"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("pkbarrier: invalid request: /game/evader/speed_ft_s: must lie in the aircraft model's speed "
                         "domain"),
            std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("pkbarrier: invalid request: /colour: unknown field (got \"red\")\n"), std::string::npos) << run.err;
  const json problem = run.Json();
  EXPECT_EQ(problem["type"], "https://pkbarrier.dev/problems/validation");
  EXPECT_EQ(problem["title"], "Invalid request");
  EXPECT_EQ(problem["status"], 400);
  ASSERT_EQ(problem["errors"].size(), 3u);
  EXPECT_EQ(problem["errors"][0]["field"], "/game/pursuer/speed_ft_s");
  EXPECT_EQ(problem["errors"][0]["value"], -850);
}

TEST(Cli, ARequestOverItsBudgetExits2WithTheOverBudgetProblem) {
  // cfl 1e-300 passes every field rule; its predicted time steps pass the work budget.
  const std::string cfl = WriteTempFile(
      R"({"kind":"capture_region","game":{"pursuer":{"speed_ft_s":850},"evader":{"speed_ft_s":780},)"
      R"("target":{"pk":0.5555555555555556}},"scheme":{"cfl":1e-300}})");
  const CliRun run = RunCli("analyze " + Quote(cfl));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err.rfind("pkbarrier: over budget: the predicted work", 0), 0u) << run.err;
  const json problem = run.Json();
  EXPECT_EQ(problem["type"], "https://pkbarrier.dev/problems/over-budget");
  EXPECT_EQ(problem["status"], 422);
  EXPECT_EQ(problem["fields"][0], "/scheme/cfl");
  // --max-result-mb refuses a result predicted over it (413), before anything runs.
  const CliRun small = RunCli("analyze --max-result-mb 0.01 " + Quote(DataFile("cli_endpoints.request.json")));
  EXPECT_EQ(small.exit_code, 2) << small.err;
  EXPECT_EQ(small.Json()["status"], 413);
  EXPECT_EQ(small.Json()["resource"], "output");
  EXPECT_EQ(small.Json()["budget"], 10000.0);
}

TEST(Cli, MalformedJsonExits2) {
  for (const std::string& body : {std::string("{\"kind\": "), std::string(""), std::string("{\"kind\":1e400}"),
                                 std::string(1000, '[')}) {
    const CliRun run = RunCli("analyze -", WriteTempFile(body));
    EXPECT_EQ(run.exit_code, 2) << body.substr(0, 20);
    EXPECT_EQ(run.err.rfind("pkbarrier: invalid request: ", 0), 0u) << run.err;
    EXPECT_EQ(run.Json()["status"], 400);
  }
}

TEST(Cli, OversizedInputExits2) {
  const CliRun run = RunCli("analyze -", WriteTempFile(std::string((1 << 20) + 10, ' ')));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("too large"), std::string::npos) << run.err;
}

TEST(Cli, UnreadableFileExits2) {
  const CliRun run = RunCli("analyze /nonexistent/request.json");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("cannot read request file '/nonexistent/request.json'"), std::string::npos) << run.err;
  EXPECT_EQ(run.Json()["type"], "https://pkbarrier.dev/problems/validation");
}

// Thesis ch. VII: with the evader limited to 2.5 g no singular arc is expected.
TEST(Cli, EvaderLimitedTo2Point5GHasNoSingularArc) {
  const CliRun run = RunCli("analyze " + Quote(DataFile("chapter7_evader_2_5g.request.json")));
  EXPECT_EQ(run.exit_code, 1) << run.err;
  const json r = run.Json();
  EXPECT_EQ(r["status"], "no_solution");
  EXPECT_FALSE(r["message"].get<std::string>().empty());
  EXPECT_FALSE(r.contains("x_ds"));
  EXPECT_CLOSE(r["game"]["evader"]["load_factor_max"].get<double>(), 2.5, 1e-12);
}

// Thesis ch. VI with the corrected model (docs/VARIABLE_VELOCITY.md §5): the one VV x_DS
// of the default ν search, p = +11,898.6 ft at t0 = −43.552 s, V_p = 592.86, V_e = 598.67
// ft/s (quoted to the last digit given).
TEST(Cli, ChapterSixVariableVelocityDispersal) {
  constexpr double kChapterSixXdsTolerance_ft = 0.1;
  constexpr double kChapterSixTimeTolerance_s = 1e-3;
  constexpr double kChapterSixSpeedTolerance_ft_s = 0.01;
  const CliRun run = RunCli("analyze " + Quote(DataFile("chapter6_dispersal.request.json")));
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out.substr(0, 300);
  const json r = run.Json();
  EXPECT_EQ(r["model"], "variable_velocity");
  EXPECT_EQ(r["method"], "nu_search");
  EXPECT_EQ(r["request"]["search"]["nu_samples"], 341);  // the VV defaults, filled
  EXPECT_CLOSE(r["x_ds"]["p_ft"].get<double>(), 11898.6, kChapterSixXdsTolerance_ft);
  EXPECT_CLOSE(r["x_ds"]["t0_s"].get<double>(), -43.552, kChapterSixTimeTolerance_s);
  EXPECT_CLOSE(r["x_ds"]["state"][4].get<double>(), 592.86, kChapterSixSpeedTolerance_ft_s);
  EXPECT_CLOSE(r["x_ds"]["state"][5].get<double>(), 598.67, kChapterSixSpeedTolerance_ft_s);
  ASSERT_EQ(r["trajectories"].size(), 2u);
  // The speed history: 850 ft/s at t_f, slowing backward to the x_DS speed.
  const json& samples = r["trajectories"][0]["samples"];
  EXPECT_EQ(samples.front()["x"][4], 850.0);
  EXPECT_EQ(samples.back()["x"][4], r["x_ds"]["state"][4]);
}

// Thesis ch. VI's "4-dimensional" starting points on the p axis (docs/VARIABLE_VELOCITY.md
// §5b): x_DS lies ahead of x_PB, so no interval is claimed; the counts and the p range of
// the crossings are the ones documented there (p quoted to 0.1 ft).
TEST(Cli, ChapterSixVariableVelocityPartition) {
  constexpr double kChapterSixXdsTolerance_ft = 0.1;
  constexpr double kQuotedPTolerance_ft = 0.1;
  const CliRun run = RunCli("analyze " + Quote(DataFile("chapter6_partition.request.json")));
  ASSERT_EQ(run.exit_code, 0) << run.err << run.out.substr(0, 300);
  const json r = run.Json();
  ASSERT_EQ(r["status"], "ok") << r["message"];
  EXPECT_EQ(r["model"], "variable_velocity");
  EXPECT_EQ(r["method"], "nu_family");
  EXPECT_EQ(r["request"]["band"]["end_speeds"], json::array({{{"pursuer_ft_s", 850.0}, {"evader_ft_s", 780.0}}}));
  EXPECT_CLOSE(r["dispersal"]["x_ds"]["p_ft"].get<double>(), 11898.6, kChapterSixXdsTolerance_ft);
  const json& axis = r["p_axis"];
  EXPECT_FALSE(axis["interval_bounded_by_x_ds"].get<bool>());
  EXPECT_FALSE(r.contains("pq_projection"));
  EXPECT_EQ(r["trajectories_integrated"], 111);
  EXPECT_EQ(axis["trajectories_out_of_domain"], 69);
  EXPECT_EQ(axis["crossings"].size(), 2u * 42u);
  EXPECT_EQ(axis["crossings_behind_x_ds"], 40);
  EXPECT_EQ(axis["crossings_ahead_of_x_ds"], 2);
  EXPECT_CLOSE(axis["band_p_min_ft"].get<double>(), -2016.9, kQuotedPTolerance_ft);
  EXPECT_CLOSE(axis["band_p_max_ft"].get<double>(), 26031.6, kQuotedPTolerance_ft);
}

TEST(Cli, Dispatcher) {
  const CliRun version = RunCli("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out, "pkbarrier 0.1.0 (schema 1)\n");
  const CliRun help = RunCli("help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("analyze [FILE|-]"), std::string::npos);
  const CliRun unknown = RunCli("frobnicate");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_TRUE(unknown.out.empty());
  EXPECT_NE(unknown.err.find("unknown command 'frobnicate'"), std::string::npos);
  EXPECT_NE(unknown.err.find("usage: pkbarrier"), std::string::npos);
  EXPECT_EQ(RunCli("").exit_code, 2);
  EXPECT_EQ(RunCli("analyze a.json b.json").exit_code, 2);
  const CliRun analyze_help = RunCli("analyze --help");
  EXPECT_EQ(analyze_help.exit_code, 0);
  EXPECT_NE(analyze_help.out.find("analyze [FILE|-]"), std::string::npos);
}

// -o FILE writes the result there (stdout stays empty); --compact writes it on one line, the
// same document as the indented form.
TEST(Cli, OutputFileAndCompactForm) {
  const std::string request = Quote(DataFile("cli_endpoints.request.json"));
  const CliRun indented = RunCli("analyze " + request);
  ASSERT_EQ(indented.exit_code, 0) << indented.err;
  const std::string path = WriteTempFile("") + ".result.json";
  const CliRun to_file = RunCli("analyze --compact -o " + Quote(path) + " " + request);
  ASSERT_EQ(to_file.exit_code, 0) << to_file.err;
  EXPECT_TRUE(to_file.out.empty());
  const std::string written = ReadFile(path);
  ASSERT_FALSE(written.empty());
  EXPECT_EQ(std::count(written.begin(), written.end(), '\n'), 1);  // one line
  EXPECT_LT(written.size(), indented.out.size());
  EXPECT_EQ(json::parse(written), indented.Json());
  // An unwritable destination is a clear error, not a lost result silently.
  const CliRun bad = RunCli("analyze -o /nonexistent-dir/x.json " + request);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("cannot write '/nonexistent-dir/x.json'"), std::string::npos) << bad.err;
}

// Runs `command` through /bin/sh on a fresh pseudo-terminal (forkpty): its stdout and
// stderr are a terminal. Returns the exit code and what it wrote.
std::pair<int, std::string> RunOnTerminal(const std::string& command) {
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  if (pid < 0) return {-1, "forkpty failed"};
  std::string out;
  char buffer[4096];
  for (ssize_t n; (n = ::read(master, buffer, sizeof buffer)) > 0;) out.append(buffer, static_cast<std::size_t>(n));
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(master);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// On a terminal analyze shows its progress on stderr and erases it; --quiet and a
// non-terminal stderr (every other test here) show none.
TEST(Cli, ProgressLineOnATerminalOnly) {
  const std::string request = Quote(DataFile("air3d_capture_region.request.json"));
  const std::string command = Quote(PKB_CLI_PATH) + " analyze -o /dev/null " + request;
  const auto [rc, shown] = RunOnTerminal(command);
  EXPECT_EQ(rc, 0) << shown;
  EXPECT_NE(shown.find("elapsed"), std::string::npos) << shown;
  EXPECT_NE(shown.find("%]"), std::string::npos) << shown;
  const auto [quiet_rc, quiet] = RunOnTerminal(command + " --quiet");
  EXPECT_EQ(quiet_rc, 0) << quiet;
  EXPECT_EQ(quiet.find("elapsed"), std::string::npos) << quiet;
  const CliRun piped = RunCli("analyze -o /dev/null " + request);
  EXPECT_EQ(piped.exit_code, 0);
  EXPECT_EQ(piped.err.find("elapsed"), std::string::npos) << piped.err;
}

}  // namespace
}  // namespace pkbarrier::testing
