// The option tables (option_tables.h). A row's rule is the sentence its violation states;
// api/README.md and api/openapi/openapi.json document the same bounds (checked by
// tests/api/openapi_test.cc against DocumentedOptionTables()).
#include "option_tables.h"

#include <cmath>

#include "pkbarrier/vv/dispersal.h"

namespace pkbarrier::api::options {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxLoadFactor = 20.0;

template <class S>
using Table = OptionTable<S>;

const char* ValuesToString(ValuesEncoding v) { return v == ValuesEncoding::kBase64Float32 ? "base64_float32" : "none"; }
bool StringToValues(const std::string& name, ValuesEncoding* v) {
  if (name != "none" && name != "base64_float32") return false;
  *v = name == "none" ? ValuesEncoding::kNone : ValuesEncoding::kBase64Float32;
  return true;
}

std::vector<std::string> StrategyNames() {
  std::vector<std::string> names;
  for (capture::Strategy s : capture::kAllStrategies) names.push_back(capture::StrategyToString(s));
  return names;
}

Table<AircraftParameters> MakeAircraftTable(VelocityModel model) {
  using P = AircraftParameters;
  Table<P> t = {
      Number<P>("weight_lb", Member(&P::weight_lb), OpenClosed(0.0, 1e6)),
      Number<P>("wing_area_ft2", Member(&P::wing_area_ft2), OpenClosed(0.0, 1e5)),
      Number<P>("pilot_load_limit", Member(&P::pilot_load_limit), OpenClosed(1.0, kMaxLoadFactor),
                "must be a finite number > 1 and <= " + request_reader::Num(kMaxLoadFactor)),
  };
  if (model == VelocityModel::kConstant) return t;
  const Table<P> vv = {
      // Drag polar C_D = C_D0 + k1 C_L² + k2 C_L⁴: non-negative coefficients (0 = no
      // drag term; all zero with zero thrust is V̇ ≡ 0, the CV game).
      Number<P>("cd0", Member(&P::cd0), Closed(0.0, 1.0)),
      Number<P>("k1", Member(&P::k1), Closed(0.0, 10.0)),
      Number<P>("k2", Member(&P::k2), Closed(0.0, 10.0)),
      // Thrust T = a + b·h + c·V, lb, h in ft, V in ft/s.
      Number<P>("thrust_a_lb", Member(&P::thrust_a_lb), Closed(-1e6, 1e6)),
      Number<P>("thrust_b_lb_per_ft", Member(&P::thrust_b_lb_per_ft), Closed(-100.0, 100.0)),
      Number<P>("thrust_c_lb_per_ft_s", Member(&P::thrust_c_lb_per_ft_s), Closed(-1e4, 1e4)),
      // Lift-limited load factor n = n0 + (s0 − s1·h_kft)(V − v_ref).
      Number<P>("lift_n0", Member(&P::lift_n0), Closed(-100.0, 100.0)),
      Number<P>("lift_slope_per_ft_s", Member(&P::lift_slope_per_ft_s), OpenClosed(0.0, 1.0)),
      Number<P>("lift_slope_altitude_per_kft", Member(&P::lift_slope_altitude_per_kft), Closed(-1.0, 1.0)),
      Number<P>("lift_reference_speed_ft_s", Member(&P::lift_reference_speed_ft_s), Closed(0.0, 1e4)),
      Number<P>("max_mach", Member(&P::max_mach), OpenClosed(0.0, 2.0)),
  };
  t.insert(t.end(), vv.begin(), vv.end());
  return t;
}

Table<BackwardOptions> MakeIntegrationTable(bool with_horizon) {
  using B = BackwardOptions;
  Table<B> t = {Number<B>("rtol", Member(&B::rtol), Closed(1e-13, 1e-3))};
  if (with_horizon) t.push_back(Number<B>("horizon_s", Member(&B::horizon_s), OpenClosed(0.0, 3600.0)));
  t.push_back(Number<B>("sample_spacing_s", Member(&B::sample_spacing_s), AtLeast(0.0)));
  t.push_back(Integer<B>("max_steps", Member(&B::max_steps), 1, 10000000));
  return t;
}

Table<DispersalOptions> MakeSearchTable(VelocityModel model) {
  using D = DispersalOptions;
  // The CV singular-arc search needs ν < 0; the VV ν search also scans ν ≥ 0.
  const Bounds nu = model == VelocityModel::kVariable ? Closed(-kMaxAbsNu, kMaxAbsNu) : Bounds{-kMaxAbsNu, 0.0, false, true};
  return {Number<D>("nu_min", Member(&D::nu_min), nu),
          Number<D>("nu_max", Member(&D::nu_max), nu),
          Integer<D>("nu_samples", Member(&D::nu_samples), 2, 2000),
          Number<D>("max_dwell_s", Member(&D::max_dwell_s), OpenClosed(0.0, 600.0)),
          Integer<D>("dwell_samples", Member(&D::dwell_samples), 2, 2000),
          Number<D>("horizon_s", Member(&D::search_horizon_s), OpenClosed(0.0, 600.0))};
}

Table<BandRequest> MakeBandTable(VelocityModel model) {
  using B = BandRequest;
  Table<B> t;
  // The VV model has no singular-arc family (docs/VARIABLE_VELOCITY.md §5b).
  if (model == VelocityModel::kConstant) {
    t.push_back(Integer<B>("singular_family_samples", Member(&B::singular_family_samples), 0, 2000));
  }
  t.push_back(Integer<B>("bins", [](auto& b) -> auto& { return b.options.band_bins; }, 1, 1000));
  t.push_back(Number<B>("horizon_s", [](auto& b) -> auto& { return b.options.band_horizon_s; }, OpenClosed(0.0, 3600.0)));
  return t;
}

template <class S, class Access>
Option<S> Position(std::string name, Access access, bool required = false) {
  return Number<S>(std::move(name), access, Closed(-kMaxLengthFt, kMaxLengthFt), "", required);
}

}  // namespace

const OptionTable<GameRequest>& GameTable() {
  static const Table<GameRequest> t = {
      Number<GameRequest>("altitude_ft", Member(&GameRequest::altitude_ft), Closed(kMinAltitudeFt, kMaxAltitudeFt))};
  return t;
}

const OptionTable<AircraftParameters>& AircraftTable(VelocityModel model) {
  static const Table<AircraftParameters> cv = MakeAircraftTable(VelocityModel::kConstant);
  static const Table<AircraftParameters> vv = MakeAircraftTable(VelocityModel::kVariable);
  return model == VelocityModel::kVariable ? vv : cv;
}

std::vector<std::string> VariableVelocityAircraftNames() {
  const auto& all = AircraftTable(VelocityModel::kVariable);
  std::vector<std::string> names;
  for (std::size_t i = AircraftTable(VelocityModel::kConstant).size(); i < all.size(); ++i) names.push_back(all[i].name);
  return names;
}

const OptionTable<PkContourModel>& ContourModelTable() {
  using M = PkContourModel;
  static const Table<M> t = {
      Number<M>("offset_ft", Member(&M::offset_ft), OpenClosed(0.0, kMaxLengthFt)),
      Number<M>("eccentricity", Member(&M::eccentricity_k), OpenClosed(0.0, 100.0)),
      Number<M>("zero_contour_semi_minor_ft", Member(&M::zero_contour_semi_minor_ft), OpenClosed(0.0, kMaxLengthFt))};
  return t;
}

const OptionTable<BackwardOptions>& IntegrationTable(bool with_horizon) {
  static const Table<BackwardOptions> with = MakeIntegrationTable(true), without = MakeIntegrationTable(false);
  return with_horizon ? with : without;
}

const OptionTable<DispersalOptions>& SearchTable(VelocityModel model) {
  static const Table<DispersalOptions> cv = MakeSearchTable(VelocityModel::kConstant);
  static const Table<DispersalOptions> vv = MakeSearchTable(VelocityModel::kVariable);
  return model == VelocityModel::kVariable ? vv : cv;
}

DispersalOptions SearchDefaults(VelocityModel model) {
  DispersalOptions s;
  if (model == VelocityModel::kConstant) return s;
  const VvDispersalOptions d;
  s.nu_min = d.nu_min;
  s.nu_max = d.nu_max;
  s.nu_samples = d.nu_samples;
  s.max_dwell_s = d.singular_arc.max_dwell_s;
  s.dwell_samples = d.singular_arc.dwell_samples;
  s.search_horizon_s = d.search_horizon_s;
  return s;
}

const OptionTable<BandRequest>& BandTable(VelocityModel model) {
  static const Table<BandRequest> cv = MakeBandTable(VelocityModel::kConstant);
  static const Table<BandRequest> vv = MakeBandTable(VelocityModel::kVariable);
  return model == VelocityModel::kVariable ? vv : cv;
}

const OptionTable<EndPointOptions>& EndpointsTable() {
  static const Table<EndPointOptions> t = {
      Number<EndPointOptions>("forward_check_s", Member(&EndPointOptions::forward_check_s), OpenClosed(0.0, 60.0))};
  return t;
}

const OptionTable<TrajectoriesRequest>& StopTable() {
  static const Table<TrajectoriesRequest> t = {
      Integer<TrajectoriesRequest>("q_crossing", Member(&TrajectoriesRequest::stop_q_crossing), 0, 1000)};
  return t;
}

const OptionTable<PqBox>& BoxTable() {
  static const Table<PqBox> t = {Position<PqBox>("p_min_ft", Member(&PqBox::p_min_ft)),
                                 Position<PqBox>("p_max_ft", Member(&PqBox::p_max_ft)),
                                 Position<PqBox>("q_min_ft", Member(&PqBox::q_min_ft)),
                                 Position<PqBox>("q_max_ft", Member(&PqBox::q_max_ft))};
  return t;
}

const OptionTable<CaptureComputationRequest>& ComputationTable() {
  using C = CaptureComputationRequest;
  static const Table<C> t = {Number<C>("horizon_s", [](auto& c) -> auto& { return c.solver.horizon; },
                                       OpenClosed(0.0, kMaxLevelSetHorizonS))};
  return t;
}

const OptionTable<CaptureComputationRequest>& SchemeTable() {
  using C = CaptureComputationRequest;
  static const Table<C> t = {
      Choice<C>("spatial", [](auto& c) -> auto& { return c.solver.spatial; }, {"upwind1", "eno2", "eno3", "weno5"},
                levelset::StringToSpatialScheme, levelset::SpatialSchemeToString),
      Choice<C>("time", [](auto& c) -> auto& { return c.solver.time; }, {"rk1", "rk2", "rk3"},
                levelset::StringToTimeScheme, levelset::TimeSchemeToString),
      Choice<C>("dissipation", [](auto& c) -> auto& { return c.solver.dissipation; }, {"global", "local"},
                levelset::StringToDissipation, levelset::DissipationToString),
      Number<C>("cfl", [](auto& c) -> auto& { return c.solver.cfl; }, OpenClosed(0.0, 1.0)),
      Number<C>("angle_scale_ft_per_rad", Member(&C::angle_scale_ft_per_rad), OpenClosed(0.0, kMaxLengthFt))};
  return t;
}

const OptionTable<CaptureComputationRequest>& ConvergenceTable() {
  using C = CaptureComputationRequest;
  static const Table<C> t = {
      Choice<C>("criterion", [](auto& c) -> auto& { return c.solver.convergence; },
                {"zero_level_set", "value_change", "none"}, levelset::StringToConvergenceCriterion,
                levelset::ConvergenceCriterionToString),
      Number<C>("window_s", [](auto& c) -> auto& { return c.solver.convergence_window; },
                OpenClosed(0.0, kMaxLevelSetHorizonS))};
  return t;
}

const OptionTable<CaptureRegionRequest>& OutputTable() {
  using R = CaptureRegionRequest;
  static const Table<R> t = {Boolean<R>("isosurface", Member(&R::isosurface)),
                             Integer<R>("isosurface_stride", Member(&R::isosurface_stride), 1, 16),
                             Choice<R>("values", Member(&R::values), {"none", "base64_float32"}, StringToValues,
                                       ValuesToString)};
  return t;
}

const OptionTable<capture::EngagementOptions>& StrategiesTable() {
  using E = capture::EngagementOptions;
  static const Table<E> t = {
      Choice<E>("pursuer", Member(&E::pursuer), StrategyNames(), capture::StringToStrategy, capture::StrategyToString),
      Choice<E>("evader", Member(&E::evader), StrategyNames(), capture::StringToStrategy, capture::StrategyToString)};
  return t;
}

const OptionTable<capture::EngagementOptions>& EngagementTable() {
  using E = capture::EngagementOptions;
  static const Table<E> t = {Number<E>("horizon_s", Member(&E::horizon_s), OpenClosed(0.0, kMaxLevelSetHorizonS)),
                             Number<E>("step_s", Member(&E::step_s), Closed(1e-4, 1.0)),
                             Number<E>("sample_spacing_s", Member(&E::sample_spacing_s), Above(0.0))};
  return t;
}

const OptionTable<capture::EBodyState>& StartTable() {
  using S = capture::EBodyState;
  static const Table<S> t = {Position<S>("x_ft", Member(&S::x_ft), true), Position<S>("y_ft", Member(&S::y_ft), true),
                             Number<S>("psi_rad", Member(&S::psi_rad), Closed(-1000.0, 1000.0), "", true)};
  return t;
}

CaptureComputationRequest DefaultCaptureComputation(VelocityModel model) {
  CaptureComputationRequest c;
  c.grid.position_heading =
      model == VelocityModel::kVariable ? capture::VvCaptureGridSpec::DefaultPositionHeading() : capture::CaptureGridSpec{};
  const capture::CaptureGridSpec& g = c.grid.position_heading;
  if (!g.psi_periodic) {  // the canonical form keeps ψ in degrees
    c.psi_min_deg = std::round(g.psi_min_rad * 180.0 / kPi * 1e9) / 1e9;
    c.psi_max_deg = std::round(g.psi_max_rad * 180.0 / kPi * 1e9) / 1e9;
  }
  c.solver.spatial = levelset::SpatialScheme::kWeno5;
  c.solver.time = levelset::TimeScheme::kRk3;
  c.solver.cfl = 0.75;
  c.solver.dissipation = levelset::Dissipation::kGlobal;
  c.solver.horizon = 30.0;
  c.solver.convergence = levelset::ConvergenceCriterion::kZeroLevelSet;
  // The late rear front creeps at under a cell per second: a 1 s window stopped some
  // chapter V runs early, 2 s did not.
  c.solver.convergence_window = 2.0;
  // The variable-velocity set stalls between τ ≈ 20 and 30 s and then grows again
  // (docs/VV_CONVERGENCE.md): a stalled zero level set is not convergence there, so its
  // default runs to the horizon and reports the capture-within-τ set.
  if (model == VelocityModel::kVariable) c.solver.convergence = levelset::ConvergenceCriterion::kNone;
  return c;
}

std::vector<DocumentedOptions> DocumentedOptionTables() {
  constexpr VelocityModel kCv = VelocityModel::kConstant, kVv = VelocityModel::kVariable;
  const std::string s = "/components/schemas/";
  const CaptureComputationRequest computation = DefaultCaptureComputation(kCv);
  const BandRequest band;
  const TrajectoriesRequest trajectories;
  const CaptureRegionRequest capture_region;
  std::vector<DocumentedOptions> out = {
      {s + "Game", kCv, Describe(GameTable(), GameRequest{})},
      {s + "AircraftParameters", kVv, Describe(AircraftTable(kVv), AircraftParameters{})},
      {s + "ContourModel", kCv, Describe(ContourModelTable(), PkContourModel{})},
      {s + "Integration", kCv, Describe(IntegrationTable(true), BackwardOptions{})},
      {s + "SearchIntegration", kCv, Describe(IntegrationTable(false), BackwardOptions{})},
      {s + "Search", kCv, Describe(SearchTable(kCv), SearchDefaults(kCv))},
      {s + "Search", kVv, Describe(SearchTable(kVv), SearchDefaults(kVv))},
      {s + "Band", kCv, Describe(BandTable(kCv), band)},
      {s + "Band", kVv, Describe(BandTable(kVv), band)},
      {s + "EndpointsRequest", kCv, Describe(EndpointsTable(), EndPointOptions{})},
      {s + "Stop", kCv, Describe(StopTable(), trajectories)},
      {s + "PqBox", kCv, Describe(BoxTable(), PqBox{})},
      {s + "CaptureComputation", kCv, Describe(ComputationTable(), computation)},
      {s + "CaptureScheme", kCv, Describe(SchemeTable(), computation)},
      {s + "CaptureConvergence", kCv, Describe(ConvergenceTable(), computation)},
      {s + "CaptureRegionRequest/properties/output", kCv, Describe(OutputTable(), capture_region)},
      {s + "SimulateRequest/properties/strategies", kCv, Describe(StrategiesTable(), capture::EngagementOptions{})},
      {s + "SimulateRequest", kCv, Describe(EngagementTable(), capture::EngagementOptions{})},
      {s + "SimulateRequest/properties/start", kCv, Describe(StartTable(), capture::EBodyState{})},
  };
  return out;
}

}  // namespace pkbarrier::api::options
