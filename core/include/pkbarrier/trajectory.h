// The vocabulary of a backward trajectory, one for both games: what happens along it
// (EventKind), why it stops (Termination), and the trajectory itself — its points, events
// and summary — as one template over the model's state, costate and own fields (thesis
// ch. V for the CV game, ch. VI for the VV game; SPEC §4, §5).
//
// The CV integrator (backward.h) and the VV integrator (vv/backward.h) fill these types;
// their aliases Trajectory / VvTrajectory (and …Point, …Event) are what callers name. A
// kind that one model cannot meet simply never occurs in its trajectories (the CV game has
// no bound-leaving events and no speed range).
//
// Time runs from t_f = 0 down to negative t; units are ft, rad, s (and ft/s for speeds).
// Plain values: cheap to move, thread-safe to share once filled.
#ifndef PKBARRIER_TRAJECTORY_H_
#define PKBARRIER_TRAJECTORY_H_

#include <string>
#include <vector>

#include "pkbarrier/status.h"

namespace pkbarrier {

// What happened at a located event (a CVODE root, or a planned singular-arc transition).
enum class EventKind {
  kPursuerSwitch,        // P's bang-bang switch between bounds (CV: λ3 = 0, 5-5)
  kEvaderSwitch,         // E's (CV: λ4 = 0, 5-6)
  kPursuerLeavesBound,   // VV: a bound to the interior root of H_u = 0
  kPursuerReachesBound,  // VV: the interior root reaches ±u_max(V)
  kEvaderLeavesBound,
  kEvaderReachesBound,
  kPursuerCornerSpeed,   // VV: x5 crosses the corner speed (u_max(V) has a kink)
  kEvaderCornerSpeed,
  kQCrossing,            // q = 0
  kLambda3Maximum,       // λ̇3 = 0 with λ3 at a maximum in backward time (the tangency search)
  kLambda3Minimum,       // λ̇3 = 0 with λ3 at a minimum in backward time
  kSingularArcEnter,     // a planned singular arc u_p = 0 begins (5-11)
  kSingularArcExit,
};
// The names the result documents print ("pursuer_switch", "q_crossing", …).
const char* EventKindToString(EventKind kind);

// Why the integration stopped.
enum class Termination {
  kHorizon,          // reached t = −horizon_s
  kQCrossing,        // reached the requested q = 0 crossing
  kLambda3Maximum,   // reached the requested maximum of λ3
  kLeftBox,          // (p, q) left the domain box (status kOutOfDomain)
  kSpeedOutOfRange,  // VV: a speed left (min speed, max_mach · a] (status kOutOfDomain)
  kSolverFailure,
  kCancelled,
};
// The names the result documents print ("horizon", "left_box", …).
const char* TerminationToString(Termination termination);

// One point of a trajectory. `Model` holds what only one model reports (the CV controls
// u_p, u_e; the VV controls with their arcs and the Mach numbers): its fields read as the
// point's own.
template <class StateT, class CostateT, class Model>
struct BasicTrajectoryPoint : Model {
  using StateType = StateT;
  using CostateType = CostateT;

  double t_s = 0.0;  // ≤ 0
  StateT x;
  CostateT lambda;
  double p_ft = 0.0, q_ft = 0.0;      // E-body position (target.h)
  double relative_heading_rad = 0.0;  // wrapped x3 − x4
  double hamiltonian = 0.0;           // H = λᵀ f at the controls of the arc reaching this point
};

template <class Point>
struct BasicTrajectoryEvent {
  EventKind kind = EventKind::kPursuerSwitch;
  Point point;
  int crossing_index = 0;  // kQCrossing / kLambda3Maximum: 1 for the first one
};

// The summary fields a model adds to nothing (the CV trajectory).
struct NoTrajectoryExtras {};

// A backward trajectory from t_f. `Extras` holds the summary fields only one model reports
// (VV: the interior-control residual and the speed ranges).
template <class Point, class Extras = NoTrajectoryExtras>
struct BasicTrajectory : Extras {
  using PointType = Point;
  using Event = BasicTrajectoryEvent<Point>;

  Status status = Status::kOk;
  Termination termination = Termination::kHorizon;
  std::string message;
  std::vector<Point> samples;  // t_f first, decreasing t, final point last
  std::vector<Event> events;   // in the order met (decreasing t)
  double max_abs_hamiltonian = 0.0;  // over samples and events
  double max_abs_rotation_invariant = 0.0;
  long steps = 0;  // CVODE one-step calls, all segments (internal steps + root returns)

  const Point& final_point() const { return samples.back(); }
  // The k-th q = 0 crossing (1-based), or nullptr.
  const Event* QCrossing(int k) const {
    for (const Event& e : events) {
      if (e.kind == EventKind::kQCrossing && e.crossing_index == k) return &e;
    }
    return nullptr;
  }
  // The first q = 0 crossing with t < t_s (s, ≤ 0: −t_s is how long before t_f), or nullptr.
  const Event* FirstQCrossingBefore(double t_s) const {
    for (const Event& e : events) {
      if (e.kind == EventKind::kQCrossing && e.point.t_s < t_s) return &e;
    }
    return nullptr;
  }
};

}  // namespace pkbarrier

#endif  // PKBARRIER_TRAJECTORY_H_
