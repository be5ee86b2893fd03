// The option tables of the request contract (option_table.h explains a table), and the
// defaults the contract gives where they are not core's. Internal to pkbarrier::api. Each
// table is built once on first use and read-only after (thread-safe).
#ifndef PKBARRIER_API_SRC_OPTION_TABLES_H_
#define PKBARRIER_API_SRC_OPTION_TABLES_H_

#include <string>
#include <vector>

#include "option_table.h"
#include "pkbarrier/api/request.h"

namespace pkbarrier::api::options {

// Bounds the contract states that are not any one option's.
inline constexpr double kMaxLengthFt = 1e6;      // positions, contour sizes
inline constexpr double kMaxLevelSetHorizonS = 600.0;

// game.altitude_ft.
const OptionTable<GameRequest>& GameTable();
// A player's aircraft: constant velocity reads weight_lb, wing_area_ft2, pilot_load_limit;
// variable velocity also the thrust law, drag polar, lift fit and Mach limit.
const OptionTable<AircraftParameters>& AircraftTable(VelocityModel model);
// The aircraft fields only the variable-velocity model reads.
std::vector<std::string> VariableVelocityAircraftNames();
// game.target.contour_model.
const OptionTable<PkContourModel>& ContourModelTable();
// integration: rtol, sample_spacing_s, max_steps, and horizon_s when the kind has its own
// horizon (trajectories).
const OptionTable<BackwardOptions>& IntegrationTable(bool with_horizon);
// search: the ν range (ν < 0 for constant velocity, either sign for variable velocity),
// samples, dwell and horizon.
const OptionTable<DispersalOptions>& SearchTable(VelocityModel model);
// search's defaults: core DispersalOptions, or VvDispersalOptions' ν search with its
// singular-arc method's dwell settings.
DispersalOptions SearchDefaults(VelocityModel model);
// band: bins, horizon_s and, constant velocity only, singular_family_samples.
const OptionTable<BandRequest>& BandTable(VelocityModel model);
// endpoints: forward_check_s.
const OptionTable<EndPointOptions>& EndpointsTable();
// trajectories: stop.q_crossing, and stop.box.
const OptionTable<TrajectoriesRequest>& StopTable();
const OptionTable<PqBox>& BoxTable();
// The level-set computation: horizon_s; scheme.*; convergence.*.
const OptionTable<CaptureComputationRequest>& ComputationTable();
const OptionTable<CaptureComputationRequest>& SchemeTable();
const OptionTable<CaptureComputationRequest>& ConvergenceTable();
// capture_region: output.*.
const OptionTable<CaptureRegionRequest>& OutputTable();
// simulate: strategies.*; horizon_s, step_s, sample_spacing_s; start.*.
const OptionTable<capture::EngagementOptions>& StrategiesTable();
const OptionTable<capture::EngagementOptions>& EngagementTable();
const OptionTable<capture::EBodyState>& StartTable();

// The contract's defaults of a level-set computation for `model` (grid, scheme, horizon
// 30 s, convergence zero_level_set over 2 s; for variable velocity VvCaptureGridSpec's 5-D
// budget, with the speed axes left to the validation, which knows the aircraft).
CaptureComputationRequest DefaultCaptureComputation(VelocityModel model);

}  // namespace pkbarrier::api::options

#endif  // PKBARRIER_API_SRC_OPTION_TABLES_H_
