// The level-set kinds capture_region and simulate (kinds.h): the documents of a value
// function and of an engagement, for every game model.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <sstream>

#include "figures.h"
#include "kinds.h"
#include "pkbarrier/api/digest.h"
#include "pkbarrier/api/errors.h"
#include "pkbarrier/capture/isosurface.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;
// ψ cells per δ below which the thin boresight target leaks on the grid (issue 4's guidance).
constexpr double kMinBoresightCells = 2.0;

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

std::string CaptureMessage(const capture::CaptureRegion& region, const capture::PAxisCapture& axis,
                           const std::vector<std::string>& edges) {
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
  if (!edges.empty()) {
    os << "; note: the capture set reaches the grid's edge (";
    for (std::size_t i = 0; i < edges.size(); ++i) os << (i ? ", " : "") << edges[i];
    os << "): its extent there is the grid's, widen that axis to see more";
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

json PAxisJson(const capture::PAxisCapture& axis) {
  json band = json::array();
  for (const capture::HeadingBandSample& b : axis.heading_band) {
    band.push_back({{"p_ft", Round(b.p_ft, kFtQuantum)},
                    {"heading_min_rad", Round(b.heading_min_rad, kRadQuantum)},
                    {"heading_max_rad", Round(b.heading_max_rad, kRadQuantum)}});
  }
  return {{"rear_p_ft", Round(axis.rear_p_ft, kFtQuantum)},
          {"front_p_ft", Round(axis.front_p_ft, kFtQuantum)},
          {"rear_at_grid_edge", axis.rear_at_grid_edge},
          {"front_at_grid_edge", axis.front_at_grid_edge},
          {"heading_band", band}};
}

json SlicesJson(const capture::CaptureRegion& region, const std::vector<double>& psi_deg,
               const capture::Slice2d& projection) {
  const capture::Slice2d q0 = capture::QZeroSlice(region);
  json psi_slices = json::array();
  for (double deg : psi_deg) {
    const capture::Slice2d slice = capture::PsiSlice(region, deg * kDegree);
    psi_slices.push_back({{"psi_rad", deg * kDegree},
                          {"p_ft", RoundedArray(slice.columns, kFtQuantum)},
                          {"q_ft", RoundedArray(slice.rows, kFtQuantum)},
                          {"value", Rows(slice)}});
  }
  return {{"q0", {{"p_ft", RoundedArray(q0.columns, kFtQuantum)}, {"psi_rad", RoundedArray(q0.rows, kRadQuantum)}, {"value", Rows(q0)}}},
          {"psi", psi_slices},
          {"projection",
           {{"p_ft", RoundedArray(projection.columns, kFtQuantum)},
            {"q_ft", RoundedArray(projection.rows, kFtQuantum)},
            {"value", Rows(projection)}}}};
}

json IsosurfaceJson(const capture::CaptureRegion& region, const capture::TriangleMesh& mesh, int stride) {
  json vertices = json::array(), triangles = json::array();
  const double offset = region.target.POffsetFt();
  for (const auto& v : mesh.vertices) {
    vertices.push_back({Round(v[0] + offset, kFtQuantum), Round(v[1], kFtQuantum), Round(v[2], kRadQuantum)});
  }
  for (const auto& t : mesh.triangles) triangles.push_back({t[0], t[1], t[2]});
  return {{"vertices", vertices}, {"triangles", triangles}, {"triangle_count", mesh.triangles.size()}, {"stride", stride}};
}

// The capture region's figures (api/README.md "Summary"), read as the document writes them:
// the p-axis interval and its band (rounded as p_axis), the p–q projection's area (the nodes
// of slices.projection whose written value is ≤ 0, each ΔX·ΔY) and the capture volume.
void SetCaptureFigures(const capture::CaptureRegion& region, const capture::PAxisCapture& axis,
                       const capture::Slice2d& projection, json* summary) {
  json& s = *summary;
  std::vector<BandWidth> band;
  if (axis.found) {
    s["rear_p_ft"] = Round(axis.rear_p_ft, kFtQuantum);
    s["front_p_ft"] = Round(axis.front_p_ft, kFtQuantum);
    for (const capture::HeadingBandSample& b : axis.heading_band) {
      const double width = Round(b.heading_max_rad, kRadQuantum) - Round(b.heading_min_rad, kRadQuantum);
      band.push_back({Round(b.p_ft, kFtQuantum), Round(width, kRadQuantum)});
    }
  }
  SetHeadingBand(band, summary);
  std::size_t captured = 0;
  for (double v : projection.value) captured += Round(v, kFtQuantum) <= 0.0 ? 1 : 0;
  s["pq_area_ft2"] = static_cast<double>(captured) * region.grid.spacing(0) * region.grid.spacing(1);
  s["capture_volume_ft2_rad"] = region.CaptureVolume();
}

// The whole grid's values as little-endian float32, base64.
json ValuesJson(const std::vector<double>& values) {
  std::vector<unsigned char> bytes(values.size() * 4);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const float v = static_cast<float>(values[i]);
    std::uint32_t u = 0;
    std::memcpy(&u, &v, 4);
    for (int b = 0; b < 4; ++b) bytes[i * 4 + static_cast<std::size_t>(b)] = static_cast<unsigned char>(u >> (8 * b));
  }
  return {{"encoding", "base64_float32_le"}, {"count", values.size()}, {"data", Base64(bytes.data(), bytes.size())}};
}

// The engagement's samples as columns.
json EngagementJson(const capture::EngagementResult& e) {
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
  return {{"t_s", t},
          {"ebody", {{"x_ft", x}, {"y_ft", y}, {"psi_rad", psi}}},
          {"earth",
           {{"pursuer", {{"x_ft", px}, {"y_ft", py}, {"heading_rad", ph}}},
            {"evader", {{"x_ft", ex}, {"y_ft", ey}, {"heading_rad", eh}}}}},
          {"controls", {{"pursuer_turn_rate_rad_s", wp}, {"evader_turn_rate_rad_s", we}}},
          {"target_function_ft", l}};
}

// The compact JSON of one isosurface triangle and its share of the vertices.
constexpr double kTriangleJsonBytes = 45.0;

// `c` with its solver's step limit lowered to the budget's (the request's own when smaller).
CaptureComputationRequest Limited(const CaptureComputationRequest& c, const RunLimits& limits) {
  CaptureComputationRequest out = c;
  if (limits.max_level_set_steps < static_cast<double>(c.solver.max_steps)) {
    out.solver.max_steps = std::max(1L, static_cast<long>(limits.max_level_set_steps));
  }
  return out;
}

// The over-budget of a solve that stopped at the budget's step limit (not the request's).
std::optional<OverBudget> StoppedByBudget(const levelset::LevelSetSummary& s, const CaptureComputationRequest& own,
                                          const CaptureComputationRequest& limited, const RunLimits& limits) {
  if (limited.solver.max_steps >= own.solver.max_steps || s.termination != levelset::Termination::kCflFailure ||
      s.steps < limited.solver.max_steps) {
    return std::nullopt;
  }
  return limits.Exceeded(Resource::kWork, static_cast<double>(s.steps) * limits.level_set_step_s,
                         std::to_string(s.steps) + " level-set time steps, the budget's " +
                             std::to_string(limited.solver.max_steps) + ", at tau = " + std::to_string(s.t_reached) +
                             " s of " + std::to_string(own.solver.horizon) + " s");
}

}  // namespace

double Round(double v, double inverse_quantum) { return std::round(v * inverse_quantum) / inverse_quantum; }

std::vector<std::string> GridEdgeNames(const std::vector<capture::GridEdgeReach>& edges,
                                       const std::vector<std::string>& axis_names) {
  std::vector<std::string> names;
  for (const capture::GridEdgeReach& e : edges) {
    if (e.axis < 0 || static_cast<std::size_t>(e.axis) >= axis_names.size()) {
      throw InternalError("a grid face on axis " + std::to_string(e.axis) + " of a grid with " +
                          std::to_string(axis_names.size()) + " named axes");
    }
    names.push_back(axis_names[static_cast<std::size_t>(e.axis)] + (e.upper ? "_max" : "_min"));
  }
  return names;
}

json AxisJson(const levelset::Grid& g, int d, double inverse_quantum) {
  const levelset::GridAxis& a = g.axis(d);
  return {{"min", Round(a.min, inverse_quantum)},
          {"max", Round(a.boundary == levelset::BoundaryKind::kPeriodic ? a.max : a.min + (a.nodes - 1) * g.spacing(d), inverse_quantum)},
          {"nodes", a.nodes},
          {"spacing", g.spacing(d)},
          {"periodic", a.boundary == levelset::BoundaryKind::kPeriodic}};
}

Outcome RunCaptureRegion(const AnalysisRequest& r, const GameModel& model, const RunLimits& limits,
                         const RunContext& run, const AnalysisIntermediates& given, AnalysisIntermediates* produced,
                         json* out) {
  const CaptureRegionRequest& q = r.capture_region;
  const CaptureComputationRequest computation = Limited(q.computation, limits);
  const std::unique_ptr<ValueFunctionView> f = model.ValueFunction(r.game, computation, run.Within(0.0, 0.95), given, produced);
  const levelset::LevelSetSummary& s = f->summary();
  if (auto over = StoppedByBudget(s, q.computation, computation, limits)) {
    return Outcome::Over(std::move(*over));
  }
  (*out)["time"] = {{"horizon_s", q.computation.solver.horizon},
                    {"t_reached_s", s.t_reached},
                    {"converged", s.converged},
                    {"steps", s.steps},
                    {"termination", levelset::TerminationToString(s.termination)}};
  if (s.converged) (*out)["time"]["converged_at_s"] = s.converged_at;
  if (f->region()) (*out)["grid"] = CaptureGridJson(*f->region());
  // A cancelled or failed solve has no region to read.
  if (s.status != Status::kOk) return {s.status, s.message};
  const capture::CaptureRegion& region = *f->region();
  const capture::PAxisCapture axis = capture::PAxisInterval(region);
  f->AddModelFields(out);
  (*out)["capture_volume_ft2_rad"] = region.CaptureVolume();
  if (axis.found) (*out)["p_axis"] = PAxisJson(axis);
  const std::vector<std::string> edges =
      GridEdgeNames(capture::CaptureSetAtGridEdges(region.grid, region.values), {"x", "y", "psi"});
  (*out)["grid_edges_reached"] = edges;
  const capture::Slice2d projection = capture::Projection(region);
  (*out)["slices"] = SlicesJson(region, q.slice_psi_deg, projection);
  SetCaptureFigures(region, axis, projection, &(*out)["summary"]);
  run.Progress(0.97);
  if (q.isosurface) {
    const capture::TriangleMesh mesh = capture::ZeroIsosurface(region.grid, region.values, q.isosurface_stride);
    // The mesh's JSON would pass the output budget: do not build it.
    const double bytes = static_cast<double>(mesh.triangles.size()) * kTriangleJsonBytes +
                         static_cast<double>(out->dump().size());
    if (bytes > limits.budget.max_output_bytes) {
      return Outcome::Over(limits.Exceeded(Resource::kOutput, bytes,
                                      std::to_string(mesh.triangles.size()) + " isosurface triangles (stride " +
                                          std::to_string(q.isosurface_stride) + ") and the rest of the document"));
    }
    (*out)["isosurface"] = IsosurfaceJson(region, mesh, q.isosurface_stride);
  }
  if (q.values == ValuesEncoding::kBase64Float32) (*out)["values"] = ValuesJson(f->all_values());
  if (!q.probe.empty()) {
    json probe = json::array();
    for (const auto& x : q.probe) probe.push_back(region.ValueAt(x[0], x[1], x[2]));
    (*out)["probe_values"] = probe;
  }
  run.Progress(1.0);
  return {s.status, CaptureMessage(region, axis, edges)};
}

Outcome RunSimulate(const AnalysisRequest& r, const GameModel& model, const RunLimits& limits, const RunContext& run,
                    const AnalysisIntermediates& given, AnalysisIntermediates* produced, json* out) {
  const SimulateRequest& q = r.simulate;
  std::unique_ptr<ValueFunctionView> f;
  if (q.UsesValueFunction()) {
    const CaptureComputationRequest computation = Limited(q.value_function, limits);
    f = model.ValueFunction(r.game, computation, run.Within(0.0, 0.9), given, produced);
    if (auto over = StoppedByBudget(f->summary(), q.value_function, computation, limits)) {
      return Outcome::Over(std::move(*over));
    }
    if (f->summary().status != Status::kOk) {
      return {f->summary().status, "the value function for the optimal strategy: " + f->summary().message};
    }
  }
  const capture::CaptureTarget target = ResolveCaptureTarget(r.game, q.value_function);
  const capture::EngagementResult e = model.Engage(r.game, target, f.get(), q.start, q.engagement,
                                                   run.Within(q.UsesValueFunction() ? 0.9 : 0.0, 1.0));
  // out_of_domain (a speed left the VV model's validity) still has the engagement up to then.
  if (e.status != Status::kOk && e.status != Status::kOutOfDomain) return {e.status, e.message};
  if (e.status == Status::kOk) (*out)["outcome"] = e.captured ? "captured" : "escaped";
  if (e.captured) {
    (*out)["capture_time_s"] = e.capture_time_s;
    (*out)["summary"]["time_to_capture_s"][0]["t_s"] = e.capture_time_s;
  }
  (*out)["steps"] = e.steps;
  if (f && f->region()) {
    (*out)["value_function"] = {{"start_value", f->region()->ValueAt(q.start.x_ft, q.start.y_ft, q.start.psi_rad)},
                                {"converged", f->summary().converged},
                                {"t_reached_s", f->summary().t_reached}};
  }
  (*out)["trajectory"] = EngagementJson(e);
  model.AddEngagementFields(e, &(*out)["trajectory"]);
  return {e.status, e.message};
}

}  // namespace pkbarrier::api
