// Parsing and validation of analysis requests (contract v1). Every rule is stated in
// the violation it produces; api/README.md lists them.
#include "pkbarrier/api/request.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <utility>

#include "pkbarrier/api/errors.h"
#include "capture_request.h"
#include "request_reader.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;
using namespace request_reader;

constexpr double kMaxSpeedOverrideFtS = 5000.0;
constexpr double kMaxLoadFactor = 20.0;
constexpr double kMaxTurnRateRadS = 5.0;
constexpr double kMaxLengthFt = 1e6;
constexpr double kMaxSamplesPerTrajectory = 100000.0;
// ~250 bytes per sample compact, ~600 pretty: this caps a result at ~150 MB.
constexpr double kMaxTotalSamples = 250000;
constexpr int kMaxBandNuValues = 2000;  // also band ν values × end-speed pairs (variable_velocity)
constexpr int kMaxSearchSamples = 2000;

// --- value lists (ν lists, contour lists) ----------------------------------------------

struct ListRule {
  int max_count = kMaxNuValues;
  NumberRule element;     // for list elements and range ends
  bool allow_list = true;
  bool allow_range = true;
};

std::string ListShape(const ListRule& r) {
  const std::string list = "an array of 1 to " + std::to_string(r.max_count) + " numbers";
  const std::string range = "{\"min\": a, \"max\": b, \"count\": n} with a < b and 2 <= n <= " +
                            std::to_string(r.max_count);
  if (r.allow_list && r.allow_range) return "must be " + list + " or " + range;
  return "must be " + (r.allow_list ? list : range);
}

bool ReadValueList(Checker& c, const json& v, const std::string& ptr, const ListRule& rule, ValueList* out) {
  if (v.is_array() && rule.allow_list) {
    if (v.empty() || v.size() > static_cast<std::size_t>(rule.max_count)) {
      c.Add(ptr, "must hold 1 to " + std::to_string(rule.max_count) + " values (this one holds " +
                     std::to_string(v.size()) + ")");
      return false;
    }
    ValueList list;
    bool ok = true;
    for (std::size_t i = 0; i < v.size(); ++i) {
      double d = 0.0;
      if (CheckNumber(c, v[i], AppendPointer(ptr, std::to_string(i)), rule.element, &d)) {
        list.values.push_back(d);
      } else {
        ok = false;
      }
    }
    if (ok) *out = std::move(list);
    return ok;
  }
  if (v.is_object() && rule.allow_range) {
    Object o(v, ptr, &c);
    ValueList range;
    range.is_range = true;
    bool ok = ReadNumber(o, "min", rule.element, &range.min, true);
    ok = ReadNumber(o, "max", rule.element, &range.max, true) && ok;
    ok = ReadInteger(o, "count", 2, rule.max_count, &range.count, true) && ok;
    o.RejectUnknown();
    if (!ok) return false;
    if (!(range.min < range.max)) {
      c.Add(o.Ptr("min"), "min must be < max", v.at("min"));
      return false;
    }
    *out = range;
    return true;
  }
  c.Add(ptr, ListShape(rule), v);
  return false;
}

NumberRule NuRule() {
  return {"must be a finite number within [-" + Num(kMaxAbsNu) + ", " + Num(kMaxAbsNu) + "]",
          [](double v) { return std::abs(v) <= kMaxAbsNu; }};
}

ValueList DefaultNuRange() {
  ValueList v;
  v.is_range = true;
  v.min = -3.0;
  v.max = 0.4;
  v.count = 69;
  return v;
}

// --- game ------------------------------------------------------------------------------

// The aircraft fields only the variable_velocity model uses (the CV game reads only the
// turn limit, so its canonical form stays the v1 three-field object).
const std::set<std::string> kVvAircraftKeys = {"cd0", "k1", "k2", "thrust_a_lb", "thrust_b_lb_per_ft",
                                               "thrust_c_lb_per_ft_s", "lift_n0", "lift_slope_per_ft_s",
                                               "lift_slope_altitude_per_kft", "lift_reference_speed_ft_s",
                                               "max_mach"};

// The aircraft object. vv: the model is variable_velocity (thrust law, drag polar, lift fit
// and Mach limit may be set too). Returns false when a field was rejected.
bool ReadAircraft(Object& a, bool vv, double altitude_ft, bool altitude_ok, AircraftParameters* p) {
  bool ok = ReadNumber(a, "weight_lb", OpenClosed(0.0, 1e6), &p->weight_lb);
  ok = ReadNumber(a, "wing_area_ft2", OpenClosed(0.0, 1e5), &p->wing_area_ft2) && ok;
  ok = ReadNumber(a, "pilot_load_limit",
                  {"must be a finite number > 1 and <= " + Num(kMaxLoadFactor),
                   [](double v) { return v > 1.0 && v <= kMaxLoadFactor; }},
                  &p->pilot_load_limit) &&
       ok;
  if (vv) {
    // Drag polar C_D = C_D0 + k1 C_L² + k2 C_L⁴: non-negative coefficients (0 = no
    // drag term; all zero with zero thrust is V̇ ≡ 0, the CV game).
    ok = ReadNumber(a, "cd0", Closed(0.0, 1.0), &p->cd0) && ok;
    ok = ReadNumber(a, "k1", Closed(0.0, 10.0), &p->k1) && ok;
    ok = ReadNumber(a, "k2", Closed(0.0, 10.0), &p->k2) && ok;
    // Thrust T = a + b·h + c·V, lb, h in ft, V in ft/s.
    ok = ReadNumber(a, "thrust_a_lb", Closed(-1e6, 1e6), &p->thrust_a_lb) && ok;
    ok = ReadNumber(a, "thrust_b_lb_per_ft", Closed(-100.0, 100.0), &p->thrust_b_lb_per_ft) && ok;
    ok = ReadNumber(a, "thrust_c_lb_per_ft_s", Closed(-1e4, 1e4), &p->thrust_c_lb_per_ft_s) && ok;
    // Lift-limited load factor n = n0 + (s0 − s1·h_kft)(V − v_ref).
    ok = ReadNumber(a, "lift_n0", Closed(-100.0, 100.0), &p->lift_n0) && ok;
    const bool s0_ok = ReadNumber(a, "lift_slope_per_ft_s", OpenClosed(0.0, 1.0), &p->lift_slope_per_ft_s);
    const bool s1_ok =
        ReadNumber(a, "lift_slope_altitude_per_kft", Closed(-1.0, 1.0), &p->lift_slope_altitude_per_kft);
    ok = s0_ok && s1_ok && ok;
    ok = ReadNumber(a, "lift_reference_speed_ft_s", Closed(0.0, 1e4), &p->lift_reference_speed_ft_s) && ok;
    ok = ReadNumber(a, "max_mach", OpenClosed(0.0, 2.0), &p->max_mach) && ok;
    if (s0_ok && s1_ok && altitude_ok) {
      const double slope = p->lift_slope_per_ft_s - p->lift_slope_altitude_per_kft * altitude_ft / 1000.0;
      if (!(slope > 0.0)) {
        a.checker().Add(a.Ptr("lift_slope_altitude_per_kft"),
                        "must leave a positive lift slope at the altitude: lift_slope_per_ft_s - "
                        "lift_slope_altitude_per_kft * altitude_ft / 1000 > 0 (it is " +
                            Num(slope) + ")",
                        p->lift_slope_altitude_per_kft);
        ok = false;
      }
    }
    a.RejectUnknown();
  } else {
    a.RejectUnknown("only the variable_velocity model uses the thrust law, drag polar, lift fit and Mach limit",
                    kVvAircraftKeys);
  }
  return ok;
}

// vv: the model is variable_velocity. speed_ft_s is then the end speed V(t_f) (the start
// speed for the level-set kinds, level_set), the aircraft is always used (thrust and drag)
// and may be given with a turn-limit override.
void ReadPlayer(Object& game_obj, const std::string& key, bool vv, bool level_set, bool altitude_ok, double altitude_ft,
                PlayerRequest* player) {
  const json* pv = GetObject(game_obj, key, true);
  if (!pv) return;
  Checker& c = game_obj.checker();
  Object o(*pv, game_obj.Ptr(key), &c);
  const bool speed_ok = ReadNumber(o, "speed_ft_s", Positive(), &player->speed_ft_s, true);
  bool load_ok = true, rate_ok = true;
  double load = 0.0, rate = 0.0;
  const bool has_load = o.Has("load_factor_max"), has_rate = o.Has("turn_rate_rad_s");
  if (has_load) {
    load_ok = ReadNumber(o, "load_factor_max",
                         {"must be a finite number > 1 and <= " + Num(kMaxLoadFactor),
                          [](double v) { return v > 1.0 && v <= kMaxLoadFactor; }},
                         &load);
  }
  if (has_rate) {
    rate_ok = ReadNumber(o, "turn_rate_rad_s", OpenClosed(0.0, kMaxTurnRateRadS), &rate);
  }
  if (has_load && has_rate) {
    c.Add(o.Ptr("turn_rate_rad_s"),
          "must not be given together with load_factor_max (at most one turn-limit override)",
          pv->at("turn_rate_rad_s"));
  }
  if (has_load) {
    player->turn_limit = {TurnLimit::Kind::kLoadFactor, load};
  } else if (has_rate) {
    player->turn_limit = {TurnLimit::Kind::kTurnRate, rate};
  }
  bool aircraft_ok = true;
  if (const json* av = GetObject(o, "aircraft")) {
    if ((has_load || has_rate) && !vv) {
      c.Add(o.Ptr("aircraft"),
            "must not be given together with load_factor_max or turn_rate_rad_s (the aircraft "
            "model is not used with a turn-limit override; the variable_velocity model uses it for "
            "thrust and drag)",
            *av);
      aircraft_ok = false;
    }
    Object a(*av, o.Ptr("aircraft"), &c);
    aircraft_ok = ReadAircraft(a, vv, altitude_ft, altitude_ok, &player->aircraft) && aircraft_ok;
  } else if (o.Has("aircraft")) {
    aircraft_ok = false;
  }
  o.RejectUnknown();
  if (!speed_ok) return;
  if (player->turn_limit.kind == TurnLimit::Kind::kAircraftModel || vv) {
    if (!altitude_ok || !aircraft_ok) return;  // the domain is unknown; reported elsewhere
    const AircraftModel model(player->aircraft, altitude_ft);
    if (!model.IsSpeedValid(player->speed_ft_s)) {
      c.Add(o.Ptr("speed_ft_s"),
            std::string("must lie in the aircraft model's speed domain at ") + Num(altitude_ft) + " ft: " +
                Num(model.MinSpeed()) + " < speed_ft_s <= " + Num(model.MaxSpeed()) +
                " ft/s (above the slowest speed with a level turn, n_lift > 1, and at most Mach " +
                Num(player->aircraft.max_mach) + ")" +
                (vv ? (level_set ? "; with variable_velocity it is the start speed" : "; with variable_velocity it is the end speed V(t_f)")
                    : ""),
            pv->at("speed_ft_s"));
    }
  } else if (load_ok && rate_ok && player->speed_ft_s > kMaxSpeedOverrideFtS) {
    c.Add(o.Ptr("speed_ft_s"), "must be <= " + Num(kMaxSpeedOverrideFtS) + " ft/s", pv->at("speed_ft_s"));
  }
}

// level_set: the kind is capture_region or simulate (type circle and δ are theirs).
void ReadTarget(Object& game_obj, bool level_set, TargetRequest* target) {
  const json* tv = GetObject(game_obj, "target");
  if (!tv) return;
  Checker& c = game_obj.checker();
  Object o(*tv, game_obj.Ptr("target"), &c);
  if (level_set) {
    std::string type = "pk_contour";
    if (ReadChoice(o, "type", {"pk_contour", "circle"}, &type) && type == "circle") {
      target->shape = capture::TargetShape::kCircle;
      ReadNumber(o, "radius_ft", OpenClosed(0.0, kMaxLengthFt), &target->radius_ft, true);
      o.RejectUnknown("a circle target has only type and radius_ft",
                      {"pk", "contour_semi_minor_ft", "contour_model", "boresight_tolerance_deg"});
      return;
    }
    ReadNumber(o, "boresight_tolerance_deg", OpenClosed(0.0, 45.0), &target->boresight_tolerance_deg);
  } else if (const json* type = o.Get("type")) {
    if (!(type->is_string() && *type == "pk_contour")) {
      c.Add(o.Ptr("type"), "must be \"pk_contour\" (type \"circle\" is for kinds capture_region and simulate)", *type);
    }
  }
  bool model_ok = true;
  if (const json* mv = GetObject(o, "contour_model")) {
    Object m(*mv, o.Ptr("contour_model"), &c);
    PkContourModel& cm = target->contour_model;
    model_ok = ReadNumber(m, "offset_ft", OpenClosed(0.0, kMaxLengthFt), &cm.offset_ft) && model_ok;
    model_ok = ReadNumber(m, "eccentricity", OpenClosed(0.0, 100.0), &cm.eccentricity_k) && model_ok;
    model_ok = ReadNumber(m, "zero_contour_semi_minor_ft", OpenClosed(0.0, kMaxLengthFt),
                          &cm.zero_contour_semi_minor_ft) &&
               model_ok;
    m.RejectUnknown();
  } else if (o.Has("contour_model")) {
    model_ok = false;
  }
  const bool has_pk = o.Has("pk"), has_contour = o.Has("contour_semi_minor_ft");
  bool value_ok = true;
  if (has_pk && has_contour) {
    c.Add(o.pointer(), "must give exactly one of pk and contour_semi_minor_ft, not both", *tv);
    o.Skip("pk");
    o.Skip("contour_semi_minor_ft");
    value_ok = false;
  } else if (has_pk) {
    target->given_as_pk = true;
    value_ok = ReadNumber(o, "pk", Open(0.0, 1.0), &target->pk);
    // P_K so close to 0 that a = a0·sqrt(1 − P_K) rounds to a0 has no contour.
    if (value_ok && model_ok && !(target->SemiMinorFt() < target->contour_model.zero_contour_semi_minor_ft)) {
      c.Add(o.Ptr("pk"), "is too close to 0: its contour's semi-minor axis rounds to zero_contour_semi_minor_ft",
            tv->at("pk"));
      value_ok = false;
    }
  } else if (has_contour) {
    const double a0 = target->contour_model.zero_contour_semi_minor_ft;
    value_ok = ReadNumber(o, "contour_semi_minor_ft",
                          model_ok ? NumberRule{"must be a finite number within (0, zero_contour_semi_minor_ft) = (0, " +
                                                    Num(a0) + ")",
                                                [a0](double v) { return v > 0.0 && v < a0; }}
                                   : Positive(),
                          &target->contour_semi_minor_ft);
  }
  o.RejectUnknown(level_set ? "" : "only kinds capture_region and simulate use it", {"boresight_tolerance_deg", "radius_ft"});
  if (model_ok && value_ok && !(target->SemiMinorFt() < target->contour_model.offset_ft)) {
    c.Add(o.Ptr("contour_model") + "/offset_ft",
          "must be > the contour's semi-minor axis (" + Num(target->SemiMinorFt()) +
              " ft): the evader must lie outside the contour",
          target->contour_model.offset_ft);
  }
}

bool IsLevelSetKind(AnalysisKind kind) {
  return kind == AnalysisKind::kCaptureRegion || kind == AnalysisKind::kSimulate;
}

// kind_known: `kind` was read (the model's kind restrictions are checked only then).
void ReadGame(Object& top, AnalysisKind kind, bool kind_known, GameRequest* game, bool* ok_out) {
  const bool level_set = kind_known && IsLevelSetKind(kind);
  const std::size_t before = top.checker().total();
  const json* gv = GetObject(top, "game", true);
  if (gv) {
    Checker& c = top.checker();
    Object o(*gv, "/game", &c);
    if (const json* mv = o.Get("model")) {
      if (mv->is_string() && (*mv == "constant_velocity" || *mv == "variable_velocity")) {
        game->model = mv->get<std::string>();
      } else {
        c.Add("/game/model", "must be \"constant_velocity\" or \"variable_velocity\"", *mv);
      }
    }
    const bool vv = game->IsVariableVelocity();
    const bool altitude_ok =
        ReadNumber(o, "altitude_ft", Closed(kMinAltitudeFt, kMaxAltitudeFt), &game->altitude_ft);
    ReadPlayer(o, "pursuer", vv, level_set, altitude_ok, game->altitude_ft, &game->pursuer);
    ReadPlayer(o, "evader", vv, level_set, altitude_ok, game->altitude_ft, &game->evader);
    // The boresight tolerance must span two ψ cells of the grid (capture_analysis.cc notes
    // less): the VV default grid has 5° cells, so its default δ is 10°.
    if (vv && level_set) game->target.boresight_tolerance_deg = kVvDefaultBoresightToleranceDeg;
    ReadTarget(o, level_set, &game->target);
    o.RejectUnknown();
  }
  *ok_out = top.checker().total() == before;
}

// --- integration -----------------------------------------------------------------------

void ReadIntegration(Object& top, AnalysisKind kind, bool kind_known, IntegrationRequest* in) {
  // Endpoints integrate nothing: "integration" is then an unknown field.
  if (kind_known && (kind == AnalysisKind::kEndpoints || IsLevelSetKind(kind))) return;
  const json* iv = GetObject(top, "integration");
  if (!iv) return;
  Object o(*iv, "/integration", &top.checker());
  ReadNumber(o, "rtol", Closed(1e-13, 1e-3), &in->rtol);
  const bool uses_horizon = !kind_known || kind == AnalysisKind::kEndpoints || kind == AnalysisKind::kTrajectories;
  if (uses_horizon) ReadNumber(o, "horizon_s", OpenClosed(0.0, 3600.0), &in->horizon_s);
  double spacing = in->sample_spacing_s;
  if (ReadNumber(o, "sample_spacing_s", {"must be a finite number >= 0", [](double v) { return v >= 0.0; }},
                 &spacing)) {
    in->sample_spacing_s = spacing;
  }
  ReadInteger(o, "max_steps", 1, 10000000, &in->max_steps);
  o.RejectUnknown(kind_known && !uses_horizon
                      ? std::string("kind ") + AnalysisKindToString(kind) +
                            " sets its horizons in search.horizon_s" +
                            (kind == AnalysisKind::kPartition ? " and band.horizon_s" : "")
                      : "",
                  {"horizon_s"});
}

// Checks sample_spacing_s against the longest horizon it will be used with.
void CheckSampleSpacing(Checker& c, const json& top, double spacing, double horizon_s, const std::string& horizon_name) {
  if (spacing <= 0.0) return;
  const json* given = nullptr;
  if (top.contains("integration") && top["integration"].is_object() &&
      top["integration"].contains("sample_spacing_s")) {
    given = &top["integration"]["sample_spacing_s"];
  }
  if (spacing > horizon_s) {
    c.Add("/integration/sample_spacing_s",
          "must be <= " + horizon_name + " (" + Num(horizon_s) + " s), or 0 for no dense samples",
          given ? *given : json(spacing));
  } else if (horizon_s / spacing > kMaxSamplesPerTrajectory) {
    c.Add("/integration/sample_spacing_s",
          "must be >= " + horizon_name + " / " + Num(kMaxSamplesPerTrajectory) + " = " +
              Num(horizon_s / kMaxSamplesPerTrajectory) + " s (at most " + Num(kMaxSamplesPerTrajectory) +
              " samples per trajectory)",
          given ? *given : json(spacing));
  }
}

// --- kinds -----------------------------------------------------------------------------

// Every kind-specific top-level key, of any kind.
std::set<std::string> KindKeys() {
  std::set<std::string> keys = {"nu", "loci", "forward_check_s", "end_points", "stop", "search", "band"};
  for (const char* key : kCaptureRegionKeys) keys.insert(key);
  for (const char* key : kSimulateKeys) keys.insert(key);
  return keys;
}

void ReadEndpoints(Object& top, const GameRequest& game, bool game_ok, EndpointsRequest* r) {
  Checker& c = top.checker();
  r->nu = DefaultNuRange();
  ListRule nu_rule{kMaxNuValues, NuRule()};
  bool nu_ok = true;
  if (const json* v = top.Get("nu")) nu_ok = ReadValueList(c, *v, "/nu", nu_rule, &r->nu);
  ReadNumber(top, "forward_check_s", OpenClosed(0.0, 60.0), &r->forward_check_s);
  const json* lv = GetObject(top, "loci");
  if (!lv) return;
  Object o(*lv, "/loci", &c);
  const bool by_contour = o.Has("contour_semi_minor_ft"), by_pk = o.Has("pk");
  if (by_contour == by_pk) {
    c.Add("/loci", "must give exactly one of contour_semi_minor_ft and pk", *lv);
    o.Skip("contour_semi_minor_ft");
    o.Skip("pk");
    o.RejectUnknown();
    return;
  }
  r->has_loci = true;
  r->loci_by_pk = by_pk;
  bool ok = true;
  if (by_pk) {
    ok = ReadValueList(c, *o.Get("pk"), "/loci/pk", {kMaxLociContours, Open(0.0, 1.0)}, &r->loci);
  } else {
    const double a0 = game.target.contour_model.zero_contour_semi_minor_ft;
    const double offset = game.target.contour_model.offset_ft;
    const double hi = std::min(a0, offset);
    NumberRule rule = game_ok ? NumberRule{"must be a finite number within (0, " + Num(hi) +
                                               ") (below zero_contour_semi_minor_ft and offset_ft)",
                                           [hi](double v) { return v > 0.0 && v < hi; }}
                              : Positive();
    ok = ReadValueList(c, *o.Get("contour_semi_minor_ft"), "/loci/contour_semi_minor_ft",
                       {kMaxLociContours, rule}, &r->loci);
  }
  o.RejectUnknown();
  if (ok && by_pk && game_ok) {
    // P_K → a must also stay below offset_ft.
    for (double pk : r->loci.Values()) {
      const PkContourModel& m = game.target.contour_model;
      const double a = SemiMinorFromPk(m, pk);
      if (!(a > 0.0 && a < m.offset_ft && a < m.zero_contour_semi_minor_ft)) {
        c.Add("/loci/pk", "every pk must give a contour with 0 < semi-minor axis < min(offset_ft, "
                          "zero_contour_semi_minor_ft) = " + Num(std::min(m.offset_ft, m.zero_contour_semi_minor_ft)) +
                              " ft",
              pk);
        ok = false;
        break;
      }
    }
  }
  if (ok && nu_ok) {
    const long work = static_cast<long>(r->nu.size()) * static_cast<long>(r->loci.size());
    if (work > kMaxLociWork) {
      c.Add("/loci", "nu values x loci contours must be <= " + std::to_string(kMaxLociWork) + " (this request: " +
                         std::to_string(r->nu.size()) + " x " + std::to_string(r->loci.size()) + ")");
    }
  }
}

void ReadTrajectories(Object& top, const json& doc, const IntegrationRequest& in, TrajectoriesRequest* r) {
  Checker& c = top.checker();
  r->nu = ValueList{};
  r->nu.values = {-0.05};
  const bool has_nu = top.Has("nu"), has_eps = top.Has("end_points");
  bool count_ok = true;
  if (has_nu && has_eps) {
    c.Add("/end_points", "must not be given together with nu (give one of them)", nullptr);
    top.Skip("nu");
    top.Skip("end_points");
    count_ok = false;
  } else if (has_eps) {
    r->by_end_point = true;
    const json& ev = *top.Get("end_points");
    if (!ev.is_array() || ev.empty() || ev.size() > static_cast<std::size_t>(kMaxTrajectories)) {
      c.Add("/end_points",
            "must be an array of 1 to " + std::to_string(kMaxTrajectories) +
                " objects {\"nu\", \"half_plane\": \"upper\"|\"lower\", \"branch\"}" +
                (ev.is_array() ? " (this one holds " + std::to_string(ev.size()) + ")" : ""),
            ev.is_array() ? json(nullptr) : ev);
      count_ok = false;
    } else {
      for (std::size_t i = 0; i < ev.size(); ++i) {
        const std::string ptr = AppendPointer("/end_points", std::to_string(i));
        if (!ev[i].is_object()) {
          c.Add(ptr, "must be an object {\"nu\", \"half_plane\", \"branch\"}", ev[i]);
          continue;
        }
        Object o(ev[i], ptr, &c);
        EndPointSelector s;
        ReadNumber(o, "nu", NuRule(), &s.nu, true);
        const json* hv = o.Get("half_plane");
        if (!hv) {
          c.Add(o.Ptr("half_plane"), "is required (\"upper\" or \"lower\")");
        } else if (hv->is_string() && *hv == "upper") {
          s.half_plane = HalfPlane::kUpper;
        } else if (hv->is_string() && *hv == "lower") {
          s.half_plane = HalfPlane::kLower;
        } else {
          c.Add(o.Ptr("half_plane"), "must be \"upper\" or \"lower\"", *hv);
        }
        ReadInteger(o, "branch", 0, 1000, &s.branch);
        o.RejectUnknown();
        r->end_points.push_back(s);
      }
    }
  } else if (has_nu) {
    count_ok = ReadValueList(c, *top.Get("nu"), "/nu", {kMaxTrajectoryNuValues, NuRule()}, &r->nu);
  }
  if (const json* sv = GetObject(top, "stop")) {
    Object o(*sv, "/stop", &c);
    ReadInteger(o, "q_crossing", 0, 1000, &r->stop_q_crossing);
    if (const json* bv = GetObject(o, "box")) {
      Object b(*bv, "/stop/box", &c);
      PqBox box;
      const NumberRule rule = Closed(-kMaxLengthFt, kMaxLengthFt);
      bool ok = ReadNumber(b, "p_min_ft", rule, &box.p_min_ft);
      ok = ReadNumber(b, "p_max_ft", rule, &box.p_max_ft) && ok;
      ok = ReadNumber(b, "q_min_ft", rule, &box.q_min_ft) && ok;
      ok = ReadNumber(b, "q_max_ft", rule, &box.q_max_ft) && ok;
      b.RejectUnknown();
      if (ok && !(box.p_min_ft < box.p_max_ft)) {
        c.Add("/stop/box/p_min_ft", "min must be < max (p_min_ft < p_max_ft)", box.p_min_ft);
      }
      if (ok && !(box.q_min_ft < box.q_max_ft)) {
        c.Add("/stop/box/q_min_ft", "min must be < max (q_min_ft < q_max_ft)", box.q_min_ft);
      }
      r->box = box;
    }
    o.RejectUnknown();
  }
  // The size of the result: trajectories × samples per trajectory.
  if (count_ok && in.sample_spacing_s > 0.0 && in.sample_spacing_s <= in.horizon_s) {
    const double trajectories =
        r->by_end_point ? static_cast<double>(r->end_points.size()) : 4.0 * static_cast<double>(r->nu.size());
    const double samples = trajectories * (std::floor(in.horizon_s / in.sample_spacing_s) + 1.0);
    if (samples > kMaxTotalSamples) {
      const json* given = nullptr;
      if (doc.contains("integration") && doc["integration"].is_object() &&
          doc["integration"].contains("sample_spacing_s")) {
        given = &doc["integration"]["sample_spacing_s"];
      }
      c.Add("/integration/sample_spacing_s",
            "would give about " + Num(samples) + " samples (" + Num(trajectories) +
                " trajectories, counting 4 per nu value); at most " + Num(kMaxTotalSamples) +
                " are returned: increase sample_spacing_s or request fewer trajectories",
            given ? *given : json(in.sample_spacing_s));
    }
  }
}

// vv: the variable-velocity x_DS (core VvDispersalOptions): the ν search of F(ν) = ψ at
// the first q = 0 crossing on [nu_min, nu_max] (ν may be ≥ 0), with the singular-arc
// method of ch. V (V̇ ≡ 0 for both players) searching [nu_min, min(nu_max, −0.001)].
void ReadSearch(Object& top, bool vv, SearchRequest* s) {
  if (vv) *s = VvSearchDefaults();
  const json* sv = GetObject(top, "search");
  if (!sv) return;
  Checker& c = top.checker();
  Object o(*sv, "/search", &c);
  const NumberRule nu_rule =
      vv ? NumberRule{"must be a finite number within [-" + Num(kMaxAbsNu) + ", " + Num(kMaxAbsNu) + "]",
                      [](double v) { return std::abs(v) <= kMaxAbsNu; }}
         : NumberRule{"must be a finite number within [-" + Num(kMaxAbsNu) + ", 0)",
                      [](double v) { return v >= -kMaxAbsNu && v < 0.0; }};
  bool ok = ReadNumber(o, "nu_min", nu_rule, &s->nu_min);
  ok = ReadNumber(o, "nu_max", nu_rule, &s->nu_max) && ok;
  if (ok && !(s->nu_min < s->nu_max)) c.Add("/search/nu_min", "min must be < max (nu_min < nu_max)", s->nu_min);
  if (ok && vv && !(s->nu_min < kVvSingularArcNuMax)) {
    c.Add("/search/nu_min",
          "must be < " + Num(kVvSingularArcNuMax) +
              " with variable_velocity (the singular-arc method, used when V̇ ≡ 0, searches [nu_min, "
              "min(nu_max, " + Num(kVvSingularArcNuMax) + ")])",
          s->nu_min);
  }
  ReadInteger(o, "nu_samples", 2, kMaxSearchSamples, &s->nu_samples);
  ReadNumber(o, "max_dwell_s", OpenClosed(0.0, 600.0), &s->max_dwell_s);
  ReadInteger(o, "dwell_samples", 2, kMaxSearchSamples, &s->dwell_samples);
  ReadNumber(o, "horizon_s", OpenClosed(0.0, 600.0), &s->horizon_s);
  o.RejectUnknown();
}

// The end speeds of a variable-velocity band: each must be a valid end speed of its
// player (the rule of game.pursuer/evader.speed_ft_s).
void ReadEndSpeeds(Object& band, const GameRequest& game, bool game_ok, std::vector<VvEndSpeeds>* out) {
  const json* v = band.Get("end_speeds");
  if (!v) return;
  Checker& c = band.checker();
  const std::string ptr = band.Ptr("end_speeds");
  if (!v->is_array() || v->empty() || v->size() > static_cast<std::size_t>(kMaxEndSpeedPairs)) {
    c.Add(ptr,
          "must be an array of 1 to " + std::to_string(kMaxEndSpeedPairs) +
              " objects {\"pursuer_ft_s\", \"evader_ft_s\"} (end speeds V(t_f))" +
              (v->is_array() ? " (this one holds " + std::to_string(v->size()) + ")" : ""),
          v->is_array() ? json(nullptr) : *v);
    return;
  }
  auto rule = [&](const PlayerRequest& player) {
    if (!game_ok) return Positive();
    const AircraftModel model(player.aircraft, game.altitude_ft);
    const double lo = model.MinSpeed(), hi = model.MaxSpeed();
    return NumberRule{"must lie in the aircraft model's speed domain at " + Num(game.altitude_ft) + " ft: " +
                          Num(lo) + " < end speed <= " + Num(hi) +
                          " ft/s (as game.pursuer/evader.speed_ft_s, the end speed V(t_f))",
                      [lo, hi](double s) { return s > lo && s <= hi; }};
  };
  const NumberRule pursuer_rule = rule(game.pursuer), evader_rule = rule(game.evader);
  for (std::size_t i = 0; i < v->size(); ++i) {
    const std::string item = AppendPointer(ptr, std::to_string(i));
    if (!(*v)[i].is_object()) {
      c.Add(item, "must be an object {\"pursuer_ft_s\", \"evader_ft_s\"}", (*v)[i]);
      continue;
    }
    Object o((*v)[i], item, &c);
    VvEndSpeeds s;
    ReadNumber(o, "pursuer_ft_s", pursuer_rule, &s.pursuer_ft_s, true);
    ReadNumber(o, "evader_ft_s", evader_rule, &s.evader_ft_s, true);
    o.RejectUnknown();
    out->push_back(s);
  }
}

void ReadBand(Object& top, const GameRequest& game, bool game_ok, BandRequest* b) {
  const bool vv = game.IsVariableVelocity();
  b->nu = DefaultNuRange();
  if (const json* bv = GetObject(top, "band")) {
    Checker& c = top.checker();
    Object o(*bv, "/band", &c);
    bool nu_ok = true;
    if (const json* v = o.Get("nu")) nu_ok = ReadValueList(c, *v, "/band/nu", {kMaxBandNuValues, NuRule()}, &b->nu);
    if (vv) {
      ReadEndSpeeds(o, game, game_ok, &b->end_speeds);
    } else {
      ReadInteger(o, "singular_family_samples", 0, 2000, &b->singular_family_samples);
    }
    ReadInteger(o, "bins", 1, 1000, &b->bins);
    ReadNumber(o, "horizon_s", OpenClosed(0.0, 3600.0), &b->horizon_s);
    o.RejectUnknown(vv ? "the variable_velocity model has no singular-arc family: its band is traced by the nu "
                         "family alone (docs/VARIABLE_VELOCITY.md §5b)"
                       : "only the variable_velocity model sweeps end speeds",
                    {vv ? "singular_family_samples" : "end_speeds"});
    const std::size_t work = b->nu.size() * std::max<std::size_t>(b->end_speeds.size(), 1);
    if (vv && nu_ok && work > static_cast<std::size_t>(kMaxBandNuValues)) {
      c.Add("/band/end_speeds", "band.nu values x end_speeds pairs must be <= " + std::to_string(kMaxBandNuValues) +
                                    " (this request: " + std::to_string(b->nu.size()) + " x " +
                                    std::to_string(b->end_speeds.size()) + ")",
            o.Has("end_speeds") ? bv->at("end_speeds") : json(nullptr));
    }
  }
  if (vv && b->end_speeds.empty()) b->end_speeds.push_back({game.pursuer.speed_ft_s, game.evader.speed_ft_s});
}

}  // namespace

const char* AnalysisKindToString(AnalysisKind kind) {
  switch (kind) {
    case AnalysisKind::kEndpoints: return "endpoints";
    case AnalysisKind::kTrajectories: return "trajectories";
    case AnalysisKind::kDispersal: return "dispersal";
    case AnalysisKind::kPartition: return "partition";
    case AnalysisKind::kCaptureRegion: return "capture_region";
    case AnalysisKind::kSimulate: return "simulate";
  }
  return "unknown";
}

bool StringToAnalysisKind(std::string_view name, AnalysisKind* kind) {
  for (AnalysisKind k : kAllAnalysisKinds) {
    if (name == AnalysisKindToString(k)) {
      *kind = k;
      return true;
    }
  }
  return false;
}

std::vector<double> ValueList::Values() const {
  if (!is_range) return values;
  std::vector<double> out(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    out[static_cast<std::size_t>(i)] = min + (max - min) * static_cast<double>(i) / static_cast<double>(count - 1);
  }
  out.back() = max;
  return out;
}

double TargetRequest::SemiMinorFt() const {
  return given_as_pk ? SemiMinorFromPk(contour_model, pk) : contour_semi_minor_ft;
}

Expected<AnalysisRequest, std::vector<Violation>> ValidateAnalysisRequest(const json& doc) {
  std::vector<Violation> violations;
  Checker c(&violations);
  if (!doc.is_object()) {
    c.Add("", "the request must be a JSON object", doc.is_structured() ? json(nullptr) : doc);
    return MakeUnexpected(std::move(violations));
  }
  AnalysisRequest r;
  Object top(doc, "", &c);
  bool kind_known = false;
  const json* kv = top.Get("kind");
  if (!kv) {
    c.Add("/kind", "is required (one of: endpoints, trajectories, dispersal, partition, capture_region, simulate)");
  } else if (kv->is_string() && StringToAnalysisKind(kv->get<std::string>(), &r.kind)) {
    kind_known = true;
  } else {
    c.Add("/kind", "must be one of: endpoints, trajectories, dispersal, partition, capture_region, simulate", *kv);
  }
  bool game_ok = false;
  ReadGame(top, r.kind, kind_known, &r.game, &game_ok);
  ReadIntegration(top, r.kind, kind_known, &r.integration);
  const IntegrationRequest& in = r.integration;
  if (!kind_known) {
    // The kind-specific fields cannot be checked without a kind; do not call them unknown.
    for (const std::string& key : KindKeys()) top.Skip(key);
  } else {
    switch (r.kind) {
      case AnalysisKind::kEndpoints:
        ReadEndpoints(top, r.game, game_ok, &r.endpoints);
        break;
      case AnalysisKind::kTrajectories:
        CheckSampleSpacing(c, doc, in.sample_spacing_s, in.horizon_s, "integration.horizon_s");
        ReadTrajectories(top, doc, in, &r.trajectories);
        break;
      case AnalysisKind::kDispersal:
      case AnalysisKind::kPartition: {
        ReadSearch(top, r.game.IsVariableVelocity(), &r.search);
        if (r.kind == AnalysisKind::kPartition) ReadBand(top, r.game, game_ok, &r.band);
        // The reported x_DS trajectories run for up to 2·search.horizon_s + max_dwell_s.
        CheckSampleSpacing(c, doc, in.sample_spacing_s, 2.0 * r.search.horizon_s + r.search.max_dwell_s,
                           "2 * search.horizon_s + search.max_dwell_s");
        break;
      }
      case AnalysisKind::kCaptureRegion:
        ReadCaptureRegion(top, r.game, game_ok, &r.capture_region);
        break;
      case AnalysisKind::kSimulate:
        ReadSimulate(top, r.game, game_ok, &r.simulate);
        break;
    }
    std::set<std::string> noted = KindKeys();
    noted.insert("integration");
    top.RejectUnknown(std::string("not used by kind ") + AnalysisKindToString(r.kind), noted);
  }
  if (c.total() == 0) {
    // Belt and braces: the resolved game must satisfy core's own checks.
    try {
      (void)ResolveGame(r.game);  // with variable_velocity: ResolveVvGame too
      if (r.kind == AnalysisKind::kPartition && r.game.IsVariableVelocity()) {
        // Each end-speed pair is the game at those end speeds (ComputeVvPartition's check).
        VvGame g = ResolveVvGame(r.game);
        for (std::size_t i = 0; i < r.band.end_speeds.size(); ++i) {
          g.pursuer_speed_tf_ft_s = r.band.end_speeds[i].pursuer_ft_s;
          g.evader_speed_tf_ft_s = r.band.end_speeds[i].evader_ft_s;
          std::string error;
          if (!g.IsValid(&error)) c.Add("/band/end_speeds/" + std::to_string(i), "is not usable: " + error);
        }
      }
    } catch (const InternalError& e) {
      c.Add("/game", std::string("is not usable: ") + e.what());
    }
  }
  if (c.total() > 0) {
    c.Finish();
    return MakeUnexpected(std::move(violations));
  }
  return r;
}

Expected<AnalysisRequest, std::vector<Violation>> ParseAnalysisRequest(std::string_view body, const Limits& limits) {
  auto doc = ParseJsonDocument(body, limits);
  if (!doc) return MakeUnexpected(doc.error());
  return ValidateAnalysisRequest(doc.value());
}

SearchRequest VvSearchDefaults() {
  const VvDispersalOptions d;
  SearchRequest s;
  s.nu_min = d.nu_min;
  s.nu_max = d.nu_max;
  s.nu_samples = d.nu_samples;
  s.max_dwell_s = d.singular_arc.max_dwell_s;
  s.dwell_samples = d.singular_arc.dwell_samples;
  s.horizon_s = d.search_horizon_s;
  return s;
}

VvGame ResolveVvGame(const GameRequest& g) {
  try {
    VvGame game{VvPlayer(AircraftModel(g.pursuer.aircraft, g.altitude_ft), g.pursuer.turn_limit),
                VvPlayer(AircraftModel(g.evader.aircraft, g.altitude_ft), g.evader.turn_limit)};
    game.pursuer_speed_tf_ft_s = g.pursuer.speed_ft_s;
    game.evader_speed_tf_ft_s = g.evader.speed_ft_s;
    game.target.model = g.target.contour_model;
    game.target.semi_minor_ft = g.target.SemiMinorFt();
    std::string error;
    if (!game.IsValid(&error)) throw InternalError("resolved variable-velocity game is invalid: " + error);
    return game;
  } catch (const std::invalid_argument& e) {
    throw InternalError(std::string("resolving the variable-velocity game: ") + e.what());
  }
}

CvGame ResolveGame(const GameRequest& g) {
  if (g.IsVariableVelocity()) return TerminalCvGame(ResolveVvGame(g));  // the VV end points' game
  try {
    CvGame game;
    game.pursuer_speed_ft_s = g.pursuer.speed_ft_s;
    game.evader_speed_ft_s = g.evader.speed_ft_s;
    const AircraftModel pursuer_model(g.pursuer.aircraft, g.altitude_ft);
    const AircraftModel evader_model(g.evader.aircraft, g.altitude_ft);
    game.pursuer_u_max = MaxTurnControlFor(pursuer_model, g.pursuer.turn_limit, g.pursuer.speed_ft_s);
    game.evader_u_max = MaxTurnControlFor(evader_model, g.evader.turn_limit, g.evader.speed_ft_s);
    game.target.model = g.target.contour_model;
    game.target.semi_minor_ft = g.target.SemiMinorFt();
    std::string error;
    if (!game.IsValid(&error)) throw InternalError("resolved game is invalid: " + error);
    return game;
  } catch (const std::invalid_argument& e) {
    throw InternalError(std::string("resolving the game: ") + e.what());
  }
}

levelset::CvGameParameters ResolveLevelSetGame(const GameRequest& g) { return capture::LevelSetGame(ResolveGame(g)); }

capture::CaptureTarget ResolveCaptureTarget(const GameRequest& g, const CaptureSchemeRequest& scheme) {
  constexpr double kDegree = 3.14159265358979323846 / 180.0;
  capture::CaptureTarget t;
  t.shape = g.target.shape;
  t.radius_ft = g.target.radius_ft;
  t.contour.model = g.target.contour_model;
  t.contour.semi_minor_ft = g.target.SemiMinorFt();
  t.boresight_tolerance_rad = g.target.boresight_tolerance_deg * kDegree;
  t.angle_scale_ft = scheme.angle_scale_ft_per_rad;
  std::string error;
  if (!t.IsValid(&error)) throw InternalError("resolved capture target is invalid: " + error);
  return t;
}

levelset::LevelSetOptions ResolveLevelSetOptions(const CaptureComputationRequest& c) {
  levelset::LevelSetOptions o;
  o.spatial = c.scheme.spatial;
  o.time = c.scheme.time;
  o.cfl = c.scheme.cfl;
  o.dissipation = c.scheme.dissipation;
  o.horizon = c.horizon_s;
  o.convergence = c.convergence;
  o.convergence_window = c.convergence_window_s;
  return o;
}

capture::VvCaptureGridSpec ResolveVvCaptureGrid(const CaptureComputationRequest& c) {
  capture::VvCaptureGridSpec g;
  g.position_heading = c.grid;
  g.pursuer_speed_min_ft_s = c.pursuer_speed.min_ft_s;
  g.pursuer_speed_max_ft_s = c.pursuer_speed.max_ft_s;
  g.pursuer_speed_nodes = c.pursuer_speed.nodes;
  g.evader_speed_min_ft_s = c.evader_speed.min_ft_s;
  g.evader_speed_max_ft_s = c.evader_speed.max_ft_s;
  g.evader_speed_nodes = c.evader_speed.nodes;
  std::string error;
  if (!g.IsValid(&error)) throw InternalError("resolved variable-velocity grid is invalid: " + error);
  return g;
}

}  // namespace pkbarrier::api
