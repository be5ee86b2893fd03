// The readers of the request's parts (validation.cc calls them in order): each reads one
// object into the request, reporting every violation with its field and rule. Internal to
// pkbarrier::api; api/README.md lists the rules.
#ifndef PKBARRIER_API_SRC_READERS_H_
#define PKBARRIER_API_SRC_READERS_H_

#include <optional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "pkbarrier/api/game_model.h"
#include "pkbarrier/api/request.h"
#include "request_reader.h"

namespace pkbarrier::api::readers {

// How far the game was read: the players' own fields (speed, turn limit, aircraft) and the
// altitude decide whether a player's aircraft can be resolved; `all` is the whole game.
struct GameReadState {
  bool altitude_ok = false;
  bool pursuer_ok = false, evader_ok = false;
  bool all = false;
};

// game (kind_known: `kind` was read; the model's kind restrictions are checked only then).
GameReadState ReadGame(request_reader::Object& top, AnalysisKind kind, bool kind_known, GameRequest* game);

// Each aircraft's speed domain [MinSpeed, MaxSpeed] at the game's altitude, ft/s.
struct SpeedDomains {
  double pursuer_min = 0.0, pursuer_max = 0.0, evader_min = 0.0, evader_max = 0.0;
};

struct GameResolution {
  std::shared_ptr<const GameModel> model;  // null when the game is not usable (violations say why)
  std::optional<SpeedDomains> domains;      // known whenever both aircraft models could be built
};

// The one resolution of the game: each player's aircraft model, built once; the rules that
// need it (each player's speed within its aircraft's speed domain; `kind` words the
// speed's meaning), then the game model itself (game_model.h) with core's checks.
// `doc` is the request document (a violation quotes the value as given).
GameResolution ResolveGame(request_reader::Checker& c, const nlohmann::json& doc, const GameRequest& game,
                           const GameReadState& state, AnalysisKind kind, bool kind_known);

// integration (kinds trajectories, dispersal, partition; endpoints and the level-set kinds
// reject it), with the sample-spacing rule against the longest horizon it is used with.
void ReadIntegration(request_reader::Object& top, AnalysisKind kind, bool kind_known, BackwardOptions* in);
void CheckSampleSpacing(request_reader::Checker& c, const nlohmann::json& top, double spacing, double horizon_s,
                        const std::string& horizon_name);

// Every kind-specific top-level key, of any kind (for "not used by kind" notes).
std::set<std::string> KindKeys();

// The kinds. `domains` is null when the speed domains are unknown, and game_ok false when
// the game has violations (rules that need them are then skipped: the game's violations
// say why).
void ReadEndpoints(request_reader::Object& top, const GameRequest& game, bool game_ok, EndpointsRequest* r);
void ReadTrajectories(request_reader::Object& top, const nlohmann::json& doc, const BackwardOptions& in,
                      TrajectoriesRequest* r);
void ReadSearch(request_reader::Object& top, VelocityModel model, DispersalOptions* s);
void ReadBand(request_reader::Object& top, const GameRequest& game, const SpeedDomains* domains, BandRequest* b);
void ReadCaptureRegion(request_reader::Object& top, const GameRequest& game, const SpeedDomains* domains, bool game_ok,
                       CaptureRegionRequest* r);
void ReadSimulate(request_reader::Object& top, const GameRequest& game, const SpeedDomains* domains, bool game_ok,
                  SimulateRequest* r);

// The top-level keys the level-set kinds read (for the "not used by kind" notes of other kinds).
inline const char* const kCaptureRegionKeys[] = {"grid", "scheme", "horizon_s", "convergence", "probe", "slices", "output"};
inline const char* const kSimulateKeys[] = {"start", "strategies", "capture_region", "horizon_s", "step_s",
                                            "sample_spacing_s"};

}  // namespace pkbarrier::api::readers

#endif  // PKBARRIER_API_SRC_READERS_H_
