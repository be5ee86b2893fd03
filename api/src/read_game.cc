// Reading and resolving the game of a request: model, altitude, players (speed, turn
// limit, aircraft), target. Every rule is stated in the violation it produces.
#include <cmath>
#include <optional>

#include "option_tables.h"
#include "pkbarrier/api/errors.h"
#include "readers.h"

namespace pkbarrier::api::readers {
namespace {

using nlohmann::json;
using namespace request_reader;
using options::AircraftTable;

constexpr double kMaxSpeedOverrideFtS = 5000.0;
constexpr double kMaxLoadFactor = 20.0;
constexpr double kMaxTurnRateRadS = 5.0;

// The aircraft object. The variable-velocity model reads the thrust law, drag polar, lift
// fit and Mach limit too. Returns false when a field was rejected.
bool ReadAircraft(Object& a, VelocityModel model, double altitude_ft, bool altitude_ok, AircraftParameters* p) {
  bool ok = true, s0_ok = true, s1_ok = true;
  for (const auto& row : AircraftTable(model)) {
    const bool row_ok = options::ReadOption(a, row, p);
    ok = row_ok && ok;
    if (row.name == "lift_slope_per_ft_s") s0_ok = row_ok;
    if (row.name == "lift_slope_altitude_per_kft") s1_ok = row_ok;
  }
  if (model == VelocityModel::kConstant) {
    const std::vector<std::string> vv = options::VariableVelocityAircraftNames();
    a.RejectUnknown("only the variable_velocity model uses the thrust law, drag polar, lift fit and Mach limit",
                    std::set<std::string>(vv.begin(), vv.end()));
    return ok;
  }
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
  return ok;
}

// Returns true when the fields its aircraft's speed domain depends on (speed, aircraft)
// were accepted: the speed can then be checked against the resolved aircraft.
bool ReadPlayer(Object& game_obj, const std::string& key, VelocityModel model, bool altitude_ok, double altitude_ft,
                PlayerRequest* player) {
  const json* pv = GetObject(game_obj, key, true);
  if (!pv) return false;
  Checker& c = game_obj.checker();
  Object o(*pv, game_obj.Ptr(key), &c);
  // With variable velocity the aircraft is always used (thrust and drag), also with an override.
  const bool aircraft_always_used = model == VelocityModel::kVariable;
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
  if (has_rate) rate_ok = ReadNumber(o, "turn_rate_rad_s", OpenClosed(0.0, kMaxTurnRateRadS), &rate);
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
    if ((has_load || has_rate) && !aircraft_always_used) {
      c.Add(o.Ptr("aircraft"),
            "must not be given together with load_factor_max or turn_rate_rad_s (the aircraft "
            "model is not used with a turn-limit override; the variable_velocity model uses it for "
            "thrust and drag)",
            *av);
      aircraft_ok = false;
    }
    Object a(*av, o.Ptr("aircraft"), &c);
    aircraft_ok = ReadAircraft(a, model, altitude_ft, altitude_ok, &player->aircraft) && aircraft_ok;
  } else if (o.Has("aircraft")) {
    aircraft_ok = false;
  }
  o.RejectUnknown();
  if (!speed_ok) return false;
  const bool uses_aircraft = player->turn_limit.kind == TurnLimit::Kind::kAircraftModel || aircraft_always_used;
  if (!uses_aircraft && load_ok && rate_ok && player->speed_ft_s > kMaxSpeedOverrideFtS) {
    c.Add(o.Ptr("speed_ft_s"), "must be <= " + Num(kMaxSpeedOverrideFtS) + " ft/s", pv->at("speed_ft_s"));
  }
  return aircraft_ok;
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
      ReadNumber(o, "radius_ft", OpenClosed(0.0, options::kMaxLengthFt), &target->radius_ft, true);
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
    model_ok = options::ReadOptions(m, options::ContourModelTable(), &target->contour_model);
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

// The speed-domain rule of a player's speed (when the aircraft is used: always with
// variable velocity, else unless a turn-limit override replaces it).
bool CheckSpeedDomain(Checker& c, const json& doc, const GameRequest& g, const char* key, const PlayerRequest& player,
                      const AircraftModel& aircraft, const char* speed_meaning) {
  const bool uses_aircraft =
      player.turn_limit.kind == TurnLimit::Kind::kAircraftModel || g.model == VelocityModel::kVariable;
  if (!uses_aircraft || aircraft.IsSpeedValid(player.speed_ft_s)) return true;
  c.Add(std::string("/game/") + key + "/speed_ft_s",
        std::string("must lie in the aircraft model's speed domain at ") + Num(g.altitude_ft) + " ft: " +
            Num(aircraft.MinSpeed()) + " < speed_ft_s <= " + Num(aircraft.MaxSpeed()) +
            " ft/s (above the slowest speed with a level turn, n_lift > 1, and at most Mach " +
            Num(player.aircraft.max_mach) + ")" + speed_meaning,
        doc.at("game").at(key).at("speed_ft_s"));
  return false;
}

}  // namespace

GameReadState ReadGame(Object& top, AnalysisKind kind, bool kind_known, GameRequest* game) {
  GameReadState state;
  const bool level_set = kind_known && IsLevelSetKind(kind);
  const std::size_t before = top.checker().total();
  const json* gv = GetObject(top, "game", true);
  if (gv) {
    Checker& c = top.checker();
    Object o(*gv, "/game", &c);
    if (const json* mv = o.Get("model")) {
      if (!mv->is_string() || !StringToVelocityModel(mv->get<std::string>(), &game->model)) {
        c.Add("/game/model", "must be \"constant_velocity\" or \"variable_velocity\"", *mv);
      }
    }
    state.altitude_ok = options::ReadOptions(o, options::GameTable(), game);
    state.pursuer_ok = ReadPlayer(o, "pursuer", game->model, state.altitude_ok, game->altitude_ft, &game->pursuer);
    state.evader_ok = ReadPlayer(o, "evader", game->model, state.altitude_ok, game->altitude_ft, &game->evader);
    // The boresight tolerance must span two ψ cells of the grid (capture_analysis.cc notes
    // less): the VV default grid has 3.33° cells, and its default δ is 10° (three).
    if (game->model == VelocityModel::kVariable && level_set) {
      game->target.boresight_tolerance_deg = kVvDefaultBoresightToleranceDeg;
    }
    ReadTarget(o, level_set, &game->target);
    o.RejectUnknown();
  }
  state.all = top.checker().total() == before;
  return state;
}

GameResolution ResolveGame(Checker& c, const json& doc, const GameRequest& g, const GameReadState& state,
                           AnalysisKind kind, bool kind_known) {
  GameResolution out;
  if (!state.altitude_ok) return out;  // the speed domains are unknown; reported under /game
  std::optional<AircraftModel> pursuer, evader;
  try {
    pursuer.emplace(g.pursuer.aircraft, g.altitude_ft);
    evader.emplace(g.evader.aircraft, g.altitude_ft);
  } catch (const std::invalid_argument& e) {
    if (state.all) c.Add("/game", std::string("is not usable: ") + e.what());
    return out;
  }
  out.domains = SpeedDomains{pursuer->MinSpeed(), pursuer->MaxSpeed(), evader->MinSpeed(), evader->MaxSpeed()};
  const bool vv = g.model == VelocityModel::kVariable;
  const char* meaning = !vv ? ""
                        : kind_known && IsLevelSetKind(kind) ? "; with variable_velocity it is the start speed"
                                                             : "; with variable_velocity it is the end speed V(t_f)";
  bool speeds_ok = true;
  if (state.pursuer_ok) speeds_ok = CheckSpeedDomain(c, doc, g, "pursuer", g.pursuer, *pursuer, meaning) && speeds_ok;
  if (state.evader_ok) speeds_ok = CheckSpeedDomain(c, doc, g, "evader", g.evader, *evader, meaning) && speeds_ok;
  if (!state.all || !speeds_ok) return out;
  try {
    // Belt and braces: the resolved game must satisfy core's own checks.
    out.model = MakeGameModel(g, std::move(*pursuer), std::move(*evader));
  } catch (const InternalError& e) {
    c.Add("/game", std::string("is not usable: ") + e.what());
  }
  return out;
}

}  // namespace pkbarrier::api::readers
