// The analysis request of the public JSON contract v1 (docs in api/README.md): its
// types, parsing with field-level validation, and the canonical form.
//
// A request that ParseAnalysisRequest accepts is guaranteed to satisfy every
// precondition of the core calls RunAnalysis makes (core throws std::invalid_argument
// otherwise; see analysis.h). All types are plain values; every function here is
// reentrant and thread-safe (no globals), so server worker threads may call them freely.
#ifndef PKBARRIER_API_REQUEST_H_
#define PKBARRIER_API_REQUEST_H_

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "pkbarrier/aircraft.h"
#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/engagement.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/backward.h"
#include "pkbarrier/dispersal.h"
#include "pkbarrier/endpoints.h"
#include "pkbarrier/partition.h"
#include "pkbarrier/game.h"
#include "pkbarrier/target.h"
#include "pkbarrier/vv/dispersal.h"
#include "pkbarrier/vv/game.h"
#include "pkbarrier/vv/partition.h"
#include "pkbarrier/api/expected.h"
#include "pkbarrier/api/json_document.h"
#include "pkbarrier/api/violation.h"

namespace pkbarrier::api {

enum class AnalysisKind { kEndpoints, kTrajectories, kDispersal, kPartition, kCaptureRegion, kSimulate };
inline constexpr AnalysisKind kAllAnalysisKinds[] = {AnalysisKind::kEndpoints,     AnalysisKind::kTrajectories,
                                                     AnalysisKind::kDispersal,     AnalysisKind::kPartition,
                                                     AnalysisKind::kCaptureRegion, AnalysisKind::kSimulate};
const char* AnalysisKindToString(AnalysisKind kind);
// Returns false (and leaves *kind unchanged) for an unknown name.
bool StringToAnalysisKind(std::string_view name, AnalysisKind* kind);

// A list of values given either explicitly or as an evenly spaced range
// (min + (max − min)·i/(count − 1), i = 0 … count − 1, both ends included).
struct ValueList {
  bool is_range = false;
  std::vector<double> values;  // when !is_range
  double min = 0.0, max = 0.0;  // when is_range
  int count = 0;
  std::vector<double> Values() const;
  std::size_t size() const { return is_range ? static_cast<std::size_t>(count) : values.size(); }
};

struct PlayerRequest {
  // ft/s. constant_velocity: the constant speed; variable_velocity: the end speed V(t_f)
  // (x5 or x6 at the end points).
  double speed_ft_s = 0.0;
  // kAircraftModel (default), or a direct load-factor / turn-rate override.
  TurnLimit turn_limit;
  // constant_velocity: used only with kAircraftModel, and only weight_lb, wing_area_ft2
  // and pilot_load_limit may be set. variable_velocity: always used (thrust and drag,
  // also with an override), and every field may be set. Unset fields: core defaults
  // (SPEC §1, the F-4E).
  AircraftParameters aircraft;
};

struct TargetRequest {
  // "pk_contour" (default: the thesis's P_K contour) or "circle" (a kill radius; kinds
  // capture_region and simulate only).
  capture::TargetShape shape = capture::TargetShape::kPkBoresight;
  double radius_ft = 0.0;  // when shape is kCircle
  // δ of the level-set terminal set |ε| ≤ δ (capture_region and simulate only; the other
  // kinds use the exact boresight, δ → 0).
  double boresight_tolerance_deg = 2.0;  // kVvDefaultBoresightToleranceDeg with variable_velocity
  // Exactly one of pk / contour_semi_minor_ft was given (the canonical form keeps the
  // one given: converting is not exact in floating point).
  bool given_as_pk = false;
  double pk = 0.0;                       // when given_as_pk
  double contour_semi_minor_ft = 2000.0;  // when !given_as_pk
  PkContourModel contour_model;
  double SemiMinorFt() const;  // the contour, from whichever was given
};

struct GameRequest {
  // "constant_velocity" (ch. II–V) or "variable_velocity" (ch. VI). With
  // variable_velocity each player's speed_ft_s is its end speed V(t_f) for the
  // trajectory kinds, and its start speed (the speeds are state variables of the 5-D value
  // function; the outputs are read on the 3-D slice at these speeds) for the level-set
  // kinds capture_region and simulate.
  std::string model = "constant_velocity";
  bool IsVariableVelocity() const { return model == "variable_velocity"; }
  double altitude_ft = 20000.0;
  PlayerRequest pursuer, evader;
  TargetRequest target;
};

// Maps onto core BackwardOptions (rtol, horizon_s, sample_spacing_s, max_steps); the
// defaults are core's. For dispersal and partition the horizons come from "search" and
// "band" instead and "integration.horizon_s" is rejected; kind endpoints integrates
// nothing and rejects "integration".
struct IntegrationRequest {
  double rtol = BackwardOptions{}.rtol;
  double horizon_s = BackwardOptions{}.horizon_s;
  double sample_spacing_s = BackwardOptions{}.sample_spacing_s;
  long max_steps = BackwardOptions{}.max_steps;
};

struct EndpointsRequest {
  ValueList nu;  // default {min −3, max 0.4, count 69}
  // Optional loci of Figs 4–5 over contours given by semi-minor axis (a range) or by
  // P_K values (a list).
  bool has_loci = false;
  bool loci_by_pk = false;
  ValueList loci;  // contour_semi_minor_ft (range) or pk (list)
  double forward_check_s = EndPointOptions{}.forward_check_s;
};

struct EndPointSelector {
  double nu = 0.0;
  HalfPlane half_plane = HalfPlane::kUpper;
  int branch = 0;
};

struct TrajectoriesRequest {
  bool by_end_point = false;
  ValueList nu;                            // when !by_end_point; default [−0.05]
  std::vector<EndPointSelector> end_points;  // when by_end_point
  int stop_q_crossing = 0;
  std::optional<PqBox> box;
};

// Maps onto core DispersalOptions (defaults are core's). With variable_velocity onto
// VvDispersalOptions (defaults VvSearchDefaults(): its ν search, and the singular-arc
// method's dwell settings): nu_min, nu_max, nu_samples and horizon_s serve the ν search,
// and the singular-arc method (V̇ ≡ 0) uses [nu_min, min(nu_max, kVvSingularArcNuMax)],
// nu_samples, horizon_s, max_dwell_s and dwell_samples.
struct SearchRequest {
  double nu_min = DispersalOptions{}.nu_min;
  double nu_max = DispersalOptions{}.nu_max;
  int nu_samples = DispersalOptions{}.nu_samples;
  double max_dwell_s = DispersalOptions{}.max_dwell_s;
  int dwell_samples = DispersalOptions{}.dwell_samples;
  double horizon_s = DispersalOptions{}.search_horizon_s;
};

inline constexpr double kVvSingularArcNuMax = -1e-3;  // DispersalOptions{}.nu_max
SearchRequest VvSearchDefaults();

// Maps onto the band fields of core PartitionOptions, or with variable_velocity of core
// VvPartitionOptions (defaults are core's).
struct BandRequest {
  ValueList nu;  // default {min −3, max 0.4, count 69}: core's DefaultBandNus as a range
  int singular_family_samples = PartitionOptions{}.singular_family_samples;  // CV only
  // variable_velocity only: the end-speed pairs whose end points trace the band; default
  // (and always filled in after validation) the game's own pair.
  std::vector<VvEndSpeeds> end_speeds;
  int bins = PartitionOptions{}.band_bins;
  double horizon_s = PartitionOptions{}.band_horizon_s;
};

// The level-set computation of kind capture_region (and the value function of simulate).
// Defaults from the chapter V study (docs/LEVELSET.md): WENO5 + RK3 puts the rear bound
// within a few ft of the grid-converged answer at 200 ft / 1° cells, ENO2 + RK2 70 ft short.
struct CaptureSchemeRequest {
  levelset::SpatialScheme spatial = levelset::SpatialScheme::kWeno5;
  levelset::TimeScheme time = levelset::TimeScheme::kRk3;
  double cfl = 0.75;
  levelset::Dissipation dissipation = levelset::Dissipation::kGlobal;
  // s of the target function l = max(contour part, s·(|ε| − δ)) (capture_target.h), ft/rad.
  double angle_scale_ft_per_rad = capture::CaptureTarget{}.angle_scale_ft;
};

// One speed axis of the variable-velocity 5-D grid (grid.pursuer_speed_ft_s,
// grid.evader_speed_ft_s): both ends are nodes, ft/s.
struct SpeedAxisRequest {
  double min_ft_s = 0.0, max_ft_s = 0.0;
  int nodes = 0;
};

struct CaptureComputationRequest {
  // X, Y, ψ; for variable_velocity the defaults are VvCaptureGridSpec's coarser 5-D budget.
  capture::CaptureGridSpec grid;  // psi_periodic unless grid.psi_deg was given
  // grid.psi_deg as given (the canonical form keeps degrees: deg → rad → deg is inexact).
  double psi_min_deg = 0.0, psi_max_deg = 0.0;
  CaptureSchemeRequest scheme;
  double horizon_s = 30.0;
  levelset::ConvergenceCriterion convergence = levelset::ConvergenceCriterion::kZeroLevelSet;
  // The late rear front creeps at under a cell per second: a 1 s window stopped some
  // chapter V runs early, 2 s did not.
  double convergence_window_s = 2.0;
  // variable_velocity only: the speed axes, resolved at validation (the defaults are
  // VvCaptureGridSpec's node counts over each aircraft's speed domain, MinSpeed … MaxSpeed).
  bool variable_velocity = false;
  SpeedAxisRequest pursuer_speed, evader_speed;
};

struct CaptureRegionRequest {
  CaptureComputationRequest computation;
  std::vector<std::array<double, 3>> probe;  // [X ft, Y ft, ψ rad]
  std::vector<double> slice_psi_deg = {0.0};
  bool isosurface = true;
  int isosurface_stride = 1;
  bool values_base64 = false;  // output.values "base64_float32"
};

struct SimulateRequest {
  capture::EBodyState start;
  capture::Strategy pursuer = capture::Strategy::kOptimal;
  capture::Strategy evader = capture::Strategy::kOptimal;
  CaptureComputationRequest value_function;  // used when a strategy is optimal
  double horizon_s = 60.0;
  double step_s = 0.01;
  double sample_spacing_s = 0.1;
  bool UsesValueFunction() const {
    return pursuer == capture::Strategy::kOptimal || evader == capture::Strategy::kOptimal;
  }
};

struct AnalysisRequest {
  AnalysisKind kind = AnalysisKind::kEndpoints;
  GameRequest game;
  IntegrationRequest integration;
  // Only the member for `kind` is meaningful (search for dispersal and partition).
  EndpointsRequest endpoints;
  TrajectoriesRequest trajectories;
  SearchRequest search;
  BandRequest band;
  CaptureRegionRequest capture_region;
  SimulateRequest simulate;
};

// δ's default for the variable-velocity level-set kinds: two ψ cells of their default grid
// (5°); the CV default, 2°, would leak on it.
inline constexpr double kVvDefaultBoresightToleranceDeg = 10.0;

// Upper bounds of the contract (also stated in the rules of the violations).
inline constexpr int kMaxNuValues = 10000;
inline constexpr double kMaxAbsNu = 1000.0;
inline constexpr int kMaxTrajectories = 2000;
// For kind "trajectories" a ν list yields up to ~4 end points per ν (2 per half plane).
inline constexpr int kMaxTrajectoryNuValues = 500;
inline constexpr int kMaxLociContours = 1000;
inline constexpr int kMaxEndSpeedPairs = 100;  // band.end_speeds (partition, variable_velocity)
inline constexpr long kMaxLociWork = 20000;  // ν values × contours
// Level-set grids: nodes per dimension and in all (~15 doubles per node: ≤ 500 MB).
inline constexpr int kMaxGridNodesPerDim = 1001;
inline constexpr long kMaxGridNodes = 4000000;
inline constexpr int kMaxProbePoints = 10000;
inline constexpr int kMaxSlices = 36;
inline constexpr long kMaxSimulationSteps = 10000000;
inline constexpr long kMaxSimulationSamples = 100000;

// Parses and validates a request body: every violation is collected (not just the
// first). On success the request has every default filled in.
Expected<AnalysisRequest, std::vector<Violation>> ParseAnalysisRequest(std::string_view body,
                                                                       const Limits& limits);
// The same for an already parsed document (e.g. one element of a batch).
Expected<AnalysisRequest, std::vector<Violation>> ValidateAnalysisRequest(
    const nlohmann::json& document);

// The canonical request: every default filled in, keys sorted (nlohmann's object order),
// only the fields that apply to `kind`. Re-parsing it gives the same request, and two
// requests that differ only in omitted defaults have the same canonical form, so its
// compact dump (with the schema version) is the cache key.
nlohmann::json Canonicalize(const AnalysisRequest& request);

// The resolved core game. Throws InternalError if the request was not validated (the
// core's preconditions fail).
CvGame ResolveGame(const GameRequest& game);

// The resolved variable-velocity game (request.game.IsVariableVelocity()): each player's
// aircraft at the altitude with its turn limit, end speeds = speed_ft_s. Throws
// InternalError if the request was not validated. For such a request ResolveGame gives
// TerminalCvGame of it (the CV game frozen at the end speeds: the VV end points).
VvGame ResolveVvGame(const GameRequest& game);

// The level-set game and terminal set of kinds capture_region and simulate: speeds, turn
// rates ω_max = g·u_max/V from ResolveGame, and the target (pk contour with δ and the
// scheme's angle scale, or the circle).
levelset::CvGameParameters ResolveLevelSetGame(const GameRequest& game);
capture::CaptureTarget ResolveCaptureTarget(const GameRequest& game, const CaptureSchemeRequest& scheme);
levelset::LevelSetOptions ResolveLevelSetOptions(const CaptureComputationRequest& computation);
// The 5-D grid of a variable_velocity computation (computation.variable_velocity).
capture::VvCaptureGridSpec ResolveVvCaptureGrid(const CaptureComputationRequest& computation);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_REQUEST_H_
