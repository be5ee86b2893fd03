// The JSON of core's result types (result_json.h).
#include "result_json.h"

#include <cmath>
#include <optional>

#include "pkbarrier/capture/capture_region.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

json PlayerJson(double speed, double u_max, double gravity) {
  return {{"speed_ft_s", N(speed, "speed_ft_s")},
          {"u_max", N(u_max, "u_max")},
          {"turn_rate_max_rad_s", N(gravity * u_max / speed, "turn_rate_max_rad_s")},
          {"load_factor_max", N(std::sqrt(u_max * u_max + 1.0), "load_factor_max")}};
}

json TargetJson(const TerminalContour& t) {
  const PkContourModel& m = t.model;
  return {{"pk", N(t.Pk(), "target.pk")},
          {"contour_semi_minor_ft", N(t.semi_minor_ft, "target.contour_semi_minor_ft")},
          {"offset_ft", N(m.offset_ft, "target.offset_ft")},
          {"eccentricity", N(m.eccentricity_k, "target.eccentricity")},
          {"zero_contour_semi_minor_ft", N(m.zero_contour_semi_minor_ft, "target.zero_contour_semi_minor_ft")}};
}

// One VV player: its turn limit at the end speed V(t_f), its speed domain and corner
// speed, and its drag (A-18..A-21) and thrust terms.
json VvPlayerJson(const VvPlayer& p, double speed_tf, double gravity) {
  const AircraftModel& a = p.aircraft();
  const double u_max = p.MaxTurnControl(speed_tf);
  const std::optional<double> corner = p.CornerSpeed();
  return {{"speed_tf_ft_s", N(speed_tf, "speed_tf_ft_s")},
          {"mach_tf", N(MachNumber(a, speed_tf), "mach_tf")},
          {"u_max_tf", N(u_max, "u_max_tf")},
          {"turn_rate_max_tf_rad_s", N(gravity * u_max / speed_tf, "turn_rate_max_tf_rad_s")},
          {"load_factor_max_tf", N(std::sqrt(u_max * u_max + 1.0), "load_factor_max_tf")},
          {"min_speed_ft_s", N(a.MinSpeed(), "min_speed_ft_s")},
          {"max_speed_ft_s", N(a.MaxSpeed(), "max_speed_ft_s")},
          {"corner_speed_ft_s", corner ? N(*corner, "corner_speed_ft_s") : json(nullptr)},
          {"weight_lb", N(a.parameters().weight_lb, "weight_lb")},
          {"drag_a3_lb_s2_per_ft2", N(a.A3(), "drag_a3")},
          {"drag_a4_lb_ft2_per_s2", N(a.A4(), "drag_a4")},
          {"drag_a5_lb_ft6_per_s6", N(a.A5(), "drag_a5")},
          {"thrust_tf_lb", N(a.Thrust(speed_tf), "thrust_tf_lb")},
          {"speed_dynamics", p.HasSpeedDynamics()}};
}

}  // namespace

json CvGameJson(const CvGame& g, double altitude_ft) {
  return {{"altitude_ft", N(altitude_ft, "altitude_ft")},
          {"pursuer", PlayerJson(g.pursuer_speed_ft_s, g.pursuer_u_max, g.gravity_ft_s2)},
          {"evader", PlayerJson(g.evader_speed_ft_s, g.evader_u_max, g.gravity_ft_s2)},
          {"target", TargetJson(g.target)}};
}

json VvGameJson(const VvGame& g, double altitude_ft) {
  return {{"altitude_ft", N(altitude_ft, "altitude_ft")},
          {"pursuer", VvPlayerJson(g.pursuer, g.pursuer_speed_tf_ft_s, g.gravity_ft_s2)},
          {"evader", VvPlayerJson(g.evader, g.evader_speed_tf_ft_s, g.gravity_ft_s2)},
          {"target", TargetJson(g.target)}};
}

json LevelSetGameJson(const CvGame& cv, const GameRequest& g) {
  const levelset::CvGameParameters p = capture::LevelSetGame(cv);
  json target;
  if (g.target.shape == capture::TargetShape::kCircle) {
    target = {{"type", "circle"}, {"radius_ft", g.target.radius_ft}};
  } else {
    const PkContourModel& m = g.target.contour_model;
    target = {{"type", "pk_contour"},
              {"pk", PkFromSemiMinor(m, g.target.SemiMinorFt())},
              {"contour_semi_minor_ft", g.target.SemiMinorFt()},
              {"offset_ft", m.offset_ft},
              {"eccentricity", m.eccentricity_k},
              {"zero_contour_semi_minor_ft", m.zero_contour_semi_minor_ft},
              {"boresight_tolerance_deg", g.target.boresight_tolerance_deg}};
  }
  auto player = [](double speed, double u_max, double turn_rate) {
    return json{{"speed_ft_s", speed},
                {"u_max", u_max},
                {"turn_rate_max_rad_s", turn_rate},
                {"load_factor_max", std::sqrt(u_max * u_max + 1.0)}};
  };
  return {{"altitude_ft", g.altitude_ft},
          {"pursuer", player(p.pursuer_speed, cv.pursuer_u_max, p.pursuer_max_turn)},
          {"evader", player(p.evader_speed, cv.evader_u_max, p.evader_max_turn)},
          {"target", target}};
}

json EndPointJson(const CvGame& game, const EndPoint& ep) {
  const EBodyPosition pq = ToEBody(game.target.model, ep.x[0], ep.x[1], ep.x[3]);
  return {{"nu", N(ep.nu, "end_point.nu")},
          {"half_plane", HalfPlaneToString(ep.half_plane)},
          {"branch", ep.branch},
          {"theta_rad", N(ep.theta_rad, "end_point.theta_rad")},
          {"x1_ft", N(ep.x[0], "end_point.x1_ft")},
          {"x2_ft", N(ep.x[1], "end_point.x2_ft")},
          {"x3_rad", N(ep.x[2], "end_point.x3_rad")},
          {"x4_rad", N(ep.x[3], "end_point.x4_rad")},
          {"p_ft", N(pq.p_ft, "end_point.p_ft")},
          {"q_ft", N(pq.q_ft, "end_point.q_ft")},
          {"lambda", FiniteArray(ep.lambda, "end_point.lambda")},
          {"controls",
           {{"pursuer", N(ep.controls.pursuer, "end_point.controls.pursuer")},
            {"evader", N(ep.controls.evader, "end_point.controls.evader")}}},
          {"hamiltonian_residual", N(ep.hamiltonian_residual, "end_point.hamiltonian_residual")},
          {"inside_envelope", ep.inside_envelope},
          {"spurious", ep.spurious},
          {"forward_check",
           {{"pk_rate_per_s", N(ep.forward.pk_rate_per_s, "forward_check.pk_rate_per_s")},
            {"pk_gain", N(ep.forward.pk_gain, "forward_check.pk_gain")},
            {"time_to_locus_s", ep.forward.time_to_locus_s >= 0.0
                                    ? N(ep.forward.time_to_locus_s, "forward_check.time_to_locus_s")
                                    : json(nullptr)},
            {"boresight_holdable", ep.forward.boresight_holdable},
            {"pk_increases", ep.forward.pk_increases}}}};
}

void AddModelFields(const TrajectoryPoint& s, json* j) {
  (*j)["u_p"] = N(s.u_p, "sample.u_p");
  (*j)["u_e"] = N(s.u_e, "sample.u_e");
}
void AddModelFields(const VvTrajectoryPoint& s, json* j) {
  (*j)["u_p"] = N(s.controls.pursuer, "sample.u_p");
  (*j)["u_e"] = N(s.controls.evader, "sample.u_e");
  (*j)["pursuer_arc"] = VvControlArcToString(s.controls.pursuer_arc);
  (*j)["evader_arc"] = VvControlArcToString(s.controls.evader_arc);
  (*j)["pursuer_mach"] = N(s.pursuer_mach, "sample.pursuer_mach");
  (*j)["evader_mach"] = N(s.evader_mach, "sample.evader_mach");
}
void AddModelFields(const Trajectory& /*t*/, json* /*j*/) {}
void AddModelFields(const VvTrajectory& t, json* j) {
  (*j)["max_interior_control_residual"] =
      N(t.max_interior_control_residual, "trajectory.max_interior_control_residual");
  (*j)["speed_range"] = {{"pursuer_min_ft_s", N(t.min_pursuer_speed_ft_s, "trajectory.speed_range")},
                         {"pursuer_max_ft_s", N(t.max_pursuer_speed_ft_s, "trajectory.speed_range")},
                         {"evader_min_ft_s", N(t.min_evader_speed_ft_s, "trajectory.speed_range")},
                         {"evader_max_ft_s", N(t.max_evader_speed_ft_s, "trajectory.speed_range")}};
}

EndPoint MirrorEndPoint(const CvGame& game, const EndPoint& end_point) {
  EndPoint mirror = end_point;
  mirror.nu = -end_point.nu;
  mirror.half_plane = HalfPlane::kLower;
  mirror.x = MirrorState(end_point.x);
  mirror.lambda = MirrorCostate(end_point.lambda);
  mirror.controls = TerminalControls(game, mirror.x, mirror.lambda);
  return mirror;
}

json EBodyJson(const EBodyCostate& c) {
  return {{"lambda_p", N(c.lambda_p, "lambda_p")},
          {"lambda_q", N(c.lambda_q, "lambda_q")},
          {"lambda_psi", N(c.lambda_psi, "lambda_psi")},
          {"lambda_rotation", N(c.lambda_rotation, "lambda_rotation")}};
}

json CandidateJson(const SingularArcCandidate& c) {
  return {{"nu", N(c.nu, "singular_arc.nu")},
          {"branch", c.branch},
          {"theta_rad", N(c.theta_rad, "singular_arc.theta_rad")},
          {"enter_time_s", N(c.enter_time_s, "singular_arc.enter_time_s")},
          {"x_enter", FiniteArray(c.x_enter, "singular_arc.x_enter")},
          {"lambda_enter", FiniteArray(c.lambda_enter, "singular_arc.lambda_enter")},
          {"lambda3_residual", N(c.lambda3_residual, "singular_arc.lambda3_residual")},
          {"kelley_cosine", N(c.kelley_cosine, "singular_arc.kelley_cosine")},
          {"kelley_ok", c.kelley_ok},
          {"end_point_spurious", c.end_point_spurious}};
}

json XdsJson(const DispersalPoint& x) {
  return {{"p_ft", N(x.p_ft, "x_ds.p_ft")},
          {"q_ft", N(x.q_ft, "x_ds.q_ft")},
          {"relative_heading_rad", N(x.relative_heading_rad, "x_ds.relative_heading_rad")},
          {"t0_s", N(x.t0_s, "x_ds.t0_s")},
          {"state", FiniteArray(x.x, "x_ds.state")}};
}

json BandBinJson(const HeadingBandBin& bin) {
  return {{"p_min_ft", N(bin.p_min_ft, "band.p_min_ft")},
          {"p_max_ft", N(bin.p_max_ft, "band.p_max_ft")},
          {"count", bin.count},
          {"heading_min_rad", N(bin.heading_min_rad, "band.heading_min_rad")},
          {"heading_max_rad", N(bin.heading_max_rad, "band.heading_max_rad")}};
}

json CrossingJson(const PAxisCrossing& c) {
  return {{"p_ft", N(c.p_ft, "crossing.p_ft")},
          {"relative_heading_rad", N(c.relative_heading_rad, "crossing.relative_heading_rad")},
          {"t_s", N(c.t_s, "crossing.t_s")},
          {"nu", N(c.nu, "crossing.nu")},
          {"branch", c.branch},
          {"mirrored", c.mirrored},
          {"within_interval", c.within_interval}};
}

json ProjectionJson(const std::vector<PqPoint>& polygon) {
  json projection = json::array();
  for (const PqPoint& q : polygon) {
    projection.push_back({{"p_ft", N(q.p_ft, "pq_projection.p_ft")}, {"q_ft", N(q.q_ft, "pq_projection.q_ft")}});
  }
  return projection;
}

}  // namespace pkbarrier::api
