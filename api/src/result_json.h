// The JSON of core's result types, shared by the kinds and the models (contract v1,
// api/README.md): games, end points, trajectories, dispersal points, band bins. Every
// number goes through FiniteNumber/FiniteArray (a non-finite one is an InternalError,
// never a null). Internal to pkbarrier::api; reentrant.
#ifndef PKBARRIER_API_SRC_RESULT_JSON_H_
#define PKBARRIER_API_SRC_RESULT_JSON_H_

#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/backward.h"
#include "pkbarrier/dispersal.h"
#include "pkbarrier/endpoints.h"
#include "pkbarrier/partition.h"
#include "pkbarrier/vv/backward.h"
#include "pkbarrier/vv/game.h"
#include "pkbarrier/api/json_output.h"
#include "pkbarrier/api/request.h"

namespace pkbarrier::api {

inline nlohmann::json N(double v, const char* what) { return FiniteNumber(v, what); }

// The resolved game blocks: the CV game; the VV game (each player's turn limit at its end
// speed, speed domain, corner speed, drag and thrust terms); the level-set kinds' game at
// the start speeds (`terminal` is the CV game at those speeds) with its target.
nlohmann::json CvGameJson(const CvGame& game, double altitude_ft);
nlohmann::json VvGameJson(const VvGame& game, double altitude_ft);
nlohmann::json LevelSetGameJson(const CvGame& terminal, const GameRequest& game);

nlohmann::json EndPointJson(const CvGame& game, const EndPoint& end_point);

// A sample's, event's and trajectory's fields (one vocabulary, trajectory.h); the model's own
// fields (VV: arcs, Mach numbers, the interior-control residual and the speed range) come
// from AddModelFields, written where they always stood (fields are checked for finiteness in
// order).
void AddModelFields(const TrajectoryPoint& s, nlohmann::json* j);
void AddModelFields(const VvTrajectoryPoint& s, nlohmann::json* j);
void AddModelFields(const Trajectory& t, nlohmann::json* j);
void AddModelFields(const VvTrajectory& t, nlohmann::json* j);

template <class Point>
nlohmann::json SampleJson(const Point& s) {
  nlohmann::json j = {{"t_s", N(s.t_s, "sample.t_s")},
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
nlohmann::json EventJson(const Event& e) {
  const auto& s = e.point;
  return {{"kind", EventKindToString(e.kind)},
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
nlohmann::json TrajectoryJson(const Traj& t) {
  nlohmann::json samples = nlohmann::json::array(), events = nlohmann::json::array();
  for (const auto& s : t.samples) samples.push_back(SampleJson(s));
  for (const auto& e : t.events) events.push_back(EventJson(e));
  nlohmann::json j = {{"status", StatusToString(t.status)},
                      {"termination", TerminationToString(t.termination)},
                      {"message", t.message},
                      {"max_abs_hamiltonian", N(t.max_abs_hamiltonian, "trajectory.max_abs_hamiltonian")},
                      {"max_abs_rotation_invariant", N(t.max_abs_rotation_invariant, "trajectory.max_abs_rotation_invariant")}};
  AddModelFields(t, &j);
  j["steps"] = t.steps;
  j["samples"] = std::move(samples);
  j["events"] = std::move(events);
  return j;
}

// The mirror image of an end point: (−ν, lower half plane), mirrored state and costate.
EndPoint MirrorEndPoint(const CvGame& game, const EndPoint& end_point);

// The x_DS trajectory pair of a dispersal result, each with its end point. The mirror
// image of the (ν, upper) end point is the (−ν, lower) one: the tan-form boresight
// constraint χ = tan x3 − x2/x1 changes sign under the mirror, so its multiplier does too
// (λ(t_f) = φ_x + ν χ_x).
template <class Traj>
nlohmann::json XdsTrajectoriesJson(const CvGame& game, const EndPoint& end_point, const Traj& trajectory,
                                   const Traj& mirror_trajectory) {
  nlohmann::json t1 = TrajectoryJson(trajectory);
  t1["end_point"] = EndPointJson(game, end_point);
  nlohmann::json t2 = TrajectoryJson(mirror_trajectory);
  t2["end_point"] = EndPointJson(game, MirrorEndPoint(game, end_point));
  return {t1, t2};
}
nlohmann::json EBodyJson(const EBodyCostate& c);
nlohmann::json CandidateJson(const SingularArcCandidate& c);
nlohmann::json XdsJson(const DispersalPoint& x);
nlohmann::json BandBinJson(const HeadingBandBin& bin);
// A p-axis crossing's fields of both games; each model adds its own (CV: the singular-arc
// family's; VV: the speeds, end speeds, H and whether it lies ahead of x_DS).
nlohmann::json CrossingJson(const PAxisCrossing& c);
nlohmann::json ProjectionJson(const std::vector<PqPoint>& polygon);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_SRC_RESULT_JSON_H_
