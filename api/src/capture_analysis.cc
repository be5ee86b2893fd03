// capture_region and simulate: request → core/capture → result document.
#include "capture_analysis.h"

#include <cmath>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/engagement.h"
#include "pkbarrier/capture/isosurface.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/status.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;
// Output rounding (documented in api/README.md): values and positions to a thousandth of a
// foot, angles to a microradian — far below any grid's resolution, and it keeps the
// documents compact (nlohmann writes the shortest round-trip form of each double).
// Quanta as their inverses: round(v·k)/k is the double nearest the decimal, which prints short.
constexpr double kFtQuantum = 1e3;
constexpr double kRadQuantum = 1e6;

double Round(double v, double inverse_quantum) { return std::round(v * inverse_quantum) / inverse_quantum; }

json RoundedArray(const std::vector<double>& v, double inverse_quantum) {
  json out = json::array();
  for (double d : v) out.push_back(Round(d, inverse_quantum));
  return out;
}

// rows × columns as an array of rows.
json Rows(const capture::Slice2d& s) {
  json rows = json::array();
  const std::size_t n = s.columns.size();
  for (std::size_t r = 0; r < s.rows.size(); ++r) {
    json row = json::array();
    for (std::size_t c = 0; c < n; ++c) row.push_back(Round(s.value[r * n + c], kFtQuantum));
    rows.push_back(std::move(row));
  }
  return rows;
}

json AxisJson(const levelset::Grid& g, int d, double inverse_quantum) {
  const levelset::GridAxis& a = g.axis(d);
  return {{"min", Round(a.min, inverse_quantum)},
          {"max", Round(a.boundary == levelset::BoundaryKind::kPeriodic ? a.max : a.min + (a.nodes - 1) * g.spacing(d), inverse_quantum)},
          {"nodes", a.nodes},
          {"spacing", g.spacing(d)},
          {"periodic", a.boundary == levelset::BoundaryKind::kPeriodic}};
}

// ψ cells per δ below which the thin boresight target leaks on the grid (issue 4's guidance).
constexpr double kMinBoresightCells = 2.0;

std::string CaptureMessage(const capture::CaptureRegion& region, const capture::PAxisCapture& axis) {
  const levelset::LevelSetSummary& s = region.summary;
  std::ostringstream os;
  os.precision(6);
  if (s.status != Status::kOk) return s.message;
  if (s.converged) {
    os << "converged at t = " << s.converged_at << " s";
  } else {
    os << "not converged: the region is the capture set within the horizon of " << s.t_reached << " s";
  }
  if (region.target.shape == capture::TargetShape::kPkBoresight &&
      region.target.boresight_tolerance_rad < kMinBoresightCells * region.grid.spacing(2)) {
    os << "; note: boresight_tolerance_deg is below two psi cells (" << 2.0 * region.grid.spacing(2) / kDegree
       << " deg): the thin boresight target is under-resolved and the set may leak";
  }
  if (axis.found && (axis.rear_at_grid_edge || axis.front_at_grid_edge)) {
    os << "; note: the p-axis interval reaches the grid's x edge: enlarge grid.x_ft";
  }
  return os.str();
}

json CaptureGridJson(const capture::CaptureRegion& region) {
  return {{"x_ft", AxisJson(region.grid, 0, kFtQuantum)},
          {"y_ft", AxisJson(region.grid, 1, kFtQuantum)},
          {"psi_rad", AxisJson(region.grid, 2, kRadQuantum)},
          {"p_offset_ft", region.target.POffsetFt()},
          {"layout", "value[(i_x * y_nodes + i_y) * psi_nodes + i_psi]"}};
}

// The value function of a computation: the CV region, or the VV 5-D one with its 3-D slice
// at the start speeds (game.*.speed_ft_s). `region` is what the 3-D outputs read.
struct ValueFunction {
  std::shared_ptr<const capture::VvCaptureRegion> vv;  // variable_velocity only
  std::shared_ptr<const capture::CaptureRegion> region;
  const levelset::LevelSetSummary& summary() const { return vv ? vv->summary : region->summary; }
};

ValueFunction ObtainValueFunction(const GameRequest& game, const CaptureComputationRequest& c, const RunContext& run,
                                  const AnalysisIntermediates& given, AnalysisIntermediates* produced) {
  ValueFunction f;
  if (c.variable_velocity) {
    f.vv = given.vv_capture_region;
    if (!f.vv) {
      f.vv = std::make_shared<const capture::VvCaptureRegion>(capture::ComputeVvCaptureRegion(
          ResolveVvGame(game), ResolveCaptureTarget(game, c.scheme), ResolveVvCaptureGrid(c), ResolveLevelSetOptions(c), run));
    }
    if (produced) produced->vv_capture_region = f.vv;
    if (f.vv->summary.status == Status::kOk) {
      f.region = std::make_shared<const capture::CaptureRegion>(f.vv->SliceAtSpeeds(game.pursuer.speed_ft_s, game.evader.speed_ft_s));
    }
    return f;
  }
  f.region = given.capture_region;
  if (!f.region) {
    f.region = std::make_shared<const capture::CaptureRegion>(capture::ComputeCaptureRegion(
        ResolveLevelSetGame(game), ResolveCaptureTarget(game, c.scheme), c.grid, ResolveLevelSetOptions(c), run));
  }
  if (produced) produced->capture_region = f.region;
  return f;
}

}  // namespace

std::string Base64(const unsigned char* data, std::size_t size) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const unsigned b0 = data[i], b1 = i + 1 < size ? data[i + 1] : 0u, b2 = i + 2 < size ? data[i + 2] : 0u;
    out.push_back(kAlphabet[b0 >> 2]);
    out.push_back(kAlphabet[((b0 & 3u) << 4) | (b1 >> 4)]);
    out.push_back(i + 1 < size ? kAlphabet[((b1 & 15u) << 2) | (b2 >> 6)] : '=');
    out.push_back(i + 2 < size ? kAlphabet[b2 & 63u] : '=');
  }
  return out;
}

json LevelSetGameJson(const GameRequest& g, double altitude_ft) {
  const CvGame cv = ResolveGame(g);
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
  return {{"altitude_ft", altitude_ft},
          {"pursuer", player(p.pursuer_speed, cv.pursuer_u_max, p.pursuer_max_turn)},
          {"evader", player(p.evader_speed, cv.evader_u_max, p.evader_max_turn)},
          {"target", target}};
}

void RunCaptureRegion(const AnalysisRequest& r, const RunContext& run, const AnalysisIntermediates& given,
                      AnalysisIntermediates* produced, json* out) {
  const CaptureRegionRequest& q = r.capture_region;
  const ValueFunction f = ObtainValueFunction(r.game, q.computation, run.Within(0.0, 0.95), given, produced);
  const levelset::LevelSetSummary& s = f.summary();
  (*out)["status"] = StatusToString(s.status);
  (*out)["time"] = {{"horizon_s", q.computation.horizon_s},
                    {"t_reached_s", s.t_reached},
                    {"converged", s.converged},
                    {"steps", s.steps},
                    {"termination", levelset::TerminationToString(s.termination)}};
  if (s.converged) (*out)["time"]["converged_at_s"] = s.converged_at;
  if (f.region) (*out)["grid"] = CaptureGridJson(*f.region);
  if (s.status != Status::kOk) {  // a cancelled or failed solve has no region to read
    (*out)["message"] = s.message;
    return;
  }
  const std::shared_ptr<const capture::CaptureRegion>& region = f.region;
  const capture::PAxisCapture axis = capture::PAxisInterval(*region);
  (*out)["message"] = CaptureMessage(*region, axis);
  if (f.vv) {
    // The 5-D grid's speed axes (grid order V_p, V_e, X, Y, ψ) and the slice's speeds.
    (*out)["grid"]["pursuer_speed_ft_s"] = AxisJson(f.vv->grid, 0, kFtQuantum);
    (*out)["grid"]["evader_speed_ft_s"] = AxisJson(f.vv->grid, 1, kFtQuantum);
    (*out)["grid"]["layout"] =
        "value[(((i_pursuer_speed * evader_speed_nodes + i_evader_speed) * x_nodes + i_x) * y_nodes + i_y) * psi_nodes + i_psi]";
    (*out)["slice_speeds"] = {{"pursuer_ft_s", r.game.pursuer.speed_ft_s},
                              {"evader_ft_s", r.game.evader.speed_ft_s},
                              {"note", "p_axis, slices, isosurface, probe_values and capture_volume_ft2_rad are read on the 3-D "
                                       "slice of the 5-D value function at these start speeds"}};
    (*out)["capture_volume_5d"] = f.vv->CaptureVolume();
  }
  (*out)["capture_volume_ft2_rad"] = region->CaptureVolume();
  if (axis.found) {
    json band = json::array();
    for (const capture::HeadingBandSample& b : axis.heading_band) {
      band.push_back({{"p_ft", Round(b.p_ft, kFtQuantum)},
                      {"heading_min_rad", Round(b.heading_min_rad, kRadQuantum)},
                      {"heading_max_rad", Round(b.heading_max_rad, kRadQuantum)}});
    }
    (*out)["p_axis"] = {{"rear_p_ft", Round(axis.rear_p_ft, kFtQuantum)},
                        {"front_p_ft", Round(axis.front_p_ft, kFtQuantum)},
                        {"rear_at_grid_edge", axis.rear_at_grid_edge},
                        {"front_at_grid_edge", axis.front_at_grid_edge},
                        {"heading_band", band}};
  }
  const capture::Slice2d q0 = capture::QZeroSlice(*region);
  json psi_slices = json::array();
  for (double deg : q.slice_psi_deg) {
    const capture::Slice2d slice = capture::PsiSlice(*region, deg * kDegree);
    psi_slices.push_back({{"psi_rad", deg * kDegree},
                          {"p_ft", RoundedArray(slice.columns, kFtQuantum)},
                          {"q_ft", RoundedArray(slice.rows, kFtQuantum)},
                          {"value", Rows(slice)}});
  }
  const capture::Slice2d projection = capture::Projection(*region);
  (*out)["slices"] = {{"q0", {{"p_ft", RoundedArray(q0.columns, kFtQuantum)}, {"psi_rad", RoundedArray(q0.rows, kRadQuantum)}, {"value", Rows(q0)}}},
                      {"psi", psi_slices},
                      {"projection",
                       {{"p_ft", RoundedArray(projection.columns, kFtQuantum)},
                        {"q_ft", RoundedArray(projection.rows, kFtQuantum)},
                        {"value", Rows(projection)}}}};
  run.Progress(0.97);
  if (q.isosurface) {
    const capture::TriangleMesh mesh = capture::ZeroIsosurface(region->grid, region->values, q.isosurface_stride);
    json vertices = json::array(), triangles = json::array();
    const double offset = region->target.POffsetFt();
    for (const auto& v : mesh.vertices) {
      vertices.push_back({Round(v[0] + offset, kFtQuantum), Round(v[1], kFtQuantum), Round(v[2], kRadQuantum)});
    }
    for (const auto& t : mesh.triangles) triangles.push_back({t[0], t[1], t[2]});
    (*out)["isosurface"] = {{"vertices", vertices},
                            {"triangles", triangles},
                            {"triangle_count", mesh.triangles.size()},
                            {"stride", q.isosurface_stride}};
  }
  if (q.values_base64) {
    const std::vector<double>& values = f.vv ? f.vv->values : region->values;  // the whole grid, in its layout
    std::vector<unsigned char> bytes(values.size() * 4);
    for (std::size_t i = 0; i < values.size(); ++i) {
      const float v = static_cast<float>(values[i]);
      std::uint32_t u = 0;
      std::memcpy(&u, &v, 4);
      for (int b = 0; b < 4; ++b) bytes[i * 4 + static_cast<std::size_t>(b)] = static_cast<unsigned char>(u >> (8 * b));
    }
    (*out)["values"] = {{"encoding", "base64_float32_le"}, {"count", values.size()}, {"data", Base64(bytes.data(), bytes.size())}};
  }
  if (!q.probe.empty()) {
    json probe = json::array();
    for (const auto& x : q.probe) probe.push_back(region->ValueAt(x[0], x[1], x[2]));
    (*out)["probe_values"] = probe;
  }
  run.Progress(1.0);
}

void RunSimulate(const AnalysisRequest& r, const RunContext& run, const AnalysisIntermediates& given,
                 AnalysisIntermediates* produced, json* out) {
  const SimulateRequest& q = r.simulate;
  const bool vv = r.game.IsVariableVelocity();
  ValueFunction f;
  if (q.UsesValueFunction()) {
    f = ObtainValueFunction(r.game, q.value_function, run.Within(0.0, 0.9), given, produced);
    if (f.summary().status != Status::kOk) {
      (*out)["status"] = StatusToString(f.summary().status);
      (*out)["message"] = "the value function for the optimal strategy: " + f.summary().message;
      return;
    }
  }
  capture::EngagementOptions options;
  options.pursuer = q.pursuer;
  options.evader = q.evader;
  options.horizon_s = q.horizon_s;
  options.step_s = q.step_s;
  options.sample_spacing_s = q.sample_spacing_s;
  const capture::CaptureTarget target = ResolveCaptureTarget(r.game, q.value_function.scheme);
  const RunContext engagement_run = run.Within(q.UsesValueFunction() ? 0.9 : 0.0, 1.0);
  const capture::EngagementResult e =
      vv ? capture::SimulateVvEngagement(ResolveVvGame(r.game), target, f.vv.get(), q.start, r.game.pursuer.speed_ft_s,
                                         r.game.evader.speed_ft_s, options, engagement_run)
         : capture::SimulateEngagement(ResolveLevelSetGame(r.game), target, f.region.get(), q.start, options, engagement_run);
  (*out)["status"] = StatusToString(e.status);
  (*out)["message"] = e.message;
  // out_of_domain (a speed left the VV model's validity) still has the engagement up to then.
  if (e.status != Status::kOk && e.status != Status::kOutOfDomain) return;
  if (e.status == Status::kOk) (*out)["outcome"] = e.captured ? "captured" : "escaped";
  if (e.captured) (*out)["capture_time_s"] = e.capture_time_s;
  (*out)["steps"] = e.steps;
  if (f.region) {
    (*out)["value_function"] = {{"start_value", f.region->ValueAt(q.start.x_ft, q.start.y_ft, q.start.psi_rad)},
                                {"converged", f.summary().converged},
                                {"t_reached_s", f.summary().t_reached}};
  }
  json t = json::array(), x = json::array(), y = json::array(), psi = json::array();
  json px = json::array(), py = json::array(), ph = json::array(), ex = json::array(), ey = json::array(), eh = json::array();
  json wp = json::array(), we = json::array(), l = json::array();
  for (const capture::EngagementSample& s : e.samples) {
    t.push_back(s.t_s);
    x.push_back(Round(s.ebody.x_ft, kFtQuantum));
    y.push_back(Round(s.ebody.y_ft, kFtQuantum));
    psi.push_back(Round(s.ebody.psi_rad, kRadQuantum));
    px.push_back(Round(s.pursuer_x_ft, kFtQuantum));
    py.push_back(Round(s.pursuer_y_ft, kFtQuantum));
    ph.push_back(Round(s.pursuer_heading_rad, kRadQuantum));
    ex.push_back(Round(s.evader_x_ft, kFtQuantum));
    ey.push_back(Round(s.evader_y_ft, kFtQuantum));
    eh.push_back(Round(s.evader_heading_rad, kRadQuantum));
    wp.push_back(s.pursuer_turn_rate_rad_s);
    we.push_back(s.evader_turn_rate_rad_s);
    l.push_back(Round(s.target_function_ft, kFtQuantum));
  }
  (*out)["trajectory"] = {{"t_s", t},
                          {"ebody", {{"x_ft", x}, {"y_ft", y}, {"psi_rad", psi}}},
                          {"earth",
                           {{"pursuer", {{"x_ft", px}, {"y_ft", py}, {"heading_rad", ph}}},
                            {"evader", {{"x_ft", ex}, {"y_ft", ey}, {"heading_rad", eh}}}}},
                          {"controls", {{"pursuer_turn_rate_rad_s", wp}, {"evader_turn_rate_rad_s", we}}},
                          {"target_function_ft", l}};
  if (vv) {
    json vp = json::array(), ve = json::array();
    for (const capture::EngagementSample& s : e.samples) {
      vp.push_back(Round(s.pursuer_speed_ft_s, kFtQuantum));
      ve.push_back(Round(s.evader_speed_ft_s, kFtQuantum));
    }
    (*out)["trajectory"]["speeds"] = {{"pursuer_ft_s", vp}, {"evader_ft_s", ve}};
  }
}

}  // namespace pkbarrier::api
