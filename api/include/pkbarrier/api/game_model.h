// The one model axis: a resolved game behind one interface, with a constant-velocity
// (constant_velocity_model.cc) and a variable-velocity (variable_velocity_model.cc)
// implementation. Validation builds one per request (readers::ResolveGame, counted by
// GameResolutionCount) and everything after it asks this interface, never the model name.
// Implemented in api/src (constant_velocity_model.cc, variable_velocity_model.cc); callers
// outside api/ hold one through ResolvedAnalysis::model(). Immutable after construction:
// thread-safe to share.
#ifndef PKBARRIER_API_GAME_MODEL_H_
#define PKBARRIER_API_GAME_MODEL_H_

#include <memory>
#include <optional>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "pkbarrier/aircraft.h"
#include "pkbarrier/capture/capture_region.h"
#include "pkbarrier/capture/capture_target.h"
#include "pkbarrier/capture/engagement.h"
#include "pkbarrier/game.h"
#include "pkbarrier/levelset/level_set_solver.h"
#include "pkbarrier/run_context.h"
#include "pkbarrier/status.h"
#include "pkbarrier/api/cost.h"
#include "pkbarrier/api/intermediates.h"
#include "pkbarrier/api/request.h"
#include "pkbarrier/api/violation.h"

namespace pkbarrier::api {

// What a kind's runner reports: the document's status and message (written by the caller),
// and whether the runtime guard ended it (cost.h RunLimits; the document is then incomplete).
struct Outcome {
  Outcome() = default;
  Outcome(Status s, std::string m) : status(s), message(std::move(m)) {}
  // A run the guard ended: what passed the budget (the status and message are not reported).
  static Outcome Over(OverBudget over) {
    Outcome o(Status::kSolverFailure, "over budget: " + over.Detail());
    o.over_budget = std::move(over);
    return o;
  }

  Status status = Status::kOk;
  std::string message;
  std::optional<OverBudget> over_budget;
};

// The value function of a level-set computation, whichever the model: the 3-D region the
// outputs read (for variable velocity the slice of the 5-D function at the start speeds)
// and the model's own additions to the document.
class ValueFunctionView {
 public:
  virtual ~ValueFunctionView() = default;
  virtual const levelset::LevelSetSummary& summary() const = 0;
  // The 3-D region; null when the solve did not finish (summary().status != kOk, except
  // for a finished constant-velocity solve, which always has its grid).
  virtual const capture::CaptureRegion* region() const = 0;
  // The core object behind the view (the model's own type).
  virtual const ValueFunctionIntermediate& intermediate() const = 0;
  // The values of the whole grid in the layout the document states.
  virtual const std::vector<double>& all_values() const = 0;
  // The model's fields of a capture_region document: the variable-velocity grid's speed
  // axes and layout, the slice's speeds and the 5-D capture volume; nothing for the
  // constant-velocity game.
  virtual void AddModelFields(nlohmann::json* out) const = 0;
};

enum class Player { kPursuer, kEvader };

class GameModel {
 public:
  virtual ~GameModel() = default;

  virtual VelocityModel velocity_model() const = 0;
  // The player's aircraft model at the game's altitude (its speed domain, thrust, drag).
  virtual const AircraftModel& aircraft(Player player) const = 0;
  // The CV game at the request's speeds: the game itself (constant velocity), or the VV game
  // frozen at its end speeds, whose end points are the VV end points (TerminalCvGame).
  virtual const CvGame& terminal_game() const = 0;

  // The document's "game" block for a request of `kind` (the level-set kinds describe the
  // game at the start speeds, the others the resolved game), and the model's own top-level
  // fields (variable velocity: "model").
  virtual nlohmann::json GameJson(AnalysisKind kind, const GameRequest& game) const = 0;
  virtual void AddModelFields(nlohmann::json* document) const = 0;

  // The kinds whose method depends on the model. Each writes its payload into *out; the
  // dispersal intermediate comes from `given` when set and goes to `*produced` (may be null).
  // Trajectories are held to `limits` (their CVODE steps and the document's size).
  virtual Outcome Trajectories(const AnalysisRequest& r, const RunLimits& limits, const RunContext& run,
                               nlohmann::json* out) const = 0;
  virtual Outcome Dispersal(const AnalysisRequest& r, const RunContext& run, const AnalysisIntermediates& given,
                            AnalysisIntermediates* produced, nlohmann::json* out) const = 0;
  virtual Outcome Partition(const AnalysisRequest& r, const RunContext& run, const AnalysisIntermediates& given,
                            AnalysisIntermediates* produced, nlohmann::json* out) const = 0;
  // The value function of `computation` (from given.value_function when set; what was used
  // goes to produced->value_function), and an engagement under `options` from `start`
  // (`values` is null when no strategy is optimal).
  virtual std::unique_ptr<ValueFunctionView> ValueFunction(const GameRequest& game,
                                                           const CaptureComputationRequest& computation,
                                                           const RunContext& run, const AnalysisIntermediates& given,
                                                           AnalysisIntermediates* produced) const = 0;
  virtual capture::EngagementResult Engage(const GameRequest& game, const capture::CaptureTarget& target,
                                           const ValueFunctionView* values, const capture::EBodyState& start,
                                           const capture::EngagementOptions& options,
                                           const RunContext& run) const = 0;

  // The model's additions to a simulate document's trajectory (variable velocity: the speeds).
  virtual void AddEngagementFields(const capture::EngagementResult& e, nlohmann::json* trajectory) const = 0;

  // The model's checks of a request whose fields all passed (variable velocity: each
  // band.end_speeds pair makes a valid game, core's check).
  virtual std::vector<Violation> CheckRequest(const AnalysisRequest& r) const = 0;

  // The level-set solver's rate Σ_d max α_d/Δx_d on `computation`'s grid for this model's
  // Hamiltonian (LevelSetRate below): the cost model (cost.h) predicts horizon · rate / cfl
  // time steps, the solver's own step rule (Δτ = cfl / rate) with its global dissipation,
  // an upper bound of the local dissipation's.
  virtual double LevelSetRate(const CaptureComputationRequest& computation) const = 0;

  // The same game with other start speeds (the level-set kinds' speeds are coordinates of
  // the variable-velocity value function): the aircraft are not resolved again.
  virtual std::shared_ptr<const GameModel> WithSpeeds(const GameRequest& game) const = 0;
};

// The game model of `game.model` (the one place the choice is made): `pursuer` and `evader`
// are the players' aircraft models, built once by the validation (readers::ResolveGame).
// Counts one resolution (CountGameResolution). Throws InternalError when core's checks of
// the resolved game fail.
std::shared_ptr<const GameModel> MakeGameModel(const GameRequest& game, AircraftModel pursuer, AircraftModel evader);
// The implementations' constructors (constant_velocity_model.cc, variable_velocity_model.cc).
std::shared_ptr<const GameModel> MakeConstantVelocityModel(const GameRequest& game, AircraftModel pursuer,
                                                          AircraftModel evader);
std::shared_ptr<const GameModel> MakeVariableVelocityModel(const GameRequest& game, AircraftModel pursuer,
                                                          AircraftModel evader);

void CountGameResolution();  // GameResolutionCount() + 1

// Σ_d max_x α_d(x) / Δx_d over the nodes of `grid` for the games of this project, whose
// dissipation bounds grow with |X| and |Y| and depend on the other axes (ψ, the speeds) in
// any way: the X and Y axes (x_axis, y_axis) are read at their node farthest from 0, every
// node of the other axes is visited (at most 4,000,000 / (X nodes · Y nodes) points).
double LevelSetRate(const levelset::Hamiltonian& hamiltonian, const levelset::Grid& grid, int x_axis, int y_axis);

// The level-set pieces of a computation, model-independent: the terminal set (pk contour
// with δ and the scheme's angle scale, or the circle) and the solver options.
capture::CaptureTarget ResolveCaptureTarget(const GameRequest& game, const CaptureComputationRequest& computation);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_GAME_MODEL_H_
