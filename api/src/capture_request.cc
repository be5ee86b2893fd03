// Validation of the level-set kinds (capture_region, simulate). Every rule is stated in
// the violation it produces; api/README.md lists them.
#include "capture_request.h"

#include <cmath>
#include <string>

#include "pkbarrier/aircraft.h"
#include "pkbarrier/api/json_output.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;
using namespace request_reader;

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxCoordinateFt = 1e6;
constexpr double kMaxHorizonS = 600.0;
// Nodes of a speed axis: as for every axis, the widest scheme's stencil (VvCaptureGridSpec).
constexpr int kMinSpeedNodes = 5;

// Each aircraft's speed domain [MinSpeed, MaxSpeed] at the altitude, ft/s (an axis may end at
// MinSpeed, where u_max = 0; a start speed must exceed it); known = false when
// the game's aircraft or altitude is invalid (reported under /game).
struct SpeedDomain {
  bool known = false;
  double pursuer_min = 0.0, pursuer_max = 0.0, evader_min = 0.0, evader_max = 0.0;
};
SpeedDomain SpeedDomainOf(const GameRequest& game) {
  SpeedDomain d;
  try {
    const AircraftModel p(game.pursuer.aircraft, game.altitude_ft), e(game.evader.aircraft, game.altitude_ft);
    d = {true, p.MinSpeed(), p.MaxSpeed(), e.MinSpeed(), e.MaxSpeed()};
  } catch (const std::invalid_argument&) {
    d.known = false;
  }
  return d;
}

// The defaults of a computation for the game's model: variable_velocity uses the 5-D
// budget of VvCaptureGridSpec (coarser X, Y, ψ; speed axes over each aircraft's domain).
void InitComputation(const GameRequest& game, CaptureComputationRequest* c) {
  if (!game.IsVariableVelocity()) return;
  const capture::VvCaptureGridSpec defaults;
  c->variable_velocity = true;
  c->grid = defaults.position_heading;
  if (!c->grid.psi_periodic) {  // the canonical form keeps ψ in degrees
    c->psi_min_deg = std::round(c->grid.psi_min_rad * 180.0 / kPi * 1e9) / 1e9;
    c->psi_max_deg = std::round(c->grid.psi_max_rad * 180.0 / kPi * 1e9) / 1e9;
  }
  const SpeedDomain d = SpeedDomainOf(game);
  c->pursuer_speed = {d.pursuer_min, d.pursuer_max, defaults.pursuer_speed_nodes};
  c->evader_speed = {d.evader_min, d.evader_max, defaults.evader_speed_nodes};
}

// variable_velocity: the start speeds (game.*.speed_ft_s) must lie on the speed axes, where
// the value function is known.
void CheckStartSpeeds(Checker& c, const GameRequest& game, const CaptureComputationRequest& comp, const std::string& grid_ptr) {
  if (!comp.variable_velocity) return;
  const struct {
    const char* player;
    double speed;
    const SpeedAxisRequest& axis;
  } rows[] = {{"pursuer", game.pursuer.speed_ft_s, comp.pursuer_speed}, {"evader", game.evader.speed_ft_s, comp.evader_speed}};
  for (const auto& r : rows) {
    if (r.speed >= r.axis.min_ft_s && r.speed <= r.axis.max_ft_s) continue;
    c.Add(std::string("/game/") + r.player + "/speed_ft_s",
          "must lie within " + grid_ptr + "/" + r.player + "_speed_ft_s [" + Num(r.axis.min_ft_s) + ", " +
              Num(r.axis.max_ft_s) + "] ft/s: with variable_velocity it is the start speed, and the value function is known on "
              "its speed axes only",
          r.speed);
  }
}

// One grid axis {min, max, nodes}.
bool ReadAxis(Object& grid, const std::string& key, bool required, double* min, double* max, int* nodes) {
  const json* v = GetObject(grid, key, required);
  if (!v) return !required && !grid.Has(key);
  Object o(*v, grid.Ptr(key), &grid.checker());
  const NumberRule rule = Closed(-kMaxCoordinateFt, kMaxCoordinateFt);
  bool ok = ReadNumber(o, "min", rule, min, true);
  ok = ReadNumber(o, "max", rule, max, true) && ok;
  ok = ReadInteger(o, "nodes", 5, kMaxGridNodesPerDim, nodes, true) && ok;
  o.RejectUnknown();
  if (ok && !(*min < *max)) {
    grid.checker().Add(o.Ptr("min"), "min must be < max", *min);
    ok = false;
  }
  return ok;
}

// variable_velocity: one player's speed axis {min, max, nodes} within its aircraft's speed
// domain [domain_min, domain_max] (ft/s); *axis holds the resolved default on entry.
bool ReadSpeedAxis(Object& grid, const std::string& key, double domain_min, double domain_max, SpeedAxisRequest* axis) {
  const json* v = GetObject(grid, key);
  if (!v) return !grid.Has(key);
  Object o(*v, grid.Ptr(key), &grid.checker());
  const std::string domain = "[" + Num(domain_min) + ", " + Num(domain_max) + "] ft/s";
  const NumberRule rule{"must be a finite number within the aircraft model's speed domain " + domain +
                            " (MinSpeed: the slowest level turn; MaxSpeed: the Mach limit)",
                        [=](double d) { return d >= domain_min && d <= domain_max; }};
  bool ok = ReadNumber(o, "min", rule, &axis->min_ft_s);
  ok = ReadNumber(o, "max", rule, &axis->max_ft_s) && ok;
  ok = ReadInteger(o, "nodes", kMinSpeedNodes, kMaxGridNodesPerDim, &axis->nodes) && ok;
  o.RejectUnknown();
  if (ok && !(axis->min_ft_s < axis->max_ft_s)) {
    grid.checker().Add(o.Ptr("min"), "min must be < max (" + Num(axis->max_ft_s) + " ft/s)", axis->min_ft_s);
    ok = false;
  }
  return ok;
}

void ReadGrid(Object& parent, const GameRequest& game, CaptureComputationRequest* computation) {
  capture::CaptureGridSpec* g = &computation->grid;
  const bool circle = game.target.shape == capture::TargetShape::kCircle;
  const json* v = GetObject(parent, "grid", circle);  // required (no default) for a circle
  if (!v) return;
  Checker& c = parent.checker();
  Object o(*v, parent.Ptr("grid"), &c);
  const bool vv = computation->variable_velocity;
  if (vv) {
    const SpeedDomain d = SpeedDomainOf(game);
    if (d.known) {
      ReadSpeedAxis(o, "pursuer_speed_ft_s", d.pursuer_min, d.pursuer_max, &computation->pursuer_speed);
      ReadSpeedAxis(o, "evader_speed_ft_s", d.evader_min, d.evader_max, &computation->evader_speed);
    } else {
      o.Skip("pursuer_speed_ft_s");  // the aircraft is invalid: reported under /game
      o.Skip("evader_speed_ft_s");
    }
  }
  bool ok = ReadAxis(o, "x_ft", circle, &g->x_min_ft, &g->x_max_ft, &g->x_nodes);
  ok = ReadAxis(o, "y_ft", circle, &g->y_min_ft, &g->y_max_ft, &g->y_nodes) && ok;
  ok = ReadInteger(o, "psi_nodes", 8, 3600, &g->psi_nodes) && ok;
  if (const json* pv = GetObject(o, "psi_deg")) {
    Object p(*pv, o.Ptr("psi_deg"), &c);
    double lo = 0.0, hi = 0.0;
    const bool lo_ok = ReadNumber(p, "min", {"must be a finite number within [-180, 0)", [](double d) { return d >= -180.0 && d < 0.0; }}, &lo, true);
    const bool hi_ok = ReadNumber(p, "max", {"must be a finite number within (0, 180]", [](double d) { return d > 0.0 && d <= 180.0; }}, &hi, true);
    p.RejectUnknown();
    if (lo_ok && hi_ok) {
      g->psi_periodic = false;
      computation->psi_min_deg = lo;
      computation->psi_max_deg = hi;
      g->psi_min_rad = lo * kPi / 180.0;
      g->psi_max_rad = hi * kPi / 180.0;
    }
    ok = ok && lo_ok && hi_ok;
  } else if (o.Has("psi_deg")) {
    ok = false;
  }
  o.RejectUnknown("only the variable_velocity model has speed axes (its speeds are state variables)",
                  {"pursuer_speed_ft_s", "evader_speed_ft_s"});
  if (ok) {
    long total = static_cast<long>(g->x_nodes) * g->y_nodes * g->psi_nodes;
    std::string product = "x_ft.nodes * y_ft.nodes * psi_nodes";
    if (vv) {
      total *= static_cast<long>(computation->pursuer_speed.nodes) * computation->evader_speed.nodes;
      product += " * pursuer_speed_ft_s.nodes * evader_speed_ft_s.nodes";
    }
    if (total > kMaxGridNodes) {
      c.Add(o.pointer(), "must have at most " + std::to_string(kMaxGridNodes) + " nodes in all (" + product + " = " +
                             std::to_string(total) + ")");
    }
  }
}

void ReadScheme(Object& parent, CaptureSchemeRequest* s) {
  const json* v = GetObject(parent, "scheme");
  if (!v) return;
  Object o(*v, parent.Ptr("scheme"), &parent.checker());
  std::string name = levelset::SpatialSchemeToString(s->spatial);
  if (ReadChoice(o, "spatial", {"upwind1", "eno2", "eno3", "weno5"}, &name)) levelset::StringToSpatialScheme(name, &s->spatial);
  name = levelset::TimeSchemeToString(s->time);
  if (ReadChoice(o, "time", {"rk1", "rk2", "rk3"}, &name)) levelset::StringToTimeScheme(name, &s->time);
  name = levelset::DissipationToString(s->dissipation);
  if (ReadChoice(o, "dissipation", {"global", "local"}, &name)) levelset::StringToDissipation(name, &s->dissipation);
  ReadNumber(o, "cfl", OpenClosed(0.0, 1.0), &s->cfl);
  ReadNumber(o, "angle_scale_ft_per_rad", OpenClosed(0.0, kMaxCoordinateFt), &s->angle_scale_ft_per_rad);
  o.RejectUnknown();
}

void ReadComputation(Object& parent, const GameRequest& game, CaptureComputationRequest* c) {
  ReadGrid(parent, game, c);
  ReadScheme(parent, &c->scheme);
  const bool horizon_ok = ReadNumber(parent, "horizon_s", OpenClosed(0.0, kMaxHorizonS), &c->horizon_s);
  if (const json* v = GetObject(parent, "convergence")) {
    Object o(*v, parent.Ptr("convergence"), &parent.checker());
    std::string name = levelset::ConvergenceCriterionToString(c->convergence);
    if (ReadChoice(o, "criterion", {"zero_level_set", "value_change", "none"}, &name)) {
      levelset::StringToConvergenceCriterion(name, &c->convergence);
    }
    double window = c->convergence_window_s;
    if (ReadNumber(o, "window_s", OpenClosed(0.0, kMaxHorizonS), &window)) c->convergence_window_s = window;
    o.RejectUnknown();
  }
  if (horizon_ok && c->convergence != levelset::ConvergenceCriterion::kNone &&
      c->convergence_window_s > c->horizon_s) {
    parent.checker().Add(parent.Ptr("convergence") + "/window_s",
                         "must be <= horizon_s (" + Num(c->horizon_s) + " s)", c->convergence_window_s);
  }
}

}  // namespace

void ReadCaptureRegion(Object& top, const GameRequest& game, bool game_ok, CaptureRegionRequest* r) {
  Checker& c = top.checker();
  InitComputation(game, &r->computation);
  const std::size_t before = c.total();
  ReadComputation(top, game, &r->computation);
  if (game_ok && c.total() == before) CheckStartSpeeds(c, game, r->computation, "/grid");
  if (const json* pv = top.Get("probe")) {
    if (!pv->is_array() || pv->size() > static_cast<std::size_t>(kMaxProbePoints)) {
      c.Add("/probe", "must be an array of at most " + std::to_string(kMaxProbePoints) + " states [x_ft, y_ft, psi_rad]",
            pv->is_array() ? json(nullptr) : *pv);
    } else {
      for (std::size_t i = 0; i < pv->size(); ++i) {
        const json& e = (*pv)[i];
        const std::string ptr = "/probe/" + std::to_string(i);
        bool ok = e.is_array() && e.size() == 3;
        std::array<double, 3> x{};
        for (std::size_t k = 0; ok && k < 3; ++k) {
          ok = e[k].is_number() && std::isfinite(e[k].get<double>()) &&
               std::abs(e[k].get<double>()) <= (k < 2 ? kMaxCoordinateFt : 1000.0);
          if (ok) x[k] = e[k].get<double>();
        }
        if (!ok) {
          c.Add(ptr, "must be [x_ft, y_ft, psi_rad]: finite, |x_ft|, |y_ft| <= 1e6, |psi_rad| <= 1000", e);
        } else {
          r->probe.push_back(x);
        }
      }
    }
  }
  if (const json* sv = GetObject(top, "slices")) {
    Object o(*sv, "/slices", &c);
    if (const json* pv = o.Get("psi_deg")) {
      if (!pv->is_array() || pv->size() > static_cast<std::size_t>(kMaxSlices)) {
        c.Add("/slices/psi_deg", "must be an array of at most " + std::to_string(kMaxSlices) + " angles in [-180, 180]",
              pv->is_array() ? json(nullptr) : *pv);
      } else {
        r->slice_psi_deg.clear();
        for (std::size_t i = 0; i < pv->size(); ++i) {
          double d = 0.0;
          if (CheckNumber(c, (*pv)[i], "/slices/psi_deg/" + std::to_string(i), Closed(-180.0, 180.0), &d)) {
            r->slice_psi_deg.push_back(d);
          }
        }
      }
    }
    o.RejectUnknown();
  }
  if (const json* ov = GetObject(top, "output")) {
    Object o(*ov, "/output", &c);
    if (const json* iv = o.Get("isosurface")) {
      if (iv->is_boolean()) {
        r->isosurface = iv->get<bool>();
      } else {
        c.Add("/output/isosurface", "must be true or false", *iv);
      }
    }
    ReadInteger(o, "isosurface_stride", 1, 16, &r->isosurface_stride);
    std::string values = r->values_base64 ? "base64_float32" : "none";
    if (ReadChoice(o, "values", {"none", "base64_float32"}, &values)) r->values_base64 = values == "base64_float32";
    o.RejectUnknown();
  }
}

void ReadSimulate(Object& top, const GameRequest& game, bool game_ok, SimulateRequest* r) {
  Checker& c = top.checker();
  InitComputation(game, &r->value_function);
  bool start_ok = false;
  if (const json* sv = GetObject(top, "start", true)) {
    Object o(*sv, "/start", &c);
    const NumberRule position = Closed(-kMaxCoordinateFt, kMaxCoordinateFt);
    start_ok = ReadNumber(o, "x_ft", position, &r->start.x_ft, true);
    start_ok = ReadNumber(o, "y_ft", position, &r->start.y_ft, true) && start_ok;
    start_ok = ReadNumber(o, "psi_rad", Closed(-1000.0, 1000.0), &r->start.psi_rad, true) && start_ok;
    o.RejectUnknown();
  }
  if (const json* sv = GetObject(top, "strategies")) {
    Object o(*sv, "/strategies", &c);
    std::vector<std::string> names;
    for (capture::Strategy s : capture::kAllStrategies) names.push_back(capture::StrategyToString(s));
    std::string name = capture::StrategyToString(r->pursuer);
    if (ReadChoice(o, "pursuer", names, &name)) capture::StringToStrategy(name, &r->pursuer);
    name = capture::StrategyToString(r->evader);
    if (ReadChoice(o, "evader", names, &name)) capture::StringToStrategy(name, &r->evader);
    o.RejectUnknown();
  }
  bool region_ok = true;
  if (const json* cv = GetObject(top, "capture_region")) {
    const std::size_t before = c.total();
    Object o(*cv, "/capture_region", &c);
    ReadComputation(o, game, &r->value_function);
    o.RejectUnknown();
    region_ok = c.total() == before;
  } else if (top.Has("capture_region")) {
    region_ok = false;
  } else if (r->UsesValueFunction() && game.target.shape == capture::TargetShape::kCircle) {
    c.Add("/capture_region", "is required with an optimal strategy and a circle target (it has no default grid)");
    region_ok = false;
  }
  const bool horizon_ok = ReadNumber(top, "horizon_s", OpenClosed(0.0, kMaxHorizonS), &r->horizon_s);
  const bool step_ok = ReadNumber(top, "step_s", Closed(1e-4, 1.0), &r->step_s);
  const bool spacing_ok = ReadNumber(top, "sample_spacing_s", Positive(), &r->sample_spacing_s);
  if (horizon_ok && step_ok && r->horizon_s / r->step_s > static_cast<double>(kMaxSimulationSteps)) {
    c.Add("/step_s", "must be >= horizon_s / " + std::to_string(kMaxSimulationSteps) + " = " +
                         Num(r->horizon_s / static_cast<double>(kMaxSimulationSteps)) + " s",
          r->step_s);
  }
  if (horizon_ok && step_ok && spacing_ok) {
    if (r->sample_spacing_s < r->step_s || r->sample_spacing_s > r->horizon_s) {
      c.Add("/sample_spacing_s", "must lie within [step_s, horizon_s] = [" + Num(r->step_s) + ", " + Num(r->horizon_s) + "] s",
            r->sample_spacing_s);
    } else if (r->horizon_s / r->sample_spacing_s > static_cast<double>(kMaxSimulationSamples)) {
      c.Add("/sample_spacing_s", "must be >= horizon_s / " + std::to_string(kMaxSimulationSamples) + " (at most " +
                                     std::to_string(kMaxSimulationSamples) + " samples)",
            r->sample_spacing_s);
    }
  }
  // The optimal strategies read the value function's gradient: it exists only on its grid.
  if (game_ok && region_ok && r->UsesValueFunction()) CheckStartSpeeds(c, game, r->value_function, "/capture_region/grid");
  if (start_ok && region_ok && r->UsesValueFunction()) {
    const capture::CaptureGridSpec& g = r->value_function.grid;
    const bool inside = r->start.x_ft >= g.x_min_ft && r->start.x_ft <= g.x_max_ft && r->start.y_ft >= g.y_min_ft &&
                        r->start.y_ft <= g.y_max_ft;
    const double psi = std::remainder(r->start.psi_rad, 2.0 * kPi);
    const bool psi_inside = g.psi_periodic || (psi >= g.psi_min_rad && psi <= g.psi_max_rad);
    if (!inside || !psi_inside) {
      c.Add("/start", "must lie inside the value function's grid (capture_region.grid: x_ft [" + Num(g.x_min_ft) + ", " +
                          Num(g.x_max_ft) + "], y_ft [" + Num(g.y_min_ft) + ", " + Num(g.y_max_ft) +
                          "]) when a strategy is optimal",
            json{{"x_ft", r->start.x_ft}, {"y_ft", r->start.y_ft}, {"psi_rad", r->start.psi_rad}});
    }
  }
}

json CanonicalCaptureComputation(const CaptureComputationRequest& c) {
  const capture::CaptureGridSpec& g = c.grid;
  json grid = {{"x_ft", {{"min", g.x_min_ft}, {"max", g.x_max_ft}, {"nodes", g.x_nodes}}},
               {"y_ft", {{"min", g.y_min_ft}, {"max", g.y_max_ft}, {"nodes", g.y_nodes}}},
               {"psi_nodes", g.psi_nodes}};
  if (!g.psi_periodic) grid["psi_deg"] = {{"min", c.psi_min_deg}, {"max", c.psi_max_deg}};
  if (c.variable_velocity) {
    for (const auto& [key, axis] : {std::pair<const char*, const SpeedAxisRequest&>{"pursuer_speed_ft_s", c.pursuer_speed},
                                    std::pair<const char*, const SpeedAxisRequest&>{"evader_speed_ft_s", c.evader_speed}}) {
      grid[key] = {{"min", axis.min_ft_s}, {"max", axis.max_ft_s}, {"nodes", axis.nodes}};
    }
  }
  const CaptureSchemeRequest& s = c.scheme;
  return {{"grid", grid},
          {"scheme",
           {{"spatial", levelset::SpatialSchemeToString(s.spatial)},
            {"time", levelset::TimeSchemeToString(s.time)},
            {"cfl", s.cfl},
            {"dissipation", levelset::DissipationToString(s.dissipation)},
            {"angle_scale_ft_per_rad", s.angle_scale_ft_per_rad}}},
          {"horizon_s", c.horizon_s},
          {"convergence",
           {{"criterion", levelset::ConvergenceCriterionToString(c.convergence)}, {"window_s", c.convergence_window_s}}}};
}

json CanonicalCaptureRegion(const CaptureRegionRequest& r) {
  json out = CanonicalCaptureComputation(r.computation);
  if (!r.probe.empty()) {
    json probe = json::array();
    for (const auto& x : r.probe) probe.push_back({x[0], x[1], x[2]});
    out["probe"] = probe;
  }
  out["slices"] = {{"psi_deg", r.slice_psi_deg}};
  out["output"] = {{"isosurface", r.isosurface},
                   {"isosurface_stride", r.isosurface_stride},
                   {"values", r.values_base64 ? "base64_float32" : "none"}};
  return out;
}

json CanonicalSimulate(const SimulateRequest& r) {
  json out = {{"start", {{"x_ft", r.start.x_ft}, {"y_ft", r.start.y_ft}, {"psi_rad", r.start.psi_rad}}},
              {"strategies",
               {{"pursuer", capture::StrategyToString(r.pursuer)}, {"evader", capture::StrategyToString(r.evader)}}},
              {"horizon_s", r.horizon_s},
              {"step_s", r.step_s},
              {"sample_spacing_s", r.sample_spacing_s}};
  // The value function matters only to an optimal strategy: without one it is not part of
  // the request's identity (it is validated, then dropped).
  if (r.UsesValueFunction()) out["capture_region"] = CanonicalCaptureComputation(r.value_function);
  return out;
}

}  // namespace pkbarrier::api
