// The variable-velocity game model (thesis ch. VI): the VV integrator, the VV dispersal
// search (its ν search, or the singular-arc method when V̇ ≡ 0), the partition as the
// p-axis crossings, and the 5-D level set read on its slice at the start speeds.
#include <algorithm>
#include <memory>
#include <utility>

#include "kinds.h"
#include "pkbarrier/api/errors.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/levelset/vv_game_hamiltonian.h"
#include "pkbarrier/vv/backward.h"
#include "pkbarrier/vv/dispersal.h"
#include "pkbarrier/vv/partition.h"
#include "figures.h"
#include "result_json.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

json VvEBodyJson(const VvEBodyCostate& c) {
  json j = EBodyJson(c.position_heading);
  j["lambda_pursuer_speed"] = N(c.lambda_pursuer_speed, "lambda_pursuer_speed");
  j["lambda_evader_speed"] = N(c.lambda_evader_speed, "lambda_evader_speed");
  return j;
}

json VvXdsJson(const VvGame& vv, const VvDispersalResult& d) {
  return {{"p_ft", N(d.p_ft, "x_ds.p_ft")},
          {"q_ft", N(d.q_ft, "x_ds.q_ft")},
          {"relative_heading_rad", N(d.relative_heading_rad, "x_ds.relative_heading_rad")},
          {"t0_s", N(d.t0_s, "x_ds.t0_s")},
          {"state", FiniteArray(d.x_ds, "x_ds.state")},
          {"pursuer_mach", N(MachNumber(vv.pursuer.aircraft(), d.x_ds[4]), "x_ds.pursuer_mach")},
          {"evader_mach", N(MachNumber(vv.evader.aircraft(), d.x_ds[5]), "x_ds.evader_mach")},
          // Which root (the OpenAPI Xds.root; docs/VARIABLE_VELOCITY.md §5c): the ν search's is
          // not, in general, the continuation of the ch. V point.
          {"root", d.method == VvDispersalMethod::kSingularArc ? "chapter_v_singular_arc" : "rearmost_nu_root"}};
}

json NuSearchCandidateJson(const VvDispersalCandidate& c) {
  return {{"nu", N(c.nu, "candidate.nu")},
          {"branch", c.branch},
          {"theta_rad", N(c.theta_rad, "candidate.theta_rad")},
          {"t0_s", N(c.t0_s, "candidate.t0_s")},
          {"p_ft", N(c.p_ft, "candidate.p_ft")},
          {"relative_heading_rad", N(c.relative_heading_rad, "candidate.relative_heading_rad")},
          {"end_point_spurious", c.end_point_spurious}};
}

json VvBandBinJson(const VvHeadingBandBin& bin) {
  json j = BandBinJson(bin);
  j["pursuer_speed_min_ft_s"] = N(bin.pursuer_speed_min_ft_s, "band.pursuer_speed_min_ft_s");
  j["pursuer_speed_max_ft_s"] = N(bin.pursuer_speed_max_ft_s, "band.pursuer_speed_max_ft_s");
  j["evader_speed_min_ft_s"] = N(bin.evader_speed_min_ft_s, "band.evader_speed_min_ft_s");
  j["evader_speed_max_ft_s"] = N(bin.evader_speed_max_ft_s, "band.evader_speed_max_ft_s");
  return j;
}

json VvCrossingJson(const VvCrossingPoint& c) {
  json j = CrossingJson(c);
  j["pursuer_speed_ft_s"] = N(c.pursuer_speed_ft_s, "crossing.pursuer_speed_ft_s");
  j["evader_speed_ft_s"] = N(c.evader_speed_ft_s, "crossing.evader_speed_ft_s");
  j["pursuer_speed_tf_ft_s"] = N(c.end_speeds.pursuer_ft_s, "crossing.pursuer_speed_tf_ft_s");
  j["evader_speed_tf_ft_s"] = N(c.end_speeds.evader_ft_s, "crossing.evader_speed_tf_ft_s");
  j["hamiltonian"] = N(c.hamiltonian, "crossing.hamiltonian");
  j["max_abs_hamiltonian"] = N(c.max_abs_hamiltonian, "crossing.max_abs_hamiltonian");
  j["ahead_of_x_ds"] = c.ahead_of_x_ds;
  return j;
}

// The 5-D value function and its 3-D slice at the start speeds (game.*.speed_ft_s).
class VvValueFunction : public ValueFunctionView {
 public:
  VvValueFunction(std::shared_ptr<const capture::VvCaptureRegion> vv, double pursuer_speed, double evader_speed)
      : vv_(std::move(vv)), intermediate_(vv_), pursuer_speed_(pursuer_speed), evader_speed_(evader_speed) {
    if (vv_->summary.status == Status::kOk) {
      slice_ = std::make_unique<const capture::CaptureRegion>(vv_->SliceAtSpeeds(pursuer_speed, evader_speed));
    }
  }
  const levelset::LevelSetSummary& summary() const override { return vv_->summary; }
  const capture::CaptureRegion* region() const override { return slice_.get(); }
  const ValueFunctionIntermediate& intermediate() const override { return intermediate_; }
  const std::vector<double>& all_values() const override { return vv_->values; }
  void AddModelFields(json* out) const override {
    // The 5-D grid's speed axes (grid order V_p, V_e, X, Y, ψ) and the slice's speeds.
    (*out)["grid"]["pursuer_speed_ft_s"] = AxisJson(vv_->grid, 0, kFtQuantum);
    (*out)["grid"]["evader_speed_ft_s"] = AxisJson(vv_->grid, 1, kFtQuantum);
    (*out)["grid"]["layout"] =
        "value[(((i_pursuer_speed * evader_speed_nodes + i_evader_speed) * x_nodes + i_x) * y_nodes + i_y) * psi_nodes + i_psi]";
    (*out)["slice_speeds"] = {{"pursuer_ft_s", pursuer_speed_},
                              {"evader_ft_s", evader_speed_},
                              {"note", "p_axis, slices, isosurface, probe_values and capture_volume_ft2_rad are read on the 3-D "
                                       "slice of the 5-D value function at these start speeds"}};
    (*out)["capture_volume_5d"] = vv_->CaptureVolume();
    // The faces of the whole 5-D grid the capture set reaches at any speeds (issue 14 item 2):
    // a narrowed ψ range or X/Y window is sound only while none of its faces is reached here,
    // since the speed dynamics carry what the grid cut off at other speeds into the slice.
    // The speed faces are the box's (the model's domain, outflow-extrapolated: LEVELSET.md).
    (*out)["grid_edges_reached_5d"] =
        GridEdgeNames(capture::CaptureSetAtGridEdges(vv_->grid, vv_->values),
                      {"pursuer_speed", "evader_speed", "x", "y", "psi"});
  }

 private:
  std::shared_ptr<const capture::VvCaptureRegion> vv_;
  ValueFunctionIntermediate intermediate_;
  double pursuer_speed_, evader_speed_;
  std::unique_ptr<const capture::CaptureRegion> slice_;
};

class VariableVelocityModel : public GameModel {
 public:
  VariableVelocityModel(const GameRequest& request, AircraftModel pursuer, AircraftModel evader)
      : game_(VvPlayer(pursuer, request.pursuer.turn_limit), VvPlayer(evader, request.evader.turn_limit)),
        altitude_ft_(request.altitude_ft) {
    try {
      game_.pursuer_speed_tf_ft_s = request.pursuer.speed_ft_s;
      game_.evader_speed_tf_ft_s = request.evader.speed_ft_s;
      game_.target.model = request.target.contour_model;
      game_.target.semi_minor_ft = request.target.SemiMinorFt();
      std::string error;
      if (!game_.IsValid(&error)) throw InternalError("resolved variable-velocity game is invalid: " + error);
      terminal_ = TerminalCvGame(game_);
      if (!terminal_.IsValid(&error)) throw InternalError("resolved game is invalid: " + error);
    } catch (const std::invalid_argument& e) {
      throw InternalError(std::string("resolving the variable-velocity game: ") + e.what());
    }
  }

  VelocityModel velocity_model() const override { return VelocityModel::kVariable; }
  const AircraftModel& aircraft(Player p) const override {
    return p == Player::kPursuer ? game_.pursuer.aircraft() : game_.evader.aircraft();
  }
  const CvGame& terminal_game() const override { return terminal_; }

  json GameJson(AnalysisKind kind, const GameRequest& game) const override {
    // The level-set kinds: the speeds, turn limits and target at the start speeds.
    return IsLevelSetKind(kind) ? LevelSetGameJson(terminal_, game) : VvGameJson(game_, altitude_ft_);
  }
  void AddModelFields(json* document) const override { (*document)["model"] = VelocityModelToString(VelocityModel::kVariable); }

  Outcome Trajectories(const AnalysisRequest& r, const RunLimits& limits, const RunContext& run,
                       json* out) const override {
    VvBackwardIntegrator integrator;
    VvBackwardOptions vv_options;
    return RunTrajectoryList(
        r, terminal_,
        [&](const EndPoint& ep, const BackwardOptions& options, const RunContext& sub) {
          vv_options.common = options;
          const VvTrajectory tr = integrator.Integrate(
              game_, ToVvState(ep.x, game_.pursuer_speed_tf_ft_s, game_.evader_speed_tf_ft_s), ToVvCostate(ep.lambda),
              ep.controls, vv_options, sub);
          return IntegratedTrajectory{TrajectoryJson(tr), tr.status};
        },
        limits, run, out);
  }

  Outcome Dispersal(const AnalysisRequest& r, const RunContext& run, const AnalysisIntermediates& given,
                    AnalysisIntermediates* produced, json* out) const override {
    std::shared_ptr<const VvDispersalResult> shared;
    if (const auto* cached = std::get_if<std::shared_ptr<const VvDispersalResult>>(&given.dispersal)) shared = *cached;
    if (!shared) shared = std::make_shared<const VvDispersalResult>(FindVvDispersalPoint(game_, DispersalOptionsOf(r), run));
    if (produced && shared->status != Status::kCancelled) produced->dispersal = shared;
    const VvDispersalResult& d = *shared;
    (*out)["method"] = VvDispersalMethodToString(d.method);
    (*out)["trajectories_integrated"] = d.trajectories_integrated;
    json candidates = json::array();
    if (d.method == VvDispersalMethod::kNuSearch) {
      for (const VvDispersalCandidate& c : d.candidates) candidates.push_back(NuSearchCandidateJson(c));
    } else {
      // The ch. V search's tangency candidates, and its switch once found.
      for (const SingularArcCandidate& c : d.singular_arc.candidates) candidates.push_back(CandidateJson(c));
      if (d.singular_arc.status == Status::kOk) {
        (*out)["singular_arc"] = CandidateJson(d.singular_arc.arc);
        (*out)["dwell_s"] = N(d.singular_arc.dwell_s, "dwell_s");
        (*out)["exit_sign"] = d.singular_arc.exit_sign;
      }
    }
    (*out)["candidates"] = candidates;
    if (d.status != Status::kOk) return {d.status, d.message};  // x_DS and its trajectories exist only when ok
    (*out)["summary"]["x_ds_p_ft"] = N(d.p_ft, "summary.x_ds_p_ft");
    (*out)["nu_star"] = N(d.nu, "nu_star");
    (*out)["end_point"] = EndPointJson(terminal_, d.end_point);
    (*out)["x_ds"] = VvXdsJson(game_, d);
    (*out)["lambda_t0"] = FiniteArray(d.lambda_t0, "lambda_t0");
    (*out)["lambda_t0_mirror"] = FiniteArray(d.lambda_t0_mirror, "lambda_t0_mirror");
    (*out)["lambda_t0_ebody"] = VvEBodyJson(d.lambda_t0_ebody);
    (*out)["lambda_t0_ebody_mirror"] = VvEBodyJson(d.lambda_t0_ebody_mirror);
    (*out)["trajectories"] = XdsTrajectoriesJson(terminal_, d.end_point, d.trajectory, d.mirror);
    return {d.status, d.message};
  }

  // The CV document's layout with the VV fields; no BUP circle (a CV construction) and a
  // projection only when x_DS bounds the p-axis interval.
  Outcome Partition(const AnalysisRequest& r, const RunContext& run, const AnalysisIntermediates& given,
                    AnalysisIntermediates* produced, json* out) const override {
    VvPartitionOptions options;
    options.dispersal = DispersalOptionsOf(r);
    static_cast<PartitionBandOptions&>(options) = r.band.options;
    options.band_nus = r.band.nu.Values();
    options.end_speeds = r.band.end_speeds;
    std::shared_ptr<const VvDispersalResult> dispersal;
    const std::shared_ptr<const EndPointSet> end_points = PartitionInputs(
        given, produced, [&] { return FindVvDispersalPoint(game_, options.dispersal, run.Within(0.0, 0.4)); }, terminal_,
        options.band_nus, options.dispersal.end_points, run, &dispersal);
    const VvPartitionResult p = ComputeVvPartition(game_, options, run.Within(0.45, 1.0), dispersal.get(), end_points.get());
    (*out)["method"] = "nu_family";
    (*out)["trajectories_integrated"] = p.trajectories_integrated;
    const VvDispersalResult& d = p.dispersal;
    json dj = {{"status", StatusToString(d.status)}, {"message", d.message}, {"method", VvDispersalMethodToString(d.method)}};
    if (d.status == Status::kOk) {
      dj["nu_star"] = N(d.nu, "dispersal.nu_star");
      dj["x_ds"] = VvXdsJson(game_, d);
      dj["lambda_t0"] = FiniteArray(d.lambda_t0, "dispersal.lambda_t0");
      (*out)["summary"]["x_ds_p_ft"] = N(d.p_ft, "summary.x_ds_p_ft");
    }
    (*out)["dispersal"] = dj;
    if (p.status != Status::kOk) return {p.status, p.message};  // the band is incomplete or absent
    SetPartitionFigures(p, p.x_ds_p_ft, &(*out)["summary"]);
    json band = json::array(), crossings = json::array();
    for (const VvHeadingBandBin& bin : p.band) band.push_back(VvBandBinJson(bin));
    for (const VvCrossingPoint& c : p.crossings) crossings.push_back(VvCrossingJson(c));
    json axis = {{"interval_bounded_by_x_ds", p.interval_bounded_by_x_ds},
                 {"x_ds_p_ft", N(p.x_ds_p_ft, "p_axis.x_ds_p_ft")},
                 {"front_p_ft", N(p.front_p_ft, "p_axis.front_p_ft")},
                 {"band_p_min_ft", N(p.band_p_min_ft, "p_axis.band_p_min_ft")},
                 {"band_p_max_ft", N(p.band_p_max_ft, "p_axis.band_p_max_ft")},
                 {"heading_band", band},
                 {"crossings", crossings},
                 {"crossings_behind_x_ds", p.crossings_behind_x_ds},
                 {"crossings_ahead_of_x_ds", p.crossings_ahead_of_x_ds},
                 {"trajectories_out_of_domain", p.trajectories_out_of_domain},
                 {"trajectories_without_crossing", p.trajectories_without_crossing},
                 {"trajectories_failed", p.trajectories_failed}};
    if (p.interval_bounded_by_x_ds) {
      // The ch. V interval [x_DS, x_PB] and its projection exist only then.
      axis["rear_p_ft"] = N(p.x_ds_p_ft, "p_axis.rear_p_ft");
      axis["crossings_outside_interval"] = p.crossings_outside_interval;
      (*out)["pq_projection"] = ProjectionJson(p.projection);
    }
    (*out)["p_axis"] = axis;
    return {p.status, p.message};
  }

  std::unique_ptr<ValueFunctionView> ValueFunction(const GameRequest& game, const CaptureComputationRequest& c,
                                                   const RunContext& run, const AnalysisIntermediates& given,
                                                   AnalysisIntermediates* produced) const override {
    std::shared_ptr<const capture::VvCaptureRegion> vv;
    if (const auto* cached = std::get_if<std::shared_ptr<const capture::VvCaptureRegion>>(&given.value_function)) vv = *cached;
    if (!vv) {
      std::string error;
      if (!c.grid.IsValid(&error)) throw InternalError("resolved variable-velocity grid is invalid: " + error);
      vv = std::make_shared<const capture::VvCaptureRegion>(
          capture::ComputeVvCaptureRegion(game_, ResolveCaptureTarget(game, c), c.grid, c.solver, run));
    }
    if (produced) produced->value_function = vv;
    return std::make_unique<VvValueFunction>(std::move(vv), game.pursuer.speed_ft_s, game.evader.speed_ft_s);
  }

  double LevelSetRate(const CaptureComputationRequest& c) const override {
    const levelset::VvGameHamiltonian hamiltonian(game_);
    return api::LevelSetRate(hamiltonian, c.grid.MakeGrid(game_), levelset::kVvX, levelset::kVvY);
  }

  capture::EngagementResult Engage(const GameRequest& game, const capture::CaptureTarget& target,
                                   const ValueFunctionView* values, const capture::EBodyState& start,
                                   const capture::EngagementOptions& options, const RunContext& run) const override {
    const capture::VvCaptureRegion* vv = nullptr;
    if (values) {
      if (const auto* v = std::get_if<std::shared_ptr<const capture::VvCaptureRegion>>(&values->intermediate())) vv = v->get();
    }
    return capture::SimulateVvEngagement(game_, target, vv, start, game.pursuer.speed_ft_s, game.evader.speed_ft_s,
                                         options, run);
  }
  void AddEngagementFields(const capture::EngagementResult& e, json* trajectory) const override {
    json vp = json::array(), ve = json::array();
    for (const capture::EngagementSample& s : e.samples) {
      vp.push_back(Round(s.pursuer_speed_ft_s, kFtQuantum));
      ve.push_back(Round(s.evader_speed_ft_s, kFtQuantum));
    }
    (*trajectory)["speeds"] = {{"pursuer_ft_s", vp}, {"evader_ft_s", ve}};
  }

  // Each band.end_speeds pair is the game at those end speeds (ComputeVvPartition's check).
  std::vector<Violation> CheckRequest(const AnalysisRequest& r) const override {
    std::vector<Violation> out;
    if (r.kind != AnalysisKind::kPartition) return out;
    VvGame g = game_;
    for (std::size_t i = 0; i < r.band.end_speeds.size(); ++i) {
      g.pursuer_speed_tf_ft_s = r.band.end_speeds[i].pursuer_ft_s;
      g.evader_speed_tf_ft_s = r.band.end_speeds[i].evader_ft_s;
      std::string error;
      if (!g.IsValid(&error)) out.push_back({"/band/end_speeds/" + std::to_string(i), "is not usable: " + error, nullptr});
    }
    return out;
  }

  std::shared_ptr<const GameModel> WithSpeeds(const GameRequest& game) const override {
    return std::make_shared<const VariableVelocityModel>(game, game_.pursuer.aircraft(), game_.evader.aircraft());
  }

 private:
  // The core options of the VV x_DS: the ν search of F(ν) = ψ at the first q = 0 crossing
  // on [nu_min, nu_max], and the singular-arc method of ch. V (V̇ ≡ 0 for both players) on
  // [nu_min, min(nu_max, −0.001)] with the dwell settings.
  static VvDispersalOptions DispersalOptionsOf(const AnalysisRequest& r) {
    const DispersalOptions& s = r.search;
    VvDispersalOptions o;
    o.nu_min = s.nu_min;
    o.nu_max = s.nu_max;
    o.nu_samples = s.nu_samples;
    o.search_horizon_s = s.search_horizon_s;
    o.integration.common = r.integration;
    o.singular_arc = s;
    o.singular_arc.nu_max = std::min(s.nu_max, kVvSingularArcNuMax);
    return o;
  }

  VvGame game_;
  CvGame terminal_;
  double altitude_ft_;
};

}  // namespace

std::shared_ptr<const GameModel> MakeVariableVelocityModel(const GameRequest& game, AircraftModel pursuer,
                                                          AircraftModel evader) {
  return std::make_shared<const VariableVelocityModel>(game, std::move(pursuer), std::move(evader));
}

}  // namespace pkbarrier::api
