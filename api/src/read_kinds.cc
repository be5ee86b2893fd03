// Reading the kinds endpoints, trajectories, dispersal and partition (integration, ν lists,
// loci, end points, stop conditions, search, band). Every rule is stated in the violation
// it produces; the level-set kinds are read in capture_request.cc.
#include <algorithm>
#include <cmath>

#include "option_tables.h"
#include "readers.h"
#include "value_list.h"

namespace pkbarrier::api::readers {
namespace {

using nlohmann::json;
using namespace request_reader;

constexpr double kMaxSamplesPerTrajectory = 100000.0;
// ~250 bytes per sample compact, ~600 pretty: this caps a result at ~150 MB.
constexpr double kMaxTotalSamples = 250000;
constexpr int kMaxBandNuValues = 2000;  // also band ν values × end-speed pairs (variable_velocity)

// The speed domain rule of an end speed (as game.pursuer/evader.speed_ft_s).
NumberRule EndSpeedRule(const GameRequest& game, const SpeedDomains* domains, Player player) {
  if (!domains) return Positive();
  const double lo = player == Player::kPursuer ? domains->pursuer_min : domains->evader_min;
  const double hi = player == Player::kPursuer ? domains->pursuer_max : domains->evader_max;
  return {"must lie in the aircraft model's speed domain at " + Num(game.altitude_ft) + " ft: " + Num(lo) +
              " < end speed <= " + Num(hi) + " ft/s (as game.pursuer/evader.speed_ft_s, the end speed V(t_f))",
          [lo, hi](double s) { return s > lo && s <= hi; }};
}

// The end speeds of a variable-velocity band: each must be a valid end speed of its player.
void ReadEndSpeeds(Object& band, const GameRequest& game, const SpeedDomains* domains, std::vector<VvEndSpeeds>* out) {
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
  const NumberRule pursuer_rule = EndSpeedRule(game, domains, Player::kPursuer);
  const NumberRule evader_rule = EndSpeedRule(game, domains, Player::kEvader);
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

}  // namespace

void ReadIntegration(Object& top, AnalysisKind kind, bool kind_known, BackwardOptions* in) {
  // Endpoints integrate nothing: "integration" is then an unknown field.
  if (kind_known && (kind == AnalysisKind::kEndpoints || IsLevelSetKind(kind))) return;
  const json* iv = GetObject(top, "integration");
  if (!iv) return;
  Object o(*iv, "/integration", &top.checker());
  const bool uses_horizon = !kind_known || kind == AnalysisKind::kEndpoints || kind == AnalysisKind::kTrajectories;
  options::ReadOptions(o, options::IntegrationTable(uses_horizon), in);
  o.RejectUnknown(kind_known && !uses_horizon
                      ? std::string("kind ") + AnalysisKindToString(kind) + " sets its horizons in search.horizon_s" +
                            (kind == AnalysisKind::kPartition ? " and band.horizon_s" : "")
                      : "",
                  {"horizon_s"});
}

void CheckSampleSpacing(Checker& c, const json& top, double spacing, double horizon_s, const std::string& horizon_name) {
  if (spacing <= 0.0) return;
  const json* given = nullptr;
  if (top.contains("integration") && top["integration"].is_object() && top["integration"].contains("sample_spacing_s")) {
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

std::set<std::string> KindKeys() {
  std::set<std::string> keys = {"nu", "loci", "forward_check_s", "end_points", "stop", "search", "band"};
  for (const char* key : kCaptureRegionKeys) keys.insert(key);
  for (const char* key : kSimulateKeys) keys.insert(key);
  return keys;
}

void ReadEndpoints(Object& top, const GameRequest& game, bool game_ok, EndpointsRequest* r) {
  Checker& c = top.checker();
  r->nu = DefaultNuRange();
  bool nu_ok = true;
  if (const json* v = top.Get("nu")) nu_ok = ReadValueList(c, *v, "/nu", {kMaxNuValues, NuRule()}, &r->nu);
  options::ReadOptions(top, options::EndpointsTable(), &r->options);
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
  const PkContourModel& m = game.target.contour_model;
  if (by_pk) {
    ok = ReadValueList(c, *o.Get("pk"), "/loci/pk", {kMaxLociContours, Open(0.0, 1.0)}, &r->loci);
  } else {
    const double hi = std::min(m.zero_contour_semi_minor_ft, m.offset_ft);
    NumberRule rule = game_ok ? NumberRule{"must be a finite number within (0, " + Num(hi) +
                                               ") (below zero_contour_semi_minor_ft and offset_ft)",
                                           [hi](double v) { return v > 0.0 && v < hi; }}
                              : Positive();
    ok = ReadValueList(c, *o.Get("contour_semi_minor_ft"), "/loci/contour_semi_minor_ft", {kMaxLociContours, rule},
                       &r->loci);
  }
  o.RejectUnknown();
  if (ok && by_pk && game_ok) {
    // P_K → a must also stay below offset_ft.
    for (double pk : r->loci.Values()) {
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

namespace {

// One {"nu", "half_plane", "branch"} of trajectories' end_points.
EndPointSelector ReadSelector(Object& o) {
  EndPointSelector s;
  Checker& c = o.checker();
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
  return s;
}

}  // namespace

void ReadTrajectories(Object& top, const json& doc, const BackwardOptions& in, TrajectoriesRequest* r) {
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
        r->end_points.push_back(ReadSelector(o));
      }
    }
  } else if (has_nu) {
    count_ok = ReadValueList(c, *top.Get("nu"), "/nu", {kMaxTrajectoryNuValues, NuRule()}, &r->nu);
  }
  if (const json* sv = GetObject(top, "stop")) {
    Object o(*sv, "/stop", &c);
    options::ReadOptions(o, options::StopTable(), r);
    if (const json* bv = GetObject(o, "box")) {
      Object b(*bv, "/stop/box", &c);
      PqBox box;
      const bool ok = options::ReadOptions(b, options::BoxTable(), &box);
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

void ReadSearch(Object& top, VelocityModel model, DispersalOptions* s) {
  *s = options::SearchDefaults(model);
  const json* sv = GetObject(top, "search");
  if (!sv) return;
  Checker& c = top.checker();
  Object o(*sv, "/search", &c);
  const bool vv = model == VelocityModel::kVariable;
  bool nu_ok = true;
  for (const auto& row : options::SearchTable(model)) {
    const bool row_ok = options::ReadOption(o, row, s);
    if (row.name != "nu_min" && row.name != "nu_max") continue;
    nu_ok = row_ok && nu_ok;
    if (row.name != "nu_max" || !nu_ok) continue;
    if (!(s->nu_min < s->nu_max)) c.Add("/search/nu_min", "min must be < max (nu_min < nu_max)", s->nu_min);
    // The singular-arc method of the VV model (used when V̇ ≡ 0) searches ν < −0.001.
    if (vv && !(s->nu_min < kVvSingularArcNuMax)) {
      c.Add("/search/nu_min",
            "must be < " + Num(kVvSingularArcNuMax) +
                " with variable_velocity (the singular-arc method, used when V̇ ≡ 0, searches [nu_min, "
                "min(nu_max, " + Num(kVvSingularArcNuMax) + ")])",
            s->nu_min);
    }
  }
  o.RejectUnknown();
}

void ReadBand(Object& top, const GameRequest& game, const SpeedDomains* domains, BandRequest* b) {
  const bool vv = game.model == VelocityModel::kVariable;
  b->nu = DefaultNuRange();
  if (const json* bv = GetObject(top, "band")) {
    Checker& c = top.checker();
    Object o(*bv, "/band", &c);
    bool nu_ok = true;
    if (const json* v = o.Get("nu")) nu_ok = ReadValueList(c, *v, "/band/nu", {kMaxBandNuValues, NuRule()}, &b->nu);
    if (vv) ReadEndSpeeds(o, game, domains, &b->end_speeds);
    options::ReadOptions(o, options::BandTable(game.model), b);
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

}  // namespace pkbarrier::api::readers
