// Reading the level-set kinds (capture_region, simulate): the computation (grid, scheme,
// horizon, convergence) and each kind's own fields. Every rule is stated in the violation
// it produces; api/README.md lists them.
#include <cmath>
#include <string>

#include "option_tables.h"
#include "readers.h"

namespace pkbarrier::api::readers {
namespace {

using nlohmann::json;
using namespace request_reader;
using options::kMaxLengthFt;

constexpr double kPi = 3.14159265358979323846;
// Nodes of a speed axis: as for every axis, the widest scheme's stencil (VvCaptureGridSpec).
constexpr int kMinSpeedNodes = 5;

// The defaults of a computation for the game's model: variable velocity uses the 5-D
// budget of VvCaptureGridSpec, its speed axes over each aircraft's speed domain
// [MinSpeed, MaxSpeed] (unknown, and left 0, when the game could not be resolved).
CaptureComputationRequest InitialComputation(const GameRequest& game, const SpeedDomains* domains) {
  CaptureComputationRequest c = options::DefaultCaptureComputation(game.model);
  if (game.model != VelocityModel::kVariable || !domains) return c;
  c.grid.pursuer_speed_min_ft_s = domains->pursuer_min;
  c.grid.pursuer_speed_max_ft_s = domains->pursuer_max;
  c.grid.evader_speed_min_ft_s = domains->evader_min;
  c.grid.evader_speed_max_ft_s = domains->evader_max;
  return c;
}

// variable velocity: the start speeds (game.*.speed_ft_s) must lie on the speed axes, where
// the value function is known.
void CheckStartSpeeds(Checker& c, const GameRequest& game, const CaptureComputationRequest& comp,
                      const std::string& grid_ptr) {
  if (game.model != VelocityModel::kVariable) return;
  const capture::VvCaptureGridSpec& g = comp.grid;
  const struct {
    const char* player;
    double speed, min, max;
  } rows[] = {{"pursuer", game.pursuer.speed_ft_s, g.pursuer_speed_min_ft_s, g.pursuer_speed_max_ft_s},
              {"evader", game.evader.speed_ft_s, g.evader_speed_min_ft_s, g.evader_speed_max_ft_s}};
  for (const auto& r : rows) {
    if (r.speed >= r.min && r.speed <= r.max) continue;
    c.Add(std::string("/game/") + r.player + "/speed_ft_s",
          "must lie within " + grid_ptr + "/" + r.player + "_speed_ft_s [" + Num(r.min) + ", " + Num(r.max) +
              "] ft/s: with variable_velocity it is the start speed, and the value function is known on "
              "its speed axes only",
          r.speed);
  }
}

// One grid axis {min, max, nodes}.
bool ReadAxis(Object& grid, const std::string& key, bool required, double* min, double* max, int* nodes) {
  const json* v = GetObject(grid, key, required);
  if (!v) return !required && !grid.Has(key);
  Object o(*v, grid.Ptr(key), &grid.checker());
  const NumberRule rule = Closed(-kMaxLengthFt, kMaxLengthFt);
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

// variable velocity: one player's speed axis {min, max, nodes} within its aircraft's speed
// domain [domain_min, domain_max] (ft/s); *min, *max, *nodes hold the default on entry.
bool ReadSpeedAxis(Object& grid, const std::string& key, double domain_min, double domain_max, double* min,
                   double* max, int* nodes) {
  const json* v = GetObject(grid, key);
  if (!v) return !grid.Has(key);
  Object o(*v, grid.Ptr(key), &grid.checker());
  const std::string domain = "[" + Num(domain_min) + ", " + Num(domain_max) + "] ft/s";
  const NumberRule rule{"must be a finite number within the aircraft model's speed domain " + domain +
                            " (MinSpeed: the slowest level turn; MaxSpeed: the Mach limit)",
                        [=](double d) { return d >= domain_min && d <= domain_max; }};
  bool ok = ReadNumber(o, "min", rule, min);
  ok = ReadNumber(o, "max", rule, max) && ok;
  ok = ReadInteger(o, "nodes", kMinSpeedNodes, kMaxGridNodesPerDim, nodes) && ok;
  o.RejectUnknown();
  if (ok && !(*min < *max)) {
    grid.checker().Add(o.Ptr("min"), "min must be < max (" + Num(*max) + " ft/s)", *min);
    ok = false;
  }
  return ok;
}

void ReadGrid(Object& parent, const GameRequest& game, const SpeedDomains* domains,
              CaptureComputationRequest* computation) {
  capture::VvCaptureGridSpec& speeds = computation->grid;
  capture::CaptureGridSpec* g = &speeds.position_heading;
  const bool circle = game.target.shape == capture::TargetShape::kCircle;
  const json* v = GetObject(parent, "grid", circle);  // required (no default) for a circle
  if (!v) return;
  Checker& c = parent.checker();
  Object o(*v, parent.Ptr("grid"), &c);
  const bool vv = game.model == VelocityModel::kVariable;
  if (vv && domains) {
    ReadSpeedAxis(o, "pursuer_speed_ft_s", domains->pursuer_min, domains->pursuer_max, &speeds.pursuer_speed_min_ft_s,
                  &speeds.pursuer_speed_max_ft_s, &speeds.pursuer_speed_nodes);
    ReadSpeedAxis(o, "evader_speed_ft_s", domains->evader_min, domains->evader_max, &speeds.evader_speed_min_ft_s,
                  &speeds.evader_speed_max_ft_s, &speeds.evader_speed_nodes);
  } else if (vv) {
    o.Skip("pursuer_speed_ft_s");  // the aircraft is invalid: reported under /game
    o.Skip("evader_speed_ft_s");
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
      total *= static_cast<long>(speeds.pursuer_speed_nodes) * speeds.evader_speed_nodes;
      product += " * pursuer_speed_ft_s.nodes * evader_speed_ft_s.nodes";
    }
    if (total > kMaxGridNodes) {
      c.Add(o.pointer(), "must have at most " + std::to_string(kMaxGridNodes) + " nodes in all (" + product + " = " +
                             std::to_string(total) + ")");
    }
  }
}

// An option object of the computation (scheme, convergence) read with its table.
void ReadTableObject(Object& parent, const std::string& key, const options::OptionTable<CaptureComputationRequest>& table,
                     CaptureComputationRequest* c) {
  const json* v = GetObject(parent, key);
  if (!v) return;
  Object o(*v, parent.Ptr(key), &parent.checker());
  options::ReadOptions(o, table, c);
  o.RejectUnknown();
}

void ReadComputation(Object& parent, const GameRequest& game, const SpeedDomains* domains,
                     CaptureComputationRequest* c) {
  ReadGrid(parent, game, domains, c);
  ReadTableObject(parent, "scheme", options::SchemeTable(), c);
  const bool horizon_ok = options::ReadOptions(parent, options::ComputationTable(), c);
  ReadTableObject(parent, "convergence", options::ConvergenceTable(), c);
  const levelset::LevelSetOptions& s = c->solver;
  if (horizon_ok && s.convergence != levelset::ConvergenceCriterion::kNone && s.convergence_window > s.horizon) {
    parent.checker().Add(parent.Ptr("convergence") + "/window_s", "must be <= horizon_s (" + Num(s.horizon) + " s)",
                         s.convergence_window);
  }
}

void ReadProbe(Checker& c, const json& pv, std::vector<std::array<double, 3>>* probe) {
  if (!pv.is_array() || pv.size() > static_cast<std::size_t>(kMaxProbePoints)) {
    c.Add("/probe", "must be an array of at most " + std::to_string(kMaxProbePoints) + " states [x_ft, y_ft, psi_rad]",
          pv.is_array() ? json(nullptr) : pv);
    return;
  }
  for (std::size_t i = 0; i < pv.size(); ++i) {
    const json& e = pv[i];
    bool ok = e.is_array() && e.size() == 3;
    std::array<double, 3> x{};
    for (std::size_t k = 0; ok && k < 3; ++k) {
      ok = e[k].is_number() && std::isfinite(e[k].get<double>()) &&
           std::abs(e[k].get<double>()) <= (k < 2 ? kMaxLengthFt : 1000.0);
      if (ok) x[k] = ReadDouble(e[k]);
    }
    if (!ok) {
      c.Add("/probe/" + std::to_string(i), "must be [x_ft, y_ft, psi_rad]: finite, |x_ft|, |y_ft| <= 1e6, |psi_rad| <= 1000", e);
    } else {
      probe->push_back(x);
    }
  }
}

}  // namespace

void ReadCaptureRegion(Object& top, const GameRequest& game, const SpeedDomains* domains, bool game_ok,
                       CaptureRegionRequest* r) {
  Checker& c = top.checker();
  r->computation = InitialComputation(game, domains);
  const std::size_t before = c.total();
  ReadComputation(top, game, domains, &r->computation);
  if (game_ok && c.total() == before) CheckStartSpeeds(c, game, r->computation, "/grid");
  if (const json* pv = top.Get("probe")) ReadProbe(c, *pv, &r->probe);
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
    options::ReadOptions(o, options::OutputTable(), r);
    o.RejectUnknown();
  }
}

void ReadSimulate(Object& top, const GameRequest& game, const SpeedDomains* domains, bool game_ok,
                  SimulateRequest* r) {
  Checker& c = top.checker();
  r->value_function = InitialComputation(game, domains);
  bool start_ok = false;
  if (const json* sv = GetObject(top, "start", true)) {
    Object o(*sv, "/start", &c);
    start_ok = options::ReadOptions(o, options::StartTable(), &r->start);
    o.RejectUnknown();
  }
  if (const json* sv = GetObject(top, "strategies")) {
    Object o(*sv, "/strategies", &c);
    options::ReadOptions(o, options::StrategiesTable(), &r->engagement);
    o.RejectUnknown();
  }
  bool region_ok = true;
  if (const json* cv = GetObject(top, "capture_region")) {
    const std::size_t before = c.total();
    Object o(*cv, "/capture_region", &c);
    ReadComputation(o, game, domains, &r->value_function);
    o.RejectUnknown();
    region_ok = c.total() == before;
  } else if (top.Has("capture_region")) {
    region_ok = false;
  } else if (r->UsesValueFunction() && game.target.shape == capture::TargetShape::kCircle) {
    c.Add("/capture_region", "is required with an optimal strategy and a circle target (it has no default grid)");
    region_ok = false;
  }
  capture::EngagementOptions& e = r->engagement;
  bool horizon_ok = true, step_ok = true, spacing_ok = true;
  for (const auto& row : options::EngagementTable()) {
    const bool row_ok = options::ReadOption(top, row, &e);
    (row.name == "horizon_s" ? horizon_ok : row.name == "step_s" ? step_ok : spacing_ok) = row_ok;
  }
  if (horizon_ok && step_ok && e.horizon_s / e.step_s > static_cast<double>(kMaxSimulationSteps)) {
    c.Add("/step_s", "must be >= horizon_s / " + std::to_string(kMaxSimulationSteps) + " = " +
                         Num(e.horizon_s / static_cast<double>(kMaxSimulationSteps)) + " s",
          e.step_s);
  }
  if (horizon_ok && step_ok && spacing_ok) {
    if (e.sample_spacing_s < e.step_s || e.sample_spacing_s > e.horizon_s) {
      c.Add("/sample_spacing_s", "must lie within [step_s, horizon_s] = [" + Num(e.step_s) + ", " + Num(e.horizon_s) + "] s",
            e.sample_spacing_s);
    } else if (e.horizon_s / e.sample_spacing_s > static_cast<double>(kMaxSimulationSamples)) {
      c.Add("/sample_spacing_s", "must be >= horizon_s / " + std::to_string(kMaxSimulationSamples) + " (at most " +
                                     std::to_string(kMaxSimulationSamples) + " samples)",
            e.sample_spacing_s);
    }
  }
  // The optimal strategies read the value function's gradient: it exists only on its grid.
  if (game_ok && region_ok && r->UsesValueFunction()) CheckStartSpeeds(c, game, r->value_function, "/capture_region/grid");
  if (start_ok && region_ok && r->UsesValueFunction()) {
    const capture::CaptureGridSpec& g = r->value_function.grid.position_heading;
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

}  // namespace pkbarrier::api::readers
