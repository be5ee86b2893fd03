// RunAnalysis: request → core call → result document (contract v1, api/README.md).
#include "pkbarrier/api/analysis.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "pkbarrier/backward.h"
#include "pkbarrier/dispersal.h"
#include "pkbarrier/endpoints.h"
#include "pkbarrier/partition.h"
#include "pkbarrier/status.h"
#include "pkbarrier/vv/backward.h"
#include "pkbarrier/vv/dispersal.h"
#include "pkbarrier/vv/partition.h"
#include "pkbarrier/api/errors.h"
#include "pkbarrier/api/json_output.h"
#include "pkbarrier/api/version.h"
#include "capture_analysis.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

json N(double v, const char* what) { return FiniteNumber(v, what); }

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

json GameJson(const CvGame& g, double altitude_ft) {
  return {{"altitude_ft", N(altitude_ft, "altitude_ft")},
          {"pursuer", PlayerJson(g.pursuer_speed_ft_s, g.pursuer_u_max, g.gravity_ft_s2)},
          {"evader", PlayerJson(g.evader_speed_ft_s, g.evader_u_max, g.gravity_ft_s2)},
          {"target", TargetJson(g.target)}};
}

// ---- variable velocity (ch. VI) --------------------------------------------------------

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

json VvGameJson(const VvGame& g, double altitude_ft) {
  return {{"altitude_ft", N(altitude_ft, "altitude_ft")},
          {"pursuer", VvPlayerJson(g.pursuer, g.pursuer_speed_tf_ft_s, g.gravity_ft_s2)},
          {"evader", VvPlayerJson(g.evader, g.evader_speed_tf_ft_s, g.gravity_ft_s2)},
          {"target", TargetJson(g.target)}};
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

// ---- trajectories, both models ----------------------------------------------------------
// One builder each for samples, events and trajectories, over the CV (Trajectory*) and VV
// (VvTrajectory*) types; the model's own fields come from the AddModelFields overloads,
// written where the VV ones always stood (fields are checked for finiteness in order).
// VV: x and λ are 6-vectors: x5 = V_p, x6 = V_e (ft/s), λ5, λ6 (s/ft).

const char* ToString(EventKind kind) { return EventKindToString(kind); }
const char* ToString(Termination t) { return TerminationToString(t); }

// A sample's controls; VV adds the arcs and Mach numbers.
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
// A trajectory's summary: nothing more for CV; VV adds the interior-control residual and
// the speed range.
void AddModelFields(const Trajectory& /*t*/, json* /*j*/) {}
void AddModelFields(const VvTrajectory& t, json* j) {
  (*j)["max_interior_control_residual"] =
      N(t.max_interior_control_residual, "trajectory.max_interior_control_residual");
  (*j)["speed_range"] = {{"pursuer_min_ft_s", N(t.min_pursuer_speed_ft_s, "trajectory.speed_range")},
                         {"pursuer_max_ft_s", N(t.max_pursuer_speed_ft_s, "trajectory.speed_range")},
                         {"evader_min_ft_s", N(t.min_evader_speed_ft_s, "trajectory.speed_range")},
                         {"evader_max_ft_s", N(t.max_evader_speed_ft_s, "trajectory.speed_range")}};
}

template <class Point>
json SampleJson(const Point& s) {
  json j = {{"t_s", N(s.t_s, "sample.t_s")},
            {"x", FiniteArray(s.x, "sample.x")},
            {"lambda", FiniteArray(s.lambda, "sample.lambda")},
            {"p_ft", N(s.p_ft, "sample.p_ft")},
            {"q_ft", N(s.q_ft, "sample.q_ft")},
            {"relative_heading_rad", N(s.relative_heading_rad, "sample.relative_heading_rad")}};
  AddModelFields(s, &j);
  j["hamiltonian"] = N(s.hamiltonian, "sample.hamiltonian");
  return j;
}

template <class Event>
json EventJson(const Event& e) {
  const auto& s = e.point;
  return {{"kind", ToString(e.kind)},
          {"t_s", N(s.t_s, "event.t_s")},
          {"p_ft", N(s.p_ft, "event.p_ft")},
          {"q_ft", N(s.q_ft, "event.q_ft")},
          {"relative_heading_rad", N(s.relative_heading_rad, "event.relative_heading_rad")},
          {"x", FiniteArray(s.x, "event.x")},
          {"lambda", FiniteArray(s.lambda, "event.lambda")},
          {"crossing_index", e.crossing_index}};
}

// The trajectory fields shared by every kind (end_point added by the caller).
template <class Traj>
json TrajectoryJson(const Traj& t) {
  json samples = json::array(), events = json::array();
  for (const auto& s : t.samples) samples.push_back(SampleJson(s));
  for (const auto& e : t.events) events.push_back(EventJson(e));
  json j = {{"status", StatusToString(t.status)},
            {"termination", ToString(t.termination)},
            {"message", t.message},
            {"max_abs_hamiltonian", N(t.max_abs_hamiltonian, "trajectory.max_abs_hamiltonian")},
            {"max_abs_rotation_invariant", N(t.max_abs_rotation_invariant, "trajectory.max_abs_rotation_invariant")}};
  AddModelFields(t, &j);
  j["steps"] = t.steps;
  j["samples"] = std::move(samples);
  j["events"] = std::move(events);
  return j;
}

// The x_DS trajectory pair of a dispersal result (CV or VV), each with its end point. The
// mirror image of the (ν, upper) end point is the (−ν, lower) one: the tan-form boresight
// constraint χ = tan x3 − x2/x1 changes sign under the mirror, so its multiplier does too
// (λ(t_f) = φ_x + ν χ_x).
template <class Traj>
json XdsTrajectoriesJson(const CvGame& game, const EndPoint& end_point, const Traj& trajectory,
                         const Traj& mirror_trajectory) {
  json t1 = TrajectoryJson(trajectory);
  t1["end_point"] = EndPointJson(game, end_point);
  EndPoint mirror = end_point;
  mirror.nu = -end_point.nu;
  mirror.half_plane = HalfPlane::kLower;
  mirror.x = MirrorState(end_point.x);
  mirror.lambda = MirrorCostate(end_point.lambda);
  mirror.controls = TerminalControls(game, mirror.x, mirror.lambda);
  json t2 = TrajectoryJson(mirror_trajectory);
  t2["end_point"] = EndPointJson(game, mirror);
  return {t1, t2};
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

BackwardOptions ToBackwardOptions(const IntegrationRequest& in) {
  BackwardOptions o;
  o.rtol = in.rtol;
  o.horizon_s = in.horizon_s;
  o.sample_spacing_s = in.sample_spacing_s;
  o.max_steps = in.max_steps;
  return o;
}

DispersalOptions ToDispersalOptions(const AnalysisRequest& r) {
  DispersalOptions o;
  o.nu_min = r.search.nu_min;
  o.nu_max = r.search.nu_max;
  o.nu_samples = r.search.nu_samples;
  o.max_dwell_s = r.search.max_dwell_s;
  o.dwell_samples = r.search.dwell_samples;
  o.search_horizon_s = r.search.horizon_s;
  o.integration = ToBackwardOptions(r.integration);
  return o;
}

void SetStatus(json* out, Status status, const std::string& message) {
  (*out)["status"] = StatusToString(status);
  (*out)["message"] = message;
}

// ---- kinds -------------------------------------------------------------------------------

void RunEndpoints(const AnalysisRequest& r, const CvGame& game, const RunContext& run,
                  const AnalysisIntermediates& given, AnalysisIntermediates* produced, json* out) {
  EndPointOptions options;
  options.forward_check_s = r.endpoints.forward_check_s;
  const std::vector<double> nus = r.endpoints.nu.Values();
  const double split = r.endpoints.has_loci ? 0.5 : 1.0;
  std::shared_ptr<const EndPointSet> shared = given.end_points;
  if (!shared) shared = std::make_shared<const EndPointSet>(FindEndPoints(game, nus, options, run.Within(0.0, split)));
  if (produced && shared->status != Status::kCancelled) produced->end_points = shared;
  const EndPointSet& set = *shared;
  SetStatus(out, set.status, set.message);
  json points = json::array();
  for (const EndPoint& ep : set.points) points.push_back(EndPointJson(game, ep));
  (*out)["end_points"] = points;
  json without = json::array();
  for (double nu : set.nus_without_root) without.push_back(N(nu, "nus_without_root"));
  (*out)["nus_without_root"] = without;
  auto envelope = [](const EndPointEnvelope& e) {
    json j = {{"defined", e.defined}};
    if (e.defined) {
      j["theta_min_rad"] = N(e.theta_min_rad, "envelope.theta_min_rad");
      j["theta_max_rad"] = N(e.theta_max_rad, "envelope.theta_max_rad");
    }
    return j;
  };
  (*out)["envelope"] = {{"upper", envelope(set.upper_envelope)}, {"lower", envelope(set.lower_envelope)}};
  if (!r.endpoints.has_loci || set.status == Status::kCancelled) return;

  std::vector<double> contours = r.endpoints.loci.Values();
  if (r.endpoints.loci_by_pk) {
    for (double& c : contours) c = SemiMinorFromPk(game.target.model, c);
  }
  const std::vector<EndPointLocus> loci = EndPointLoci(game, nus, contours, options, run.Within(split, 1.0));
  if (run.Cancelled()) {
    SetStatus(out, Status::kCancelled, "cancelled");
    return;
  }
  json lj = json::array();
  for (const EndPointLocus& locus : loci) {
    json pts = json::array();
    for (const EndPointLocusPoint& p : locus.points) {
      pts.push_back({{"contour_semi_minor_ft", N(p.semi_minor_ft, "loci.contour_semi_minor_ft")},
                     {"pk", N(p.pk, "loci.pk")},
                     {"branch", p.branch},
                     {"x1_ft", N(p.x[0], "loci.x1_ft")},
                     {"x2_ft", N(p.x[1], "loci.x2_ft")},
                     {"spurious", p.spurious}});
    }
    lj.push_back({{"nu", N(locus.nu, "loci.nu")},
                  {"half_plane", HalfPlaneToString(locus.half_plane)},
                  {"points", pts}});
  }
  (*out)["loci"] = lj;
}

// vv: the variable-velocity game (then `game` is its TerminalCvGame, whose end points are
// the VV end points at the end speeds), or null for the CV game.
void RunTrajectories(const AnalysisRequest& r, const CvGame& game, const VvGame* vv, const RunContext& run,
                     json* out) {
  const TrajectoriesRequest& t = r.trajectories;
  EndPointOptions ep_options;
  BackwardOptions options = ToBackwardOptions(r.integration);
  options.stop_at_q_crossing = t.stop_q_crossing;
  options.box = t.box;

  // The work list: an end point each, or the reason it has none.
  struct Item {
    EndPointSelector requested;
    bool found = false;
    EndPoint end_point;
  };
  std::vector<Item> items;
  std::string list_message;
  if (t.by_end_point) {
    for (const EndPointSelector& s : t.end_points) {
      Item item;
      item.requested = s;
      for (EndPoint& ep : EndPointsForNu(game, s.half_plane, s.nu, ep_options)) {
        if (ep.branch != s.branch) continue;
        ClassifyEndPoint(game, ep_options, &ep);
        item.end_point = ep;
        item.found = true;
      }
      items.push_back(item);
    }
  } else {
    const EndPointSet set = FindEndPoints(game, t.nu.Values(), ep_options, run.Within(0.0, 0.1));
    if (set.status != Status::kOk) {
      SetStatus(out, set.status, set.message);
      (*out)["trajectories"] = json::array();
      (*out)["trajectories_omitted"] = 0;
      return;
    }
    list_message = set.message;
    for (const EndPoint& ep : set.points) items.push_back({{ep.nu, ep.half_plane, ep.branch}, true, ep});
  }
  std::size_t omitted = 0;
  if (items.size() > static_cast<std::size_t>(kMaxTrajectories)) {
    omitted = items.size() - static_cast<std::size_t>(kMaxTrajectories);
    items.resize(static_cast<std::size_t>(kMaxTrajectories));
  }

  BackwardIntegrator integrator;
  std::optional<VvBackwardIntegrator> vv_integrator;
  VvBackwardOptions vv_options;
  if (vv) {
    vv_integrator.emplace();
    vv_options.common = options;
  }
  json trajectories = json::array();
  Status overall = Status::kOk;
  std::string overall_message;
  std::size_t failed = 0;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Item& item = items[i];
    json tj;
    Status status = Status::kOk;
    if (!item.found) {
      status = Status::kNoSolution;
      tj = {{"status", StatusToString(status)},
            {"message", "no end point with branch " + std::to_string(item.requested.branch) + " for nu = " +
                            std::to_string(item.requested.nu) + " in the " +
                            HalfPlaneToString(item.requested.half_plane) + " half plane"}};
    } else {
      if (run.Cancelled()) {
        overall = Status::kCancelled;
        overall_message = "cancelled after " + std::to_string(i) + " of " + std::to_string(items.size()) +
                          " trajectories";
        break;
      }
      const EndPoint& ep = item.end_point;
      const double n = static_cast<double>(items.size());
      const RunContext sub =
          run.Within(0.1 + 0.9 * static_cast<double>(i) / n, 0.1 + 0.9 * static_cast<double>(i + 1) / n);
      if (vv) {
        const VvTrajectory tr = vv_integrator->Integrate(
            *vv, ToVvState(ep.x, vv->pursuer_speed_tf_ft_s, vv->evader_speed_tf_ft_s), ToVvCostate(ep.lambda),
            ep.controls, vv_options, sub);
        status = tr.status;
        tj = TrajectoryJson(tr);
      } else {
        const Trajectory tr = integrator.Integrate(game, ep.x, ep.lambda, ep.controls, options, sub);
        status = tr.status;
        tj = TrajectoryJson(tr);
      }
      tj["end_point"] = EndPointJson(game, ep);
    }
    tj["requested"] = {{"nu", N(item.requested.nu, "requested.nu")},
                       {"half_plane", HalfPlaneToString(item.requested.half_plane)},
                       {"branch", item.requested.branch}};
    if (status != Status::kOk) {
      if (failed == 0) {
        overall = status;
        overall_message = tj["message"].get<std::string>();
      }
      ++failed;
    }
    trajectories.push_back(std::move(tj));
    run.Progress(0.1 + 0.9 * static_cast<double>(i + 1) / static_cast<double>(items.size()));
  }
  if (failed > 0 && overall != Status::kCancelled) {
    overall_message = std::to_string(failed) + " of " + std::to_string(items.size()) +
                      " trajectories did not complete; the first: " + overall_message;
  }
  std::string message = overall != Status::kOk ? overall_message : list_message;
  if (omitted > 0) {
    message += std::string(message.empty() ? "" : "; ") + std::to_string(omitted) +
               " end points beyond the limit of " + std::to_string(kMaxTrajectories) +
               " trajectories were not integrated (see trajectories_omitted)";
  }
  SetStatus(out, overall, message);
  (*out)["trajectories"] = std::move(trajectories);
  (*out)["trajectories_omitted"] = omitted;
}

bool HasUsableCandidate(const DispersalResult& d) {
  for (const SingularArcCandidate& c : d.candidates) {
    if (c.kelley_ok && !c.end_point_spurious) return true;
  }
  return false;
}

void RunDispersal(const AnalysisRequest& r, const CvGame& game, const RunContext& run,
                  const AnalysisIntermediates& given, AnalysisIntermediates* produced, json* out) {
  std::shared_ptr<const DispersalResult> shared = given.dispersal;
  if (!shared) shared = std::make_shared<const DispersalResult>(FindDispersalPoint(game, ToDispersalOptions(r), run));
  if (produced && shared->status != Status::kCancelled) produced->dispersal = shared;
  const DispersalResult& d = *shared;
  SetStatus(out, d.status, d.message);
  json candidates = json::array();
  for (const SingularArcCandidate& c : d.candidates) candidates.push_back(CandidateJson(c));
  (*out)["candidates"] = candidates;
  (*out)["trajectories_integrated"] = d.trajectories_integrated;
  // What exists depends on how far the search got (dispersal.cc): never a default point.
  const bool arc_chosen =
      d.status == Status::kOk ||
      ((d.status == Status::kNoSolution || d.status == Status::kSolverFailure) && HasUsableCandidate(d));
  const bool switch_found = d.status == Status::kOk || d.status == Status::kSolverFailure;
  if (arc_chosen) {
    (*out)["nu_star"] = N(d.arc.nu, "nu_star");
    (*out)["singular_arc"] = CandidateJson(d.arc);
    (*out)["end_point"] = EndPointJson(game, d.end_point);
  }
  if (switch_found) {
    (*out)["dwell_s"] = N(d.dwell_s, "dwell_s");
    (*out)["exit_sign"] = d.exit_sign;
    (*out)["trajectories"] = XdsTrajectoriesJson(game, d.end_point, d.trajectory, d.mirror);
  }
  if (d.status == Status::kOk) {
    (*out)["x_ds"] = XdsJson(d.x_ds);
    (*out)["lambda_t0"] = FiniteArray(d.lambda_t0, "lambda_t0");
    (*out)["lambda_t0_mirror"] = FiniteArray(d.lambda_t0_mirror, "lambda_t0_mirror");
    (*out)["lambda_t0_ebody"] = EBodyJson(d.lambda_t0_ebody);
    (*out)["lambda_t0_ebody_mirror"] = EBodyJson(d.lambda_t0_ebody_mirror);
  }
}

VvDispersalOptions ToVvDispersalOptions(const AnalysisRequest& r) {
  VvDispersalOptions o;
  o.nu_min = r.search.nu_min;
  o.nu_max = r.search.nu_max;
  o.nu_samples = r.search.nu_samples;
  o.search_horizon_s = r.search.horizon_s;
  o.integration.common = ToBackwardOptions(r.integration);
  // The ch. V method (V̇ ≡ 0) searches ν < 0 (request.h, SearchRequest).
  o.singular_arc.nu_min = r.search.nu_min;
  o.singular_arc.nu_max = std::min(r.search.nu_max, kVvSingularArcNuMax);
  o.singular_arc.nu_samples = r.search.nu_samples;
  o.singular_arc.max_dwell_s = r.search.max_dwell_s;
  o.singular_arc.dwell_samples = r.search.dwell_samples;
  o.singular_arc.search_horizon_s = r.search.horizon_s;
  return o;
}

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
          {"evader_mach", N(MachNumber(vv.evader.aircraft(), d.x_ds[5]), "x_ds.evader_mach")}};
}

// The VV x_DS (vv_dispersal.h); an intermediate of a VV partition.
void RunVvDispersal(const AnalysisRequest& r, const VvGame& vv, const CvGame& game, const RunContext& run,
                    const AnalysisIntermediates& given, AnalysisIntermediates* produced, json* out) {
  std::shared_ptr<const VvDispersalResult> shared = given.vv_dispersal;
  if (!shared) shared = std::make_shared<const VvDispersalResult>(FindVvDispersalPoint(vv, ToVvDispersalOptions(r), run));
  if (produced && shared->status != Status::kCancelled) produced->vv_dispersal = shared;
  const VvDispersalResult& d = *shared;
  SetStatus(out, d.status, d.message);
  (*out)["method"] = VvDispersalMethodToString(d.method);
  (*out)["trajectories_integrated"] = d.trajectories_integrated;
  json candidates = json::array();
  if (d.method == VvDispersalMethod::kNuSearch) {
    for (const VvDispersalCandidate& c : d.candidates) {
      candidates.push_back({{"nu", N(c.nu, "candidate.nu")},
                            {"branch", c.branch},
                            {"theta_rad", N(c.theta_rad, "candidate.theta_rad")},
                            {"t0_s", N(c.t0_s, "candidate.t0_s")},
                            {"p_ft", N(c.p_ft, "candidate.p_ft")},
                            {"relative_heading_rad", N(c.relative_heading_rad, "candidate.relative_heading_rad")},
                            {"end_point_spurious", c.end_point_spurious}});
    }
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
  if (d.status != Status::kOk) return;  // x_DS and its trajectories exist only when ok
  (*out)["nu_star"] = N(d.nu, "nu_star");
  (*out)["end_point"] = EndPointJson(game, d.end_point);
  (*out)["x_ds"] = VvXdsJson(vv, d);
  (*out)["lambda_t0"] = FiniteArray(d.lambda_t0, "lambda_t0");
  (*out)["lambda_t0_mirror"] = FiniteArray(d.lambda_t0_mirror, "lambda_t0_mirror");
  (*out)["lambda_t0_ebody"] = VvEBodyJson(d.lambda_t0_ebody);
  (*out)["lambda_t0_ebody_mirror"] = VvEBodyJson(d.lambda_t0_ebody_mirror);
  (*out)["trajectories"] = XdsTrajectoriesJson(game, d.end_point, d.trajectory, d.mirror);
}

json BandBinJson(const HeadingBandBin& bin) {
  return {{"p_min_ft", N(bin.p_min_ft, "band.p_min_ft")},
          {"p_max_ft", N(bin.p_max_ft, "band.p_max_ft")},
          {"count", bin.count},
          {"heading_min_rad", N(bin.heading_min_rad, "band.heading_min_rad")},
          {"heading_max_rad", N(bin.heading_max_rad, "band.heading_max_rad")}};
}

json ProjectionJson(const std::vector<PqPoint>& polygon) {
  json projection = json::array();
  for (const PqPoint& q : polygon) {
    projection.push_back({{"p_ft", N(q.p_ft, "pq_projection.p_ft")}, {"q_ft", N(q.q_ft, "pq_projection.q_ft")}});
  }
  return projection;
}

// The DAG made explicit: the dispersal result (*dispersal, from `given`'s `member` or
// find()), then the band's end points (returned; only when there is an x_DS), each taken
// from `given` when the cache had it; what was used goes to `produced`. The partition
// itself then runs in run.Within(0.45, 1.0).
template <class Dispersal, class Find>
std::shared_ptr<const EndPointSet> PartitionInputs(std::shared_ptr<const Dispersal> AnalysisIntermediates::*member,
                                                   const AnalysisIntermediates& given, AnalysisIntermediates* produced,
                                                   Find find, const CvGame& game, const std::vector<double>& band_nus,
                                                   const EndPointOptions& end_point_options, const RunContext& run,
                                                   std::shared_ptr<const Dispersal>* dispersal) {
  *dispersal = given.*member;
  if (!*dispersal) *dispersal = std::make_shared<const Dispersal>(find());
  std::shared_ptr<const EndPointSet> end_points = given.end_points;
  if (!end_points && (*dispersal)->status == Status::kOk) {
    end_points = std::make_shared<const EndPointSet>(
        FindEndPoints(game, band_nus, end_point_options, run.Within(0.4, 0.45)));
  }
  if (produced) {
    if ((*dispersal)->status != Status::kCancelled) produced->*member = *dispersal;
    if (end_points && end_points->status != Status::kCancelled) produced->end_points = end_points;
  }
  return end_points;
}

void RunPartition(const AnalysisRequest& r, const CvGame& game, const RunContext& run,
                  const AnalysisIntermediates& given, AnalysisIntermediates* produced, json* out) {
  PartitionOptions options;
  options.dispersal = ToDispersalOptions(r);
  options.band_nus = r.band.nu.Values();
  options.singular_family_samples = r.band.singular_family_samples;
  options.band_bins = r.band.bins;
  options.band_horizon_s = r.band.horizon_s;
  std::shared_ptr<const DispersalResult> dispersal;
  const std::shared_ptr<const EndPointSet> end_points = PartitionInputs(
      &AnalysisIntermediates::dispersal, given, produced,
      [&] { return FindDispersalPoint(game, options.dispersal, run.Within(0.0, 0.4)); }, game, options.band_nus,
      options.dispersal.end_points, run, &dispersal);
  const PartitionResult p =
      ComputePartition(game, options, run.Within(0.45, 1.0), dispersal.get(), end_points.get());
  SetStatus(out, p.status, p.message);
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
  }
  (*out)["dispersal"] = dj;
  if (p.status != Status::kOk) return;  // the band and projection are incomplete or absent
  json band = json::array(), crossings = json::array();
  for (const HeadingBandBin& bin : p.band) band.push_back(BandBinJson(bin));
  for (const CrossingPoint& c : p.crossings) {
    crossings.push_back({{"p_ft", N(c.p_ft, "crossing.p_ft")},
                         {"relative_heading_rad", N(c.relative_heading_rad, "crossing.relative_heading_rad")},
                         {"t_s", N(c.t_s, "crossing.t_s")},
                         {"nu", N(c.nu, "crossing.nu")},
                         {"branch", c.branch},
                         {"from_singular_arc", c.from_singular_arc},
                         {"dwell_s", N(c.dwell_s, "crossing.dwell_s")},
                         {"mirrored", c.mirrored},
                         {"within_interval", c.within_interval}});
  }
  (*out)["pq_projection"] = ProjectionJson(p.projection);
  (*out)["p_axis"] = {{"rear_p_ft", N(p.rear_p_ft, "p_axis.rear_p_ft")},
                      {"front_p_ft", N(p.front_p_ft, "p_axis.front_p_ft")},
                      {"heading_band", band},
                      {"crossings", crossings},
                      {"crossings_outside_interval", p.crossings_outside_interval}};
}

// Kind partition with variable_velocity (vv_partition.h): the CV document's layout with
// the VV fields; no BUP circle (a CV construction) and a projection only when x_DS bounds
// the p-axis interval.
void RunVvPartition(const AnalysisRequest& r, const VvGame& vv, const CvGame& game, const RunContext& run,
                    const AnalysisIntermediates& given, AnalysisIntermediates* produced, json* out) {
  VvPartitionOptions options;
  options.dispersal = ToVvDispersalOptions(r);
  options.band_nus = r.band.nu.Values();
  options.end_speeds = r.band.end_speeds;
  options.band_bins = r.band.bins;
  options.band_horizon_s = r.band.horizon_s;
  std::shared_ptr<const VvDispersalResult> dispersal;
  const std::shared_ptr<const EndPointSet> end_points = PartitionInputs(
      &AnalysisIntermediates::vv_dispersal, given, produced,
      [&] { return FindVvDispersalPoint(vv, options.dispersal, run.Within(0.0, 0.4)); }, game, options.band_nus,
      options.dispersal.end_points, run, &dispersal);
  const VvPartitionResult p =
      ComputeVvPartition(vv, options, run.Within(0.45, 1.0), dispersal.get(), end_points.get());
  SetStatus(out, p.status, p.message);
  (*out)["method"] = "nu_family";
  (*out)["trajectories_integrated"] = p.trajectories_integrated;
  const VvDispersalResult& d = p.dispersal;
  json dj = {{"status", StatusToString(d.status)}, {"message", d.message}, {"method", VvDispersalMethodToString(d.method)}};
  if (d.status == Status::kOk) {
    dj["nu_star"] = N(d.nu, "dispersal.nu_star");
    dj["x_ds"] = VvXdsJson(vv, d);
    dj["lambda_t0"] = FiniteArray(d.lambda_t0, "dispersal.lambda_t0");
  }
  (*out)["dispersal"] = dj;
  if (p.status != Status::kOk) return;  // the band is incomplete or absent
  json band = json::array(), crossings = json::array();
  for (const VvHeadingBandBin& bin : p.band) {
    json j = BandBinJson(bin);
    j["pursuer_speed_min_ft_s"] = N(bin.pursuer_speed_min_ft_s, "band.pursuer_speed_min_ft_s");
    j["pursuer_speed_max_ft_s"] = N(bin.pursuer_speed_max_ft_s, "band.pursuer_speed_max_ft_s");
    j["evader_speed_min_ft_s"] = N(bin.evader_speed_min_ft_s, "band.evader_speed_min_ft_s");
    j["evader_speed_max_ft_s"] = N(bin.evader_speed_max_ft_s, "band.evader_speed_max_ft_s");
    band.push_back(std::move(j));
  }
  for (const VvCrossingPoint& c : p.crossings) {
    crossings.push_back({{"p_ft", N(c.p_ft, "crossing.p_ft")},
                         {"relative_heading_rad", N(c.relative_heading_rad, "crossing.relative_heading_rad")},
                         {"pursuer_speed_ft_s", N(c.pursuer_speed_ft_s, "crossing.pursuer_speed_ft_s")},
                         {"evader_speed_ft_s", N(c.evader_speed_ft_s, "crossing.evader_speed_ft_s")},
                         {"t_s", N(c.t_s, "crossing.t_s")},
                         {"nu", N(c.nu, "crossing.nu")},
                         {"branch", c.branch},
                         {"pursuer_speed_tf_ft_s", N(c.end_speeds.pursuer_ft_s, "crossing.pursuer_speed_tf_ft_s")},
                         {"evader_speed_tf_ft_s", N(c.end_speeds.evader_ft_s, "crossing.evader_speed_tf_ft_s")},
                         {"hamiltonian", N(c.hamiltonian, "crossing.hamiltonian")},
                         {"max_abs_hamiltonian", N(c.max_abs_hamiltonian, "crossing.max_abs_hamiltonian")},
                         {"mirrored", c.mirrored},
                         {"ahead_of_x_ds", c.ahead_of_x_ds},
                         {"within_interval", c.within_interval}});
  }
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
}

}  // namespace

AnalysisRequest DispersalRequestFor(const AnalysisRequest& partition) {
  AnalysisRequest r;
  r.kind = AnalysisKind::kDispersal;
  r.game = partition.game;
  r.integration = partition.integration;
  r.search = partition.search;
  return r;
}

AnalysisRequest BandEndPointsRequestFor(const AnalysisRequest& partition) {
  AnalysisRequest r;
  r.kind = AnalysisKind::kEndpoints;
  r.game = partition.game;
  r.endpoints.nu = partition.band.nu;
  r.endpoints.forward_check_s = EndPointOptions{}.forward_check_s;  // what the partition uses
  return r;
}

AnalysisRequest CaptureRegionRequestFor(const AnalysisRequest& r) {
  AnalysisRequest out;
  out.kind = AnalysisKind::kCaptureRegion;
  out.game = r.game;
  out.capture_region.computation =
      r.kind == AnalysisKind::kSimulate ? r.simulate.value_function : r.capture_region.computation;
  const CaptureComputationRequest& c = out.capture_region.computation;
  if (c.variable_velocity) {
    out.game.pursuer.speed_ft_s = 0.5 * (c.pursuer_speed.min_ft_s + c.pursuer_speed.max_ft_s);
    out.game.evader.speed_ft_s = 0.5 * (c.evader_speed.min_ft_s + c.evader_speed.max_ft_s);
  }
  return out;
}

json RunAnalysis(const AnalysisRequest& request, const RunContext& run) {
  return RunAnalysisWith(request, run, AnalysisIntermediates{}, nullptr);
}

json RunAnalysisWith(const AnalysisRequest& request, const RunContext& run,
                     const AnalysisIntermediates& given, AnalysisIntermediates* produced) {
  json out;
  out["schema_version"] = kSchemaVersion;
  out["code_version"] = kCodeVersion;
  out["kind"] = AnalysisKindToString(request.kind);
  out["request"] = Canonicalize(request);
  const CvGame game = ResolveGame(request.game);  // InternalError if not validated
  const bool level_set = request.kind == AnalysisKind::kCaptureRegion || request.kind == AnalysisKind::kSimulate;
  std::optional<VvGame> vv;
  if (request.game.IsVariableVelocity()) {  // every kind has a variable-velocity method
    vv.emplace(ResolveVvGame(request.game));
    out["model"] = request.game.model;  // the CV documents of v1 carry no such key
    // The level-set kinds: the speeds, turn limits and target at the start speeds.
    out["game"] = level_set ? LevelSetGameJson(request.game, request.game.altitude_ft)
                            : VvGameJson(*vv, request.game.altitude_ft);
  } else {
    out["game"] = level_set ? LevelSetGameJson(request.game, request.game.altitude_ft)
                            : GameJson(game, request.game.altitude_ft);
  }
  // RunContext promises non-decreasing progress; some core calls restart it for inner
  // integrations (FindDispersalPoint's final trajectories), so forward only new maxima.
  double last_progress = 0.0;
  RunContext monotone = run;
  monotone.on_progress = [&run, &last_progress](double f) {
    if (!(f > last_progress)) return;
    last_progress = std::min(f, 1.0);
    run.Progress(last_progress);
  };
  try {
    switch (request.kind) {
      case AnalysisKind::kEndpoints: RunEndpoints(request, game, monotone, given, produced, &out); break;
      case AnalysisKind::kTrajectories: RunTrajectories(request, game, vv ? &*vv : nullptr, monotone, &out); break;
      case AnalysisKind::kDispersal:
        if (vv) {
          RunVvDispersal(request, *vv, game, monotone, given, produced, &out);
        } else {
          RunDispersal(request, game, monotone, given, produced, &out);
        }
        break;
      case AnalysisKind::kPartition:
        if (vv) {
          RunVvPartition(request, *vv, game, monotone, given, produced, &out);
        } else {
          RunPartition(request, game, monotone, given, produced, &out);
        }
        break;
      case AnalysisKind::kCaptureRegion: RunCaptureRegion(request, monotone, given, produced, &out); break;
      case AnalysisKind::kSimulate: RunSimulate(request, monotone, given, produced, &out); break;
    }
  } catch (const std::invalid_argument& e) {
    throw InternalError(std::string("core rejected a validated request (a validation bug): ") + e.what());
  }
  RequireFinite(out);
  return out;
}

}  // namespace pkbarrier::api
