// The canonical request (request.h): defaults filled, only the fields of the kind.
#include "pkbarrier/api/json_output.h"
#include "pkbarrier/api/request.h"
#include "capture_request.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

json ValueListJson(const ValueList& v, const std::string& what) {
  if (v.is_range) {
    return {{"min", FiniteNumber(v.min, what + "/min")},
            {"max", FiniteNumber(v.max, what + "/max")},
            {"count", v.count}};
  }
  json out = json::array();
  for (double d : v.values) out.push_back(FiniteNumber(d, what));
  return out;
}

// vv: variable_velocity, whose players always carry their full aircraft (thrust and drag
// are used with a turn-limit override too); the CV form is unchanged from v1.
json PlayerJson(const PlayerRequest& p, bool vv, const std::string& what) {
  json out = {{"speed_ft_s", FiniteNumber(p.speed_ft_s, what + "/speed_ft_s")}};
  const AircraftParameters& a = p.aircraft;
  if (vv) {
    out["aircraft"] = {{"weight_lb", a.weight_lb},
                       {"wing_area_ft2", a.wing_area_ft2},
                       {"pilot_load_limit", a.pilot_load_limit},
                       {"cd0", a.cd0},
                       {"k1", a.k1},
                       {"k2", a.k2},
                       {"thrust_a_lb", a.thrust_a_lb},
                       {"thrust_b_lb_per_ft", a.thrust_b_lb_per_ft},
                       {"thrust_c_lb_per_ft_s", a.thrust_c_lb_per_ft_s},
                       {"lift_n0", a.lift_n0},
                       {"lift_slope_per_ft_s", a.lift_slope_per_ft_s},
                       {"lift_slope_altitude_per_kft", a.lift_slope_altitude_per_kft},
                       {"lift_reference_speed_ft_s", a.lift_reference_speed_ft_s},
                       {"max_mach", a.max_mach}};
  }
  switch (p.turn_limit.kind) {
    case TurnLimit::Kind::kAircraftModel:
      if (!vv) {
        out["aircraft"] = {{"weight_lb", a.weight_lb},
                           {"wing_area_ft2", a.wing_area_ft2},
                           {"pilot_load_limit", a.pilot_load_limit}};
      }
      break;
    case TurnLimit::Kind::kLoadFactor:
      out["load_factor_max"] = p.turn_limit.value;
      break;
    case TurnLimit::Kind::kTurnRate:
      out["turn_rate_rad_s"] = p.turn_limit.value;
      break;
  }
  return out;
}

}  // namespace

json Canonicalize(const AnalysisRequest& r) {
  json out;
  out["kind"] = AnalysisKindToString(r.kind);
  const GameRequest& g = r.game;
  json target = {{"contour_model",
                  {{"offset_ft", g.target.contour_model.offset_ft},
                   {"eccentricity", g.target.contour_model.eccentricity_k},
                   {"zero_contour_semi_minor_ft", g.target.contour_model.zero_contour_semi_minor_ft}}}};
  if (g.target.given_as_pk) {
    target["pk"] = g.target.pk;
  } else {
    target["contour_semi_minor_ft"] = g.target.contour_semi_minor_ft;
  }
  // The level-set kinds name the target's type and its δ (the others have no choice).
  const bool level_set = r.kind == AnalysisKind::kCaptureRegion || r.kind == AnalysisKind::kSimulate;
  if (level_set && g.target.shape == capture::TargetShape::kCircle) {
    target = {{"type", "circle"}, {"radius_ft", g.target.radius_ft}};
  } else if (level_set) {
    target["type"] = "pk_contour";
    target["boresight_tolerance_deg"] = g.target.boresight_tolerance_deg;
  }
  out["game"] = {{"model", g.model},
                 {"altitude_ft", g.altitude_ft},
                 {"pursuer", PlayerJson(g.pursuer, g.IsVariableVelocity(), "/game/pursuer")},
                 {"evader", PlayerJson(g.evader, g.IsVariableVelocity(), "/game/evader")},
                 {"target", target}};
  const IntegrationRequest& in = r.integration;
  json integration = {{"rtol", in.rtol}, {"sample_spacing_s", in.sample_spacing_s}, {"max_steps", in.max_steps}};
  auto search = [&r]() {
    const SearchRequest& s = r.search;
    return json{{"nu_min", s.nu_min},         {"nu_max", s.nu_max},
                {"nu_samples", s.nu_samples}, {"max_dwell_s", s.max_dwell_s},
                {"dwell_samples", s.dwell_samples}, {"horizon_s", s.horizon_s}};
  };
  switch (r.kind) {
    case AnalysisKind::kEndpoints: {
      const EndpointsRequest& e = r.endpoints;
      out["nu"] = ValueListJson(e.nu, "/nu");
      out["forward_check_s"] = e.forward_check_s;
      if (e.has_loci) {
        out["loci"] = {{e.loci_by_pk ? "pk" : "contour_semi_minor_ft", ValueListJson(e.loci, "/loci")}};
      }
      break;
    }
    case AnalysisKind::kTrajectories: {
      const TrajectoriesRequest& t = r.trajectories;
      integration["horizon_s"] = in.horizon_s;
      out["integration"] = integration;
      if (t.by_end_point) {
        json eps = json::array();
        for (const EndPointSelector& s : t.end_points) {
          eps.push_back({{"nu", s.nu}, {"half_plane", HalfPlaneToString(s.half_plane)}, {"branch", s.branch}});
        }
        out["end_points"] = eps;
      } else {
        out["nu"] = ValueListJson(t.nu, "/nu");
      }
      json stop = {{"q_crossing", t.stop_q_crossing}};
      if (t.box) {
        stop["box"] = {{"p_min_ft", t.box->p_min_ft},
                       {"p_max_ft", t.box->p_max_ft},
                       {"q_min_ft", t.box->q_min_ft},
                       {"q_max_ft", t.box->q_max_ft}};
      }
      out["stop"] = stop;
      break;
    }
    case AnalysisKind::kDispersal:
      out["integration"] = integration;
      out["search"] = search();
      break;
    case AnalysisKind::kPartition:
      out["integration"] = integration;
      out["search"] = search();
      out["band"] = {{"nu", ValueListJson(r.band.nu, "/band/nu")},
                     {"bins", r.band.bins},
                     {"horizon_s", r.band.horizon_s}};
      if (g.IsVariableVelocity()) {
        // No singular-arc family; the end-speed pairs (the game's own by default).
        json speeds = json::array();
        for (const VvEndSpeeds& s : r.band.end_speeds) {
          speeds.push_back({{"pursuer_ft_s", s.pursuer_ft_s}, {"evader_ft_s", s.evader_ft_s}});
        }
        out["band"]["end_speeds"] = speeds;
      } else {
        out["band"]["singular_family_samples"] = r.band.singular_family_samples;
      }
      break;
    case AnalysisKind::kCaptureRegion:
      out.update(CanonicalCaptureRegion(r.capture_region));
      break;
    case AnalysisKind::kSimulate:
      out.update(CanonicalSimulate(r.simulate));
      break;
  }
  RequireFinite(out);
  return out;
}

}  // namespace pkbarrier::api
