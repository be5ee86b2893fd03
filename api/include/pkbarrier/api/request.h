// The analysis request of the public JSON contract v1 (docs in api/README.md): its types.
// Reading and validating a request (validation.h) gives a ResolvedAnalysis
// (resolved_analysis.h) that holds one of these with every default filled in.
//
// The request embeds core's option structs (BackwardOptions, DispersalOptions,
// EndPointOptions, LevelSetOptions, EngagementOptions, VvCaptureGridSpec) instead of
// mirroring them: each option is declared once in core, and once in the option tables of
// api/src/option_tables.cc that read it, write its canonical form and are checked against
// the OpenAPI schema. All types are plain values, safe to copy and share between threads.
#ifndef PKBARRIER_API_REQUEST_H_
#define PKBARRIER_API_REQUEST_H_

#include <array>
#include <optional>
#include <string_view>
#include <vector>

#include "pkbarrier/aircraft.h"
#include "pkbarrier/backward.h"
#include "pkbarrier/capture/capture_target.h"
#include "pkbarrier/capture/engagement.h"
#include "pkbarrier/capture/vv_capture_region.h"
#include "pkbarrier/dispersal.h"
#include "pkbarrier/endpoints.h"
#include "pkbarrier/game.h"
#include "pkbarrier/levelset/level_set_solver.h"
#include "pkbarrier/partition.h"
#include "pkbarrier/target.h"
#include "pkbarrier/vv/partition.h"

namespace pkbarrier::api {

enum class AnalysisKind { kEndpoints, kTrajectories, kDispersal, kPartition, kCaptureRegion, kSimulate };
inline constexpr AnalysisKind kAllAnalysisKinds[] = {AnalysisKind::kEndpoints,     AnalysisKind::kTrajectories,
                                                     AnalysisKind::kDispersal,     AnalysisKind::kPartition,
                                                     AnalysisKind::kCaptureRegion, AnalysisKind::kSimulate};
const char* AnalysisKindToString(AnalysisKind kind);
// Returns false (and leaves *kind unchanged) for an unknown name.
bool StringToAnalysisKind(std::string_view name, AnalysisKind* kind);
// capture_region and simulate: the kinds that solve the level-set game.
bool IsLevelSetKind(AnalysisKind kind);

// The game model: constant velocity (thesis ch. II–V) or variable velocity (ch. VI, thrust
// and drag make the speeds state variables). The choice is made once, when the request is
// resolved (resolved_analysis.h): code below that asks the resolved GameModel interface.
enum class VelocityModel { kConstant, kVariable };
inline constexpr VelocityModel kAllVelocityModels[] = {VelocityModel::kConstant, VelocityModel::kVariable};
const char* VelocityModelToString(VelocityModel model);  // "constant_velocity", "variable_velocity"
bool StringToVelocityModel(std::string_view name, VelocityModel* model);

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
  // (x5 or x6 at the end points) for the trajectory kinds, the start speed for the
  // level-set kinds.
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
  VelocityModel model = VelocityModel::kConstant;
  double altitude_ft = 20000.0;
  PlayerRequest pursuer, evader;
  TargetRequest target;
};

struct EndpointsRequest {
  ValueList nu;  // default {min −3, max 0.4, count 69}
  // Optional loci of Figs 4–5 over contours given by semi-minor axis (a range) or by
  // P_K values (a list).
  bool has_loci = false;
  bool loci_by_pk = false;
  ValueList loci;  // contour_semi_minor_ft (range) or pk (list)
  EndPointOptions options;  // forward_check_s
};

struct EndPointSelector {
  double nu = 0.0;
  HalfPlane half_plane = HalfPlane::kUpper;
  int branch = 0;
};

struct TrajectoriesRequest {
  bool by_end_point = false;
  ValueList nu;                              // when !by_end_point; default [−0.05]
  std::vector<EndPointSelector> end_points;  // when by_end_point
  int stop_q_crossing = 0;
  std::optional<PqBox> box;
};

// The band of kind partition: the band fields of core PartitionOptions (constant velocity)
// or VvPartitionOptions (variable velocity); the defaults are core's.
struct BandRequest {
  ValueList nu;  // default {min −3, max 0.4, count 69}: core's DefaultBandNus as a range
  int singular_family_samples = PartitionOptions{}.singular_family_samples;  // constant velocity only
  // variable velocity only: the end-speed pairs whose end points trace the band; default
  // (and always filled in after validation) the game's own pair.
  std::vector<VvEndSpeeds> end_speeds;
  // bins (band_bins), horizon_s (band_horizon_s); its band_nus are `nu`'s values, filled
  // in when the partition runs (the request keeps the list's form).
  PartitionBandOptions options;
};

// The level-set computation of kind capture_region (and the value function of simulate).
// Defaults (DefaultCaptureComputation, option_tables.cc) from the chapter V study
// (docs/LEVELSET.md): WENO5 + RK3 put the rear bound within a few ft of the grid-converged
// answer at 200 ft / 1° cells, ENO2 + RK2 70 ft short.
struct CaptureComputationRequest {
  // X, Y, ψ (position_heading) and, for the variable-velocity model only, the speed axes
  // (resolved at validation: the defaults are VvCaptureGridSpec's node counts over each
  // aircraft's speed domain, MinSpeed … MaxSpeed). For variable velocity the X, Y, ψ
  // defaults are VvCaptureGridSpec's coarser 5-D budget. psi_periodic unless grid.psi_deg
  // was given.
  capture::VvCaptureGridSpec grid;
  // grid.psi_deg as given (the canonical form keeps degrees: deg → rad → deg is inexact).
  double psi_min_deg = 0.0, psi_max_deg = 0.0;
  // spatial, time, cfl, dissipation, horizon (horizon_s), convergence (criterion,
  // window_s); the other members keep core's defaults.
  levelset::LevelSetOptions solver;
  // s of the target function l = max(contour part, s·(|ε| − δ)) (capture_target.h), ft/rad.
  double angle_scale_ft_per_rad = capture::CaptureTarget{}.angle_scale_ft;
};

enum class ValuesEncoding { kNone, kBase64Float32 };  // output.values: "none", "base64_float32"

struct CaptureRegionRequest {
  CaptureComputationRequest computation;
  std::vector<std::array<double, 3>> probe;  // [X ft, Y ft, ψ rad]
  std::vector<double> slice_psi_deg = {0.0};
  bool isosurface = true;
  int isosurface_stride = 1;
  ValuesEncoding values = ValuesEncoding::kNone;
};

struct SimulateRequest {
  capture::EBodyState start;
  // strategies.pursuer / .evader, horizon_s, step_s, sample_spacing_s (defaults in
  // option_tables.cc: 60 s, 0.01 s, 0.1 s, both optimal).
  capture::EngagementOptions engagement;
  CaptureComputationRequest value_function;  // used when a strategy is optimal
  bool UsesValueFunction() const {
    return engagement.pursuer == capture::Strategy::kOptimal || engagement.evader == capture::Strategy::kOptimal;
  }
};

struct AnalysisRequest {
  AnalysisKind kind = AnalysisKind::kEndpoints;
  GameRequest game;
  // Tolerances, sample spacing and step limit of every integration (trajectories,
  // dispersal, partition); horizon_s is kind trajectories' own (dispersal and partition
  // set theirs in search and band). Kind endpoints integrates nothing and rejects it.
  BackwardOptions integration;
  // Only the member for `kind` is meaningful (search for dispersal and partition).
  EndpointsRequest endpoints;
  TrajectoriesRequest trajectories;
  // The dispersal search (nu_min, nu_max, nu_samples, max_dwell_s, dwell_samples,
  // search_horizon_s); its integration member is unused (see `integration`). With
  // variable velocity the defaults are VvDispersalOptions' (its ν search; the singular-arc
  // method's dwell settings) and the model maps them onto VvDispersalOptions.
  DispersalOptions search;
  BandRequest band;
  CaptureRegionRequest capture_region;
  SimulateRequest simulate;
};

// δ's default for the variable-velocity level-set kinds: at least two ψ cells of their
// default grid (3.33° cells since issue 14: three; it was chosen as two of the earlier 5°
// cells, and kept so that the default answer does not move with the grid); the CV default,
// 2°, would leak on it.
inline constexpr double kVvDefaultBoresightToleranceDeg = 10.0;
// The variable-velocity model's singular-arc method (V̇ ≡ 0) searches ν < this.
inline constexpr double kVvSingularArcNuMax = -1e-3;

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

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_REQUEST_H_
