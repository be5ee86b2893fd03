// The canonical request (resolved_analysis.h): defaults filled, only the fields of the kind,
// each option set written by the table that reads it (option_tables.h).
#include "canonical.h"

#include "option_tables.h"
#include "pkbarrier/api/json_output.h"
#include "value_list.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;
using options::WriteOptions;

// The variable-velocity model's players always carry their whole aircraft (thrust and drag
// are used with a turn-limit override too); the constant-velocity form is unchanged from v1.
json PlayerJson(const PlayerRequest& p, VelocityModel model, const std::string& what) {
  json out = {{"speed_ft_s", FiniteNumber(p.speed_ft_s, what + "/speed_ft_s")}};
  const bool vv = model == VelocityModel::kVariable;
  if (vv || p.turn_limit.kind == TurnLimit::Kind::kAircraftModel) {
    out["aircraft"] = WriteOptions(options::AircraftTable(model), p.aircraft);
  }
  if (p.turn_limit.kind == TurnLimit::Kind::kLoadFactor) out["load_factor_max"] = p.turn_limit.value;
  if (p.turn_limit.kind == TurnLimit::Kind::kTurnRate) out["turn_rate_rad_s"] = p.turn_limit.value;
  return out;
}

json TargetJson(const TargetRequest& t, bool level_set) {
  // The level-set kinds name the target's type and its δ (the others have no choice).
  if (level_set && t.shape == capture::TargetShape::kCircle) return {{"type", "circle"}, {"radius_ft", t.radius_ft}};
  json target = {{"contour_model", WriteOptions(options::ContourModelTable(), t.contour_model)}};
  if (t.given_as_pk) {
    target["pk"] = t.pk;
  } else {
    target["contour_semi_minor_ft"] = t.contour_semi_minor_ft;
  }
  if (level_set) {
    target["type"] = "pk_contour";
    target["boresight_tolerance_deg"] = t.boresight_tolerance_deg;
  }
  return target;
}

json TrajectoriesJson(const TrajectoriesRequest& t) {
  json out;
  if (t.by_end_point) {
    json eps = json::array();
    for (const EndPointSelector& s : t.end_points) {
      eps.push_back({{"nu", s.nu}, {"half_plane", HalfPlaneToString(s.half_plane)}, {"branch", s.branch}});
    }
    out["end_points"] = eps;
  } else {
    out["nu"] = ValueListJson(t.nu, "/nu");
  }
  json stop = WriteOptions(options::StopTable(), t);
  if (t.box) stop["box"] = WriteOptions(options::BoxTable(), *t.box);
  out["stop"] = stop;
  return out;
}

json BandJson(const BandRequest& b, VelocityModel model) {
  json band = WriteOptions(options::BandTable(model), b);
  band["nu"] = ValueListJson(b.nu, "/band/nu");
  if (model == VelocityModel::kVariable) {
    json speeds = json::array();
    for (const VvEndSpeeds& s : b.end_speeds) speeds.push_back({{"pursuer_ft_s", s.pursuer_ft_s}, {"evader_ft_s", s.evader_ft_s}});
    band["end_speeds"] = speeds;
  }
  return band;
}

json CaptureComputationJson(const CaptureComputationRequest& c, VelocityModel model) {
  const capture::CaptureGridSpec& g = c.grid.position_heading;
  json grid = {{"x_ft", {{"min", g.x_min_ft}, {"max", g.x_max_ft}, {"nodes", g.x_nodes}}},
               {"y_ft", {{"min", g.y_min_ft}, {"max", g.y_max_ft}, {"nodes", g.y_nodes}}},
               {"psi_nodes", g.psi_nodes}};
  if (!g.psi_periodic) grid["psi_deg"] = {{"min", c.psi_min_deg}, {"max", c.psi_max_deg}};
  if (model == VelocityModel::kVariable) {
    const capture::VvCaptureGridSpec& s = c.grid;
    grid["pursuer_speed_ft_s"] = {{"min", s.pursuer_speed_min_ft_s}, {"max", s.pursuer_speed_max_ft_s}, {"nodes", s.pursuer_speed_nodes}};
    grid["evader_speed_ft_s"] = {{"min", s.evader_speed_min_ft_s}, {"max", s.evader_speed_max_ft_s}, {"nodes", s.evader_speed_nodes}};
  }
  json out = WriteOptions(options::ComputationTable(), c);
  out["grid"] = grid;
  out["scheme"] = WriteOptions(options::SchemeTable(), c);
  out["convergence"] = WriteOptions(options::ConvergenceTable(), c);
  return out;
}

json CaptureRegionJson(const CaptureRegionRequest& r, VelocityModel model) {
  json out = CaptureComputationJson(r.computation, model);
  if (!r.probe.empty()) {
    json probe = json::array();
    for (const auto& x : r.probe) probe.push_back({x[0], x[1], x[2]});
    out["probe"] = probe;
  }
  out["slices"] = {{"psi_deg", r.slice_psi_deg}};
  out["output"] = WriteOptions(options::OutputTable(), r);
  return out;
}

json SimulateJson(const SimulateRequest& r, VelocityModel model) {
  json out = WriteOptions(options::EngagementTable(), r.engagement);
  out["start"] = WriteOptions(options::StartTable(), r.start);
  out["strategies"] = WriteOptions(options::StrategiesTable(), r.engagement);
  // The value function matters only to an optimal strategy: without one it is not part of
  // the request's identity (it is validated, then dropped).
  if (r.UsesValueFunction()) out["capture_region"] = CaptureComputationJson(r.value_function, model);
  return out;
}

// −0.0 written as 0 everywhere (the readers already read it so, request_reader.h ReadDouble;
// this covers the numbers the validation computes): equal requests, equal hashes.
void ZerosWithoutSign(json* j) {
  if (j->is_number_float()) {
    if (j->get<double>() == 0.0) *j = 0.0;
  } else if (j->is_structured()) {
    for (auto& e : *j) ZerosWithoutSign(&e);
  }
}

}  // namespace

json Canonicalize(const AnalysisRequest& r) {
  json out;
  out["kind"] = AnalysisKindToString(r.kind);
  const GameRequest& g = r.game;
  out["game"] = WriteOptions(options::GameTable(), g);
  out["game"]["model"] = VelocityModelToString(g.model);
  out["game"]["pursuer"] = PlayerJson(g.pursuer, g.model, "/game/pursuer");
  out["game"]["evader"] = PlayerJson(g.evader, g.model, "/game/evader");
  out["game"]["target"] = TargetJson(g.target, IsLevelSetKind(r.kind));
  const bool own_horizon = r.kind == AnalysisKind::kTrajectories;
  switch (r.kind) {
    case AnalysisKind::kEndpoints: {
      const EndpointsRequest& e = r.endpoints;
      out.update(WriteOptions(options::EndpointsTable(), e.options));
      out["nu"] = ValueListJson(e.nu, "/nu");
      if (e.has_loci) out["loci"] = {{e.loci_by_pk ? "pk" : "contour_semi_minor_ft", ValueListJson(e.loci, "/loci")}};
      break;
    }
    case AnalysisKind::kTrajectories:
      out.update(TrajectoriesJson(r.trajectories));
      break;
    case AnalysisKind::kDispersal:
    case AnalysisKind::kPartition:
      out["search"] = WriteOptions(options::SearchTable(g.model), r.search);
      if (r.kind == AnalysisKind::kPartition) out["band"] = BandJson(r.band, g.model);
      break;
    case AnalysisKind::kCaptureRegion:
      out.update(CaptureRegionJson(r.capture_region, g.model));
      break;
    case AnalysisKind::kSimulate:
      out.update(SimulateJson(r.simulate, g.model));
      break;
  }
  if (r.kind == AnalysisKind::kTrajectories || r.kind == AnalysisKind::kDispersal || r.kind == AnalysisKind::kPartition) {
    out["integration"] = WriteOptions(options::IntegrationTable(own_horizon), r.integration);
  }
  ZerosWithoutSign(&out);
  RequireFinite(out);
  return out;
}

}  // namespace pkbarrier::api
