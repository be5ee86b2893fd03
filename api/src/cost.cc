// The cost model (cost.h): one estimate per kind, from the resolved request alone. The
// constants are calibrated on measured runs (bench/cost_calibration.cc; prediction against
// measurement per kind in bench/RESULTS.md); each says what it counts.
#include "pkbarrier/api/cost.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "pkbarrier/api/game_model.h"

namespace pkbarrier::api {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// --- Backward integration (CVODE), both games -------------------------------------------
// Steps per second of backward game time: a·(1e-10/rtol)^e·W^k with W = ω_p,max + ω_e,max
// (rad/s), the speed at which the relative geometry turns (the turn-rate override of 5 rad/s
// takes 13 times the F-4E's steps per second, 0.365 rad/s: ≈ 63 against 4.7). Mean over the
// trajectories of a ν family; single trajectories take up to 3 times that.
constexpr double kStepsPerSecond = 11.5;
constexpr double kStepsRtolExponent = 0.058;
constexpr double kTurnExponent = 0.75;
constexpr double kStepsPerIntegration = 40.0;  // start-up and the end point's neighbourhood
// Events (switches, λ3 extrema, q crossings) per second of game time, at W = 1 rad/s (× W^k).
constexpr double kEventsPerSecond = 0.6;
// The variable-velocity integrator: more steps (the speeds and their costates) and dearer ones.
constexpr double kVvStepFactor = 1.3;
// CPU-seconds per CVODE step (root finding and the right-hand side), per trajectory (its end
// point, the integrator's set-up) and per sample or event written to the document.
constexpr double kCvStepCpuS = 2.0e-6;
constexpr double kVvStepCpuS = 4.5e-6;
constexpr double kTrajectoryCpuS = 1.0e-4;
constexpr double kPointCpuS = 2.0e-6;
// Compact bytes of one sample or event of a trajectory, and of a trajectory's own fields
// (its end point, the request echo, the summary).
constexpr double kCvPointBytes = 350.0;
constexpr double kVvPointBytes = 560.0;
constexpr double kTrajectoryBytes = 1500.0;

// --- Documents in memory --------------------------------------------------------------
// The nlohmann DOM of a document takes this many bytes per byte of its compact text (the
// maps, the small strings, the allocator's rounding); the text is written once more.
constexpr double kDomBytesPerByte = 4.0;
// What every run holds besides its document: the request, the integrators, the threads.
constexpr double kRunBaseBytes = 4e6;
// The document's common part (schema, request echo, game block) and the smallest result.
constexpr double kDocumentBytes = 4000.0;

// --- End points ---------------------------------------------------------------------------
// At most 4 end points per ν (2 per half plane); the forward check integrates each for up
// to forward_check_s.
constexpr double kEndPointsPerNu = 4.0;
constexpr double kEndPointBytes = 700.0;
constexpr double kEndPointCpuS = 1.5e-4;
// A locus point (one contour, one ν, one branch) and its root finding.
constexpr double kLocusPointBytes = 150.0;
constexpr double kLocusPointsPerPair = 4.0;
constexpr double kLocusCpuS = 2.0e-5;

// --- Dispersal and partition ------------------------------------------------------------
// A Brent refinement takes about this many integrations per bracket; a search meets 1–2.
constexpr double kBrentIntegrations = 60.0;
// The searches' integrations stop at a λ3 maximum or a q crossing: on average this fraction
// of the search horizon is integrated.
constexpr double kSearchLengthFraction = 0.3;
// The variable-velocity ν search integrates this many end points per ν sample (both half
// planes, both branches where they exist).
constexpr double kVvSearchEndPointsPerNu = 2.0;
// Band: upper-half-plane end points per ν, integrated to their first q crossing.
constexpr double kBandEndPointsPerNu = 2.0;
constexpr double kBandLengthFraction = 0.2;
constexpr double kCrossingBytes = 250.0;  // a crossing and its mirror, each ~125 B
constexpr double kBinBytes = 180.0;  // a bin (~120 B) and its row of summary.heading_band_width_rad (~60 B)
constexpr double kCandidateBytes = 600.0;
constexpr double kProjectionBytes = 12000.0;

// --- Level set ------------------------------------------------------------------------
// CPU-seconds per node and Runge–Kutta stage: WENO5 in 3-D; the other schemes and the 5-D
// game scale it (bench/RESULTS.md: the 5-D VV update costs 3.6 times the 3-D CV one).
constexpr double kNodeStageCpuS = 2.4e-8;
constexpr double kVvNodeStageFactor = 3.6;
double SchemeFactor(levelset::SpatialScheme s) {
  switch (s) {
    case levelset::SpatialScheme::kUpwind1: return 0.35;
    case levelset::SpatialScheme::kEno2: return 0.5;
    case levelset::SpatialScheme::kEno3: return 0.7;
    case levelset::SpatialScheme::kWeno5: return 1.0;
  }
  return 1.0;
}
double Stages(levelset::TimeScheme t) {
  switch (t) {
    case levelset::TimeScheme::kRk1: return 1.0;
    case levelset::TimeScheme::kRk2: return 2.0;
    case levelset::TimeScheme::kRk3: return 3.0;
  }
  return 3.0;
}
// Doubles per node the solve holds: values, two RK stages, the convergence snapshot, the
// local dissipation's α (one per axis), the target function and the result's copy.
constexpr double kNodeDoubles = 6.0;
// Output per written value (a slice entry, rounded to 0.001 ft: "-1234.567,"), per
// isosurface triangle (its indices and about half a vertex [p, q, ψ]) and per node of
// base64 float32 values (4 bytes · 4/3).
constexpr double kValueBytes = 9.0;
constexpr double kTriangleBytes = 45.0;
constexpr double kBase64BytesPerNode = 16.0 / 3.0;
// Triangles of the zero isosurface per unit of the grid's face area (n1·n2 + n2·n3 + n1·n3):
// a 2-D surface through the grid (the chapter V default grid: 59,508 triangles on 78,442).
constexpr double kTrianglesPerFace = 1.5;
// Closed-loop engagement: CPU-seconds per step (an optimal strategy interpolates ∇V) and
// bytes per returned sample (13 columns, 15 with the VV speeds).
constexpr double kEngagementStepCpuS = 1.0e-6;
constexpr double kEngagementSampleBytes = 150.0;

// A resolved request: its fixed part (the game, the options, the canonical form's DOM) and
// each value of its lists (the struct's double and the canonical DOM's node).
constexpr double kRequestBytes = 24000.0;
constexpr double kRequestBytesPerValue = 64.0;

double TurnRates(const GameModel& model) {
  const CvGame& g = model.terminal_game();
  return g.PursuerMaxTurnRate() + g.EvaderMaxTurnRate();
}

// Predicted CVODE steps of one integration over `seconds` of backward time.
double IntegrationSteps(const BackwardOptions& in, double seconds, double turn, bool vv) {
  const double rate = kStepsPerSecond * std::pow(1e-10 / in.rtol, kStepsRtolExponent) *
                      std::pow(std::max(turn, 1e-3), kTurnExponent) * (vv ? kVvStepFactor : 1.0);
  return std::min(static_cast<double>(in.max_steps), kStepsPerIntegration + rate * seconds);
}
double EventsOver(double seconds, double turn) {
  return 1.0 + kEventsPerSecond * std::pow(std::max(turn, 1e-3), kTurnExponent) * seconds;
}
double StepCpuS(bool vv) { return vv ? kVvStepCpuS : kCvStepCpuS; }
double DenseSamples(const BackwardOptions& in, double seconds) {
  return in.sample_spacing_s > 0.0 ? std::floor(seconds / in.sample_spacing_s) + 1.0 : 2.0;
}

// Output and memory of a document whose payload is `payload` compact bytes, on top of a run
// that holds `arrays` bytes of numerics.
void SetDocument(double payload, double arrays, Cost* c) {
  c->output.value = kDocumentBytes + payload;
  c->memory.value = kRunBaseBytes + arrays + (kDomBytesPerByte + 1.0) * c->output.value;
}

void Endpoints(const AnalysisRequest& r, Cost* c) {
  const double nus = static_cast<double>(r.endpoints.nu.size());
  const double loci = r.endpoints.has_loci ? static_cast<double>(r.endpoints.loci.size()) : 0.0;
  const double points = kEndPointsPerNu * nus, locus_points = kLocusPointsPerPair * nus * loci;
  SetDocument(points * kEndPointBytes + locus_points * kLocusPointBytes, 0.0, c);
  c->work.value = points * kEndPointCpuS + locus_points * kLocusCpuS;
  const std::vector<std::string> fields = r.endpoints.has_loci
      ? std::vector<std::string>{"/nu", r.endpoints.loci_by_pk ? "/loci/pk" : "/loci/contour_semi_minor_ft"}
      : std::vector<std::string>{"/nu"};
  c->output.fields = c->memory.fields = c->work.fields = fields;
  c->output.basis = FigureText(points) + " end points (4 per nu value) x " + FigureText(kEndPointBytes) + " B" +
                    (loci > 0 ? " + " + FigureText(locus_points) + " locus points x " + FigureText(kLocusPointBytes) + " B" : "");
  c->memory.basis = "the document (" + FigureText(kDomBytesPerByte + 1.0) + " x its size) and the run";
  c->work.basis = FigureText(points) + " end points" + (loci > 0 ? " and " + FigureText(locus_points) + " locus points" : "");
}

void Trajectories(const AnalysisRequest& r, const GameModel& model, bool vv, Cost* c) {
  const TrajectoriesRequest& t = r.trajectories;
  const BackwardOptions& in = r.integration;
  const double trajectories =
      t.by_end_point ? static_cast<double>(t.end_points.size())
                     : std::min(4.0 * static_cast<double>(t.nu.size()), static_cast<double>(kMaxTrajectories));
  const double turn = TurnRates(model);
  // The box does not bound the steps (a trajectory may circle inside it): the horizon does.
  const double steps = IntegrationSteps(in, in.horizon_s, turn, vv);
  const double samples = DenseSamples(in, in.horizon_s), events = EventsOver(in.horizon_s, turn);
  const double points = trajectories * (samples + events);
  const double point_bytes = vv ? kVvPointBytes : kCvPointBytes;
  SetDocument(trajectories * kTrajectoryBytes + points * point_bytes, 0.0, c);
  c->trajectories = trajectories;
  c->integration_steps = trajectories * steps;
  c->work.value = trajectories * (kTrajectoryCpuS + steps * StepCpuS(vv)) + points * kPointCpuS;
  const std::string list = t.by_end_point ? "/end_points" : "/nu";
  c->output.fields = c->memory.fields = {list, "/integration/sample_spacing_s", "/integration/horizon_s"};
  c->work.fields = {list, "/integration/horizon_s", "/integration/rtol", "/integration/max_steps"};
  c->output.basis = FigureText(trajectories) + " trajectories" + (t.by_end_point ? "" : " (4 per nu value)") + " x (" +
                    FigureText(samples) + " samples + " + FigureText(events) + " events) x " + FigureText(point_bytes) + " B";
  c->memory.basis = "the document (" + FigureText(kDomBytesPerByte + 1.0) + " x its size) and the run";
  c->work.basis = FigureText(trajectories) + " trajectories x " + FigureText(steps) + " CVODE steps (" + FigureText(in.horizon_s) +
                  " s at rtol " + FigureText(in.rtol) + ")";
}

// The integrations of the dispersal search: CV the ν scan of G(ν), the dwell scan per exit
// sign and their Brent refinements; VV the ν search over its end points (and, when V̇ ≡ 0,
// the ch. V method as CV: counted the same).
double SearchIntegrations(const DispersalOptions& s, bool vv) {
  const double nu = static_cast<double>(s.nu_samples) * (vv ? kVvSearchEndPointsPerNu : 1.0);
  return nu + 2.0 * static_cast<double>(s.dwell_samples) + 3.0 * kBrentIntegrations + 2.0;
}

void DispersalWork(const AnalysisRequest& r, const GameModel& model, bool vv, Cost* c) {
  const DispersalOptions& s = r.search;
  const double integrations = SearchIntegrations(s, vv);
  const double length = kSearchLengthFraction * (s.search_horizon_s + s.max_dwell_s);
  const double steps = IntegrationSteps(r.integration, length, TurnRates(model), vv);
  c->trajectories += integrations;
  c->integration_steps += integrations * steps;
  c->work.value += integrations * (kTrajectoryCpuS + steps * StepCpuS(vv));
}

void Dispersal(const AnalysisRequest& r, const GameModel& model, bool vv, Cost* c) {
  const DispersalOptions& s = r.search;
  DispersalWork(r, model, vv, c);
  // The two reported trajectories run to x_DS, at most 2·horizon + max_dwell before t_f.
  const double samples = 2.0 * DenseSamples(r.integration, 2.0 * s.search_horizon_s + s.max_dwell_s);
  const double candidates = vv ? 0.05 * static_cast<double>(s.nu_samples) + 4.0 : 4.0;
  SetDocument(samples * (vv ? kVvPointBytes : kCvPointBytes) + candidates * kCandidateBytes, 0.0, c);
  c->output.fields = c->memory.fields = {"/integration/sample_spacing_s", "/search/horizon_s", "/search/max_dwell_s"};
  c->work.fields = {"/search/nu_samples", "/search/dwell_samples", "/search/horizon_s", "/search/max_dwell_s",
                    "/integration/rtol"};
  c->output.basis = "2 trajectories x " + FigureText(samples / 2.0) + " samples (at most 2 x horizon_s + max_dwell_s)";
  c->memory.basis = "the document (" + FigureText(kDomBytesPerByte + 1.0) + " x its size) and the run";
  c->work.basis = FigureText(c->trajectories) + " search integrations x " + FigureText(c->integration_steps / c->trajectories) +
                  " CVODE steps";
}

void Partition(const AnalysisRequest& r, const GameModel& model, bool vv, Cost* c) {
  DispersalWork(r, model, vv, c);
  const BandRequest& b = r.band;
  const double pairs = vv ? static_cast<double>(std::max<std::size_t>(b.end_speeds.size(), 1)) : 1.0;
  const double band = kBandEndPointsPerNu * static_cast<double>(b.nu.size()) * pairs +
                      (vv ? 0.0 : 2.0 * static_cast<double>(b.singular_family_samples));
  const double steps = IntegrationSteps(r.integration, kBandLengthFraction * b.options.band_horizon_s, TurnRates(model), vv);
  c->trajectories += band;
  c->integration_steps += band * steps;
  c->work.value += band * (kTrajectoryCpuS + steps * StepCpuS(vv));
  // The band's crossings, its bins and the projection (a polygon of a few hundred points).
  SetDocument(band * kCrossingBytes + b.options.band_bins * kBinBytes + kProjectionBytes, 0.0, c);
  c->output.fields = c->memory.fields = {"/band/nu", vv ? "/band/end_speeds" : "/band/singular_family_samples",
                                         "/band/bins"};
  c->work.fields = {"/search/nu_samples", "/search/dwell_samples", "/band/nu",
                    vv ? "/band/end_speeds" : "/band/singular_family_samples", "/search/horizon_s",
                    "/band/horizon_s", "/integration/rtol"};
  c->output.basis = FigureText(band) + " band trajectories' crossings x " + FigureText(kCrossingBytes) + " B";
  c->memory.basis = "the document (" + FigureText(kDomBytesPerByte + 1.0) + " x its size) and the run";
  c->work.basis = FigureText(c->trajectories) + " search and band integrations, " + FigureText(c->integration_steps) +
                  " CVODE steps in all";
}

// The level-set solve of `comp` (`prefix`: "" for capture_region, "/capture_region" for
// simulate's value function); returns the bytes of its arrays.
double LevelSet(const CaptureComputationRequest& comp, const GameModel& model, bool vv, const std::string& prefix,
                Cost* c) {
  const capture::CaptureGridSpec& g = comp.grid.position_heading;
  double nodes = static_cast<double>(g.x_nodes) * g.y_nodes * g.psi_nodes;
  if (vv) nodes *= static_cast<double>(comp.grid.pursuer_speed_nodes) * comp.grid.evader_speed_nodes;
  const levelset::LevelSetOptions& s = comp.solver;
  const double rate = model.LevelSetRate(comp);
  // The solver's own rule: Δτ = cfl / rate, the last step shortened; max_steps ends it.
  const double steps = std::min(static_cast<double>(s.max_steps), std::ceil(s.horizon * rate / s.cfl));
  const double stages = Stages(s.time);
  c->level_set_nodes = nodes;
  c->level_set_steps = steps;
  c->level_set_stages = stages;
  const double per_update = kNodeStageCpuS * SchemeFactor(s.spatial) * (vv ? kVvNodeStageFactor : 1.0);
  c->work.value += steps * nodes * stages * per_update;
  c->work.fields = {prefix + "/scheme/cfl", prefix + "/horizon_s", prefix + "/grid", prefix + "/scheme/spatial",
                    prefix + "/scheme/time"};
  c->work.basis = FigureText(steps) + " time steps (horizon_s x " + FigureText(rate) + "/s / cfl) x " + FigureText(nodes) + " nodes x " +
                  FigureText(stages) + " stages";
  c->memory.fields = {prefix + "/grid"};
  c->memory.basis = FigureText(nodes) + " grid nodes x " + FigureText(kNodeDoubles * 8.0) + " B and the document";
  return nodes * kNodeDoubles * 8.0;
}

void CaptureRegion(const AnalysisRequest& r, const GameModel& model, bool vv, Cost* c) {
  const CaptureRegionRequest& q = r.capture_region;
  const double arrays = LevelSet(q.computation, model, vv, "", c);
  const capture::CaptureGridSpec& g = q.computation.grid.position_heading;
  const double nx = g.x_nodes, ny = g.y_nodes, npsi = g.psi_nodes;
  // Slices: q = 0 (ψ × X), one per requested ψ and the projection (Y × X each).
  const double slices = npsi * nx + (static_cast<double>(q.slice_psi_deg.size()) + 1.0) * ny * nx;
  const double stride = static_cast<double>(q.isosurface_stride);
  const double triangles = q.isosurface ? kTrianglesPerFace * (nx * ny + ny * npsi + nx * npsi) / (stride * stride) : 0.0;
  const double values = q.values == ValuesEncoding::kBase64Float32 ? c->level_set_nodes * kBase64BytesPerNode : 0.0;
  // The p-axis heading band: 3 values per X node, and 2 in its summary rows.
  const double payload = (slices + static_cast<double>(q.probe.size()) + 5.0 * nx) * kValueBytes +
                         triangles * kTriangleBytes + values;
  // The base64 values are built in a byte buffer and a string before the document takes them.
  SetDocument(payload, arrays + 2.0 * values, c);
  c->output.fields = {"/output/values", "/output/isosurface", "/output/isosurface_stride", "/grid", "/slices/psi_deg",
                      "/probe"};
  c->output.basis = FigureText(slices) + " slice values, " + FigureText(triangles) + " isosurface triangles (estimated)" +
                    (values > 0.0 ? ", " + FigureText(c->level_set_nodes) + " base64 values" : "");
}

void Simulate(const AnalysisRequest& r, const GameModel& model, bool vv, Cost* c) {
  const SimulateRequest& q = r.simulate;
  double arrays = 0.0;
  if (q.UsesValueFunction()) arrays = LevelSet(q.value_function, model, vv, "/capture_region", c);
  const capture::EngagementOptions& e = q.engagement;
  const double steps = std::ceil(e.horizon_s / e.step_s), samples = std::floor(e.horizon_s / e.sample_spacing_s) + 1.0;
  c->work.value += steps * kEngagementStepCpuS;
  SetDocument(samples * kEngagementSampleBytes * (vv ? 15.0 / 13.0 : 1.0), arrays, c);
  c->output.fields = {"/sample_spacing_s", "/horizon_s"};
  c->output.basis = FigureText(samples) + " samples x " + FigureText(kEngagementSampleBytes) + " B";
  if (!q.UsesValueFunction()) {
    c->work.fields = {"/step_s", "/horizon_s"};
    c->work.basis = FigureText(steps) + " engagement steps";
    c->memory.fields = c->output.fields;
    c->memory.basis = "the document (" + FigureText(kDomBytesPerByte + 1.0) + " x its size) and the run";
  } else {
    c->work.basis += " and " + FigureText(steps) + " engagement steps";
  }
}

std::string Figure(Resource resource, double v) {
  return resource == Resource::kWork ? FigureText(v) + " CPU-seconds" : FigureText(v / 1e6) + " MB";
}

double ListValues(const ValueList& v) { return v.is_range ? 3.0 : static_cast<double>(v.values.size()); }

double RequestBytes(const AnalysisRequest& r) {
  double values = 0.0;
  switch (r.kind) {
    case AnalysisKind::kEndpoints: values = ListValues(r.endpoints.nu) + ListValues(r.endpoints.loci); break;
    case AnalysisKind::kTrajectories:
      values = ListValues(r.trajectories.nu) + 3.0 * static_cast<double>(r.trajectories.end_points.size());
      break;
    case AnalysisKind::kDispersal: break;
    case AnalysisKind::kPartition:
      values = ListValues(r.band.nu) + 2.0 * static_cast<double>(r.band.end_speeds.size());
      break;
    case AnalysisKind::kCaptureRegion:
      values = 3.0 * static_cast<double>(r.capture_region.probe.size()) +
               static_cast<double>(r.capture_region.slice_psi_deg.size());
      break;
    case AnalysisKind::kSimulate: break;
  }
  return kRequestBytes + kRequestBytesPerValue * values;
}

}  // namespace

const char* ResourceToString(Resource resource) {
  switch (resource) {
    case Resource::kOutput: return "output";
    case Resource::kMemory: return "memory";
    case Resource::kWork: return "work";
  }
  return "work";
}

const char* ResourceUnit(Resource resource) { return resource == Resource::kWork ? "cpu_seconds" : "bytes"; }

const Estimate& Cost::Of(Resource resource) const {
  switch (resource) {
    case Resource::kOutput: return output;
    case Resource::kMemory: return memory;
    case Resource::kWork: return work;
  }
  return work;
}

double Budget::Limit(Resource resource, bool batch) const {
  switch (resource) {
    case Resource::kOutput: return batch ? max_batch_output_bytes : max_output_bytes;
    case Resource::kMemory: return max_memory_bytes;
    case Resource::kWork: return batch ? max_batch_work_s : max_work_s;
  }
  return kInf;
}

Budget Budget::Unlimited() { return {kInf, kInf, kInf, kInf, kInf}; }

std::string OverBudget::Detail() const {
  std::string what;
  switch (resource) {
    case Resource::kOutput: what = "result size"; break;
    case Resource::kMemory: what = "memory"; break;
    case Resource::kWork: what = "work"; break;
  }
  std::string out = std::string(measured ? "the analysis passed its budget: its " : "the predicted ") +
                    (batch ? "sum of the items' " : "") + what + " " + (measured ? "reached " : "") +
                    Figure(resource, figure) + " " + (measured ? "against" : "exceeds") + " the " +
                    (batch ? "batch " : "") + "budget of " + Figure(resource, budget);
  if (!fields.empty() || !basis.empty()) {
    out += " (";
    if (!fields.empty()) {
      out += "driven by ";
      for (std::size_t i = 0; i < fields.size(); ++i) out += (i ? ", " : "") + fields[i];
    }
    if (!basis.empty()) out += (fields.empty() ? "" : ": ") + basis;
    out += ")";
  }
  return out;
}

Cost EstimateCost(const ResolvedAnalysis& analysis) {
  const AnalysisRequest& r = analysis.request();
  const GameModel& model = analysis.model();
  const bool vv = r.game.model == VelocityModel::kVariable;
  Cost c;
  switch (r.kind) {
    case AnalysisKind::kEndpoints: Endpoints(r, &c); break;
    case AnalysisKind::kTrajectories: Trajectories(r, model, vv, &c); break;
    case AnalysisKind::kDispersal: Dispersal(r, model, vv, &c); break;
    case AnalysisKind::kPartition: Partition(r, model, vv, &c); break;
    case AnalysisKind::kCaptureRegion: CaptureRegion(r, model, vv, &c); break;
    case AnalysisKind::kSimulate: Simulate(r, model, vv, &c); break;
  }
  c.request_bytes = RequestBytes(r);
  return c;
}

std::optional<OverBudget> CheckBudget(const Cost& cost, const Budget& budget) {
  for (Resource resource : {Resource::kOutput, Resource::kMemory, Resource::kWork}) {
    const Estimate& e = cost.Of(resource);
    const double limit = budget.Limit(resource);
    if (e.value > limit) return OverBudget{resource, e.value, limit, false, false, e.fields, e.basis};
  }
  return std::nullopt;
}

RunLimits RunLimits::For(const ResolvedAnalysis& analysis, const Budget& budget) {
  RunLimits limits;
  limits.budget = budget;
  limits.cost = EstimateCost(analysis);
  const Cost& cost = limits.cost;
  const bool vv = analysis.request().game.model == VelocityModel::kVariable;
  limits.integration_step_s = StepCpuS(vv);
  if (cost.level_set_steps > 0.0) {
    // The solve dominates its kind's work: the budget as its steps.
    limits.level_set_step_s = cost.work.value / cost.level_set_steps;
    if (std::isfinite(budget.max_work_s)) limits.max_level_set_steps = std::floor(budget.max_work_s / limits.level_set_step_s);
  }
  if (cost.integration_steps > 0.0 && std::isfinite(budget.max_work_s)) {
    // What is left of the work budget once the rest of the predicted work is done.
    limits.other_work_s = std::max(0.0, cost.work.value - cost.integration_steps * limits.integration_step_s);
    limits.max_integration_steps =
        std::floor(std::max(0.0, budget.max_work_s - limits.other_work_s) / limits.integration_step_s);
  }
  return limits;
}

OverBudget RunLimits::Exceeded(Resource resource, double figure, std::string basis) const {
  OverBudget o;
  o.resource = resource;
  o.figure = figure;
  o.budget = budget.Limit(resource);
  o.measured = true;
  o.fields = cost.Of(resource).fields;
  o.basis = std::move(basis);
  return o;
}

std::string FigureText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace pkbarrier::api
