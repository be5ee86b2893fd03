// The constant-velocity game model (thesis ch. II–V): the CV integrator, the singular-arc
// dispersal search, the partition with its singular-arc family, and the 3-D level set.
#include <memory>
#include <utility>

#include "kinds.h"
#include "pkbarrier/api/errors.h"
#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/partition.h"
#include "figures.h"
#include "result_json.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

bool HasUsableCandidate(const DispersalResult& d) {
  for (const SingularArcCandidate& c : d.candidates) {
    if (c.kelley_ok && !c.end_point_spurious) return true;
  }
  return false;
}

json CvCrossingJson(const CrossingPoint& c) {
  json j = CrossingJson(c);
  j["from_singular_arc"] = c.from_singular_arc;
  j["dwell_s"] = N(c.dwell_s, "crossing.dwell_s");
  return j;
}

class CvValueFunction : public ValueFunctionView {
 public:
  explicit CvValueFunction(std::shared_ptr<const capture::CaptureRegion> region)
      : region_(std::move(region)), intermediate_(region_) {}
  const levelset::LevelSetSummary& summary() const override { return region_->summary; }
  const capture::CaptureRegion* region() const override { return region_.get(); }
  const ValueFunctionIntermediate& intermediate() const override { return intermediate_; }
  const std::vector<double>& all_values() const override { return region_->values; }
  void AddModelFields(json* /*out*/) const override {}

 private:
  std::shared_ptr<const capture::CaptureRegion> region_;
  ValueFunctionIntermediate intermediate_;
};

class ConstantVelocityModel : public GameModel {
 public:
  ConstantVelocityModel(const GameRequest& request, AircraftModel pursuer, AircraftModel evader)
      : pursuer_(std::move(pursuer)), evader_(std::move(evader)), altitude_ft_(request.altitude_ft) {
    try {
      game_.pursuer_speed_ft_s = request.pursuer.speed_ft_s;
      game_.evader_speed_ft_s = request.evader.speed_ft_s;
      game_.pursuer_u_max = MaxTurnControlFor(pursuer_, request.pursuer.turn_limit, request.pursuer.speed_ft_s);
      game_.evader_u_max = MaxTurnControlFor(evader_, request.evader.turn_limit, request.evader.speed_ft_s);
      game_.target.model = request.target.contour_model;
      game_.target.semi_minor_ft = request.target.SemiMinorFt();
    } catch (const std::invalid_argument& e) {
      throw InternalError(std::string("resolving the game: ") + e.what());
    }
    std::string error;
    if (!game_.IsValid(&error)) throw InternalError("resolved game is invalid: " + error);
  }

  VelocityModel velocity_model() const override { return VelocityModel::kConstant; }
  const AircraftModel& aircraft(Player p) const override { return p == Player::kPursuer ? pursuer_ : evader_; }
  const CvGame& terminal_game() const override { return game_; }

  json GameJson(AnalysisKind kind, const GameRequest& game) const override {
    return IsLevelSetKind(kind) ? LevelSetGameJson(game_, game) : CvGameJson(game_, altitude_ft_);
  }
  void AddModelFields(json* /*document*/) const override {}  // the CV documents of v1 carry no "model"

  Outcome Trajectories(const AnalysisRequest& r, const RunLimits& limits, const RunContext& run,
                       json* out) const override {
    BackwardIntegrator integrator;
    return RunTrajectoryList(
        r, game_,
        [&](const EndPoint& ep, const BackwardOptions& options, const RunContext& sub) {
          const Trajectory tr = integrator.Integrate(game_, ep.x, ep.lambda, ep.controls, options, sub);
          return IntegratedTrajectory{TrajectoryJson(tr), tr.status};
        },
        limits, run, out);
  }

  Outcome Dispersal(const AnalysisRequest& r, const RunContext& run, const AnalysisIntermediates& given,
                    AnalysisIntermediates* produced, json* out) const override {
    std::shared_ptr<const DispersalResult> shared;
    if (const auto* cached = std::get_if<std::shared_ptr<const DispersalResult>>(&given.dispersal)) shared = *cached;
    if (!shared) shared = std::make_shared<const DispersalResult>(FindDispersalPoint(game_, DispersalOptionsOf(r), run));
    if (produced && shared->status != Status::kCancelled) produced->dispersal = shared;
    const DispersalResult& d = *shared;
    json candidates = json::array();
    for (const SingularArcCandidate& c : d.candidates) candidates.push_back(CandidateJson(c));
    (*out)["candidates"] = candidates;
    (*out)["trajectories_integrated"] = d.trajectories_integrated;
    // What exists depends on how far the search got (dispersal.cc): never a default point.
    const bool arc_chosen = d.status == Status::kOk || ((d.status == Status::kNoSolution || d.status == Status::kSolverFailure) &&
                                                        HasUsableCandidate(d));
    const bool switch_found = d.status == Status::kOk || d.status == Status::kSolverFailure;
    if (arc_chosen) {
      (*out)["nu_star"] = N(d.arc.nu, "nu_star");
      (*out)["singular_arc"] = CandidateJson(d.arc);
      (*out)["end_point"] = EndPointJson(game_, d.end_point);
    }
    if (switch_found) {
      (*out)["dwell_s"] = N(d.dwell_s, "dwell_s");
      (*out)["exit_sign"] = d.exit_sign;
      (*out)["trajectories"] = XdsTrajectoriesJson(game_, d.end_point, d.trajectory, d.mirror);
    }
    if (d.status == Status::kOk) {
      (*out)["summary"]["x_ds_p_ft"] = N(d.x_ds.p_ft, "summary.x_ds_p_ft");
      (*out)["x_ds"] = XdsJson(d.x_ds);
      (*out)["lambda_t0"] = FiniteArray(d.lambda_t0, "lambda_t0");
      (*out)["lambda_t0_mirror"] = FiniteArray(d.lambda_t0_mirror, "lambda_t0_mirror");
      (*out)["lambda_t0_ebody"] = EBodyJson(d.lambda_t0_ebody);
      (*out)["lambda_t0_ebody_mirror"] = EBodyJson(d.lambda_t0_ebody_mirror);
    }
    return {d.status, d.message};
  }

  Outcome Partition(const AnalysisRequest& r, const RunContext& run, const AnalysisIntermediates& given,
                    AnalysisIntermediates* produced, json* out) const override {
    PartitionOptions options;
    options.dispersal = DispersalOptionsOf(r);
    static_cast<PartitionBandOptions&>(options) = r.band.options;
    options.band_nus = r.band.nu.Values();
    options.singular_family_samples = r.band.singular_family_samples;
    std::shared_ptr<const DispersalResult> dispersal;
    const std::shared_ptr<const EndPointSet> end_points = PartitionInputs(
        given, produced, [&] { return FindDispersalPoint(game_, options.dispersal, run.Within(0.0, 0.4)); }, game_,
        options.band_nus, options.dispersal.end_points, run, &dispersal);
    const PartitionResult p = ComputePartition(game_, options, run.Within(0.45, 1.0), dispersal.get(), end_points.get());
    const BupCircle& b = p.bup;
    (*out)["bup_circle"] = {{"center_x1_ft", N(b.center_x1_ft, "bup.center_x1_ft")},
                            {"center_x2_ft", N(b.center_x2_ft, "bup.center_x2_ft")},
                            {"radius_ft", N(b.radius_ft, "bup.radius_ft")}};
    (*out)["trajectories_integrated"] = p.trajectories_integrated;
    const DispersalResult& d = p.dispersal;
    json dj = {{"status", StatusToString(d.status)}, {"message", d.message}};
    if (d.status == Status::kOk) {
      dj["nu_star"] = N(d.arc.nu, "dispersal.nu_star");
      dj["x_ds"] = XdsJson(d.x_ds);
      dj["lambda_t0"] = FiniteArray(d.lambda_t0, "dispersal.lambda_t0");
      (*out)["summary"]["x_ds_p_ft"] = N(d.x_ds.p_ft, "summary.x_ds_p_ft");
    }
    (*out)["dispersal"] = dj;
    if (p.status != Status::kOk) return {p.status, p.message};  // the band and projection are incomplete or absent
    SetPartitionFigures(p, p.rear_p_ft, &(*out)["summary"]);
    json band = json::array(), crossings = json::array();
    for (const HeadingBandBin& bin : p.band) band.push_back(BandBinJson(bin));
    for (const CrossingPoint& c : p.crossings) crossings.push_back(CvCrossingJson(c));
    if (!p.interval_bounded_by_x_ds) {
      // x_DS ahead of x_PB (e.g. 800 / 800 ft/s): no interval, no projection; the band over
      // the crossings' own range (the VV partition's document without its accounting).
      (*out)["p_axis"] = {{"interval_bounded_by_x_ds", false},
                          {"x_ds_p_ft", N(p.rear_p_ft, "p_axis.x_ds_p_ft")},
                          {"front_p_ft", N(p.front_p_ft, "p_axis.front_p_ft")},
                          {"band_p_min_ft", N(p.band_p_min_ft, "p_axis.band_p_min_ft")},
                          {"band_p_max_ft", N(p.band_p_max_ft, "p_axis.band_p_max_ft")},
                          {"heading_band", band},
                          {"crossings", crossings}};
      return {p.status, p.message};
    }
    (*out)["pq_projection"] = ProjectionJson(p.projection);
    (*out)["p_axis"] = {{"rear_p_ft", N(p.rear_p_ft, "p_axis.rear_p_ft")},
                        {"front_p_ft", N(p.front_p_ft, "p_axis.front_p_ft")},
                        {"heading_band", band},
                        {"crossings", crossings},
                        {"crossings_outside_interval", p.crossings_outside_interval}};
    return {p.status, p.message};
  }

  std::unique_ptr<ValueFunctionView> ValueFunction(const GameRequest& game, const CaptureComputationRequest& c,
                                                   const RunContext& run, const AnalysisIntermediates& given,
                                                   AnalysisIntermediates* produced) const override {
    std::shared_ptr<const capture::CaptureRegion> region;
    if (const auto* cached = std::get_if<std::shared_ptr<const capture::CaptureRegion>>(&given.value_function)) {
      region = *cached;
    }
    if (!region) {
      region = std::make_shared<const capture::CaptureRegion>(capture::ComputeCaptureRegion(
          capture::LevelSetGame(game_), ResolveCaptureTarget(game, c), c.grid.position_heading, c.solver, run));
    }
    if (produced) produced->value_function = region;
    return std::make_unique<CvValueFunction>(std::move(region));
  }

  double LevelSetRate(const CaptureComputationRequest& c) const override {
    const levelset::CvGameHamiltonian hamiltonian(capture::LevelSetGame(game_));
    return api::LevelSetRate(hamiltonian, c.grid.position_heading.MakeGrid(), 0, 1);  // (X, Y, ψ)
  }

  capture::EngagementResult Engage(const GameRequest& /*game*/, const capture::CaptureTarget& target,
                                   const ValueFunctionView* values, const capture::EBodyState& start,
                                   const capture::EngagementOptions& options, const RunContext& run) const override {
    return capture::SimulateEngagement(capture::LevelSetGame(game_), target, values ? values->region() : nullptr, start,
                                       options, run);
  }
  void AddEngagementFields(const capture::EngagementResult& /*e*/, json* /*trajectory*/) const override {}

  std::vector<Violation> CheckRequest(const AnalysisRequest& /*r*/) const override { return {}; }

  std::shared_ptr<const GameModel> WithSpeeds(const GameRequest& game) const override {
    return std::make_shared<const ConstantVelocityModel>(game, pursuer_, evader_);  // the same aircraft
  }

 private:
  // The core options of the singular-arc search: the request's search with its integration.
  static DispersalOptions DispersalOptionsOf(const AnalysisRequest& r) {
    DispersalOptions o = r.search;
    o.integration = r.integration;
    return o;
  }

  AircraftModel pursuer_, evader_;
  double altitude_ft_;
  CvGame game_;
};

}  // namespace

std::shared_ptr<const GameModel> MakeConstantVelocityModel(const GameRequest& game, AircraftModel pursuer,
                                                          AircraftModel evader) {
  return std::make_shared<const ConstantVelocityModel>(game, std::move(pursuer), std::move(evader));
}

}  // namespace pkbarrier::api
