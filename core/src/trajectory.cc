#include "pkbarrier/trajectory.h"

namespace pkbarrier {

const char* EventKindToString(EventKind kind) {
  switch (kind) {
    case EventKind::kPursuerSwitch: return "pursuer_switch";
    case EventKind::kEvaderSwitch: return "evader_switch";
    case EventKind::kPursuerLeavesBound: return "pursuer_leaves_bound";
    case EventKind::kPursuerReachesBound: return "pursuer_reaches_bound";
    case EventKind::kEvaderLeavesBound: return "evader_leaves_bound";
    case EventKind::kEvaderReachesBound: return "evader_reaches_bound";
    case EventKind::kPursuerCornerSpeed: return "pursuer_corner_speed";
    case EventKind::kEvaderCornerSpeed: return "evader_corner_speed";
    case EventKind::kQCrossing: return "q_crossing";
    case EventKind::kLambda3Maximum: return "lambda3_maximum";
    case EventKind::kLambda3Minimum: return "lambda3_minimum";
    case EventKind::kSingularArcEnter: return "singular_arc_enter";
    case EventKind::kSingularArcExit: return "singular_arc_exit";
  }
  return "unknown";
}

const char* TerminationToString(Termination t) {
  switch (t) {
    case Termination::kHorizon: return "horizon";
    case Termination::kQCrossing: return "q_crossing";
    case Termination::kLambda3Maximum: return "lambda3_maximum";
    case Termination::kLeftBox: return "left_box";
    case Termination::kSpeedOutOfRange: return "speed_out_of_range";
    case Termination::kSolverFailure: return "solver_failure";
    case Termination::kCancelled: return "cancelled";
  }
  return "unknown";
}

}  // namespace pkbarrier
