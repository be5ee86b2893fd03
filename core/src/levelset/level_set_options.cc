#include "pkbarrier/levelset/level_set_solver.h"

#include <cmath>
#include <sstream>
#include <string>

namespace pkbarrier::levelset {

const char* ConvergenceCriterionToString(ConvergenceCriterion c) {
  switch (c) {
    case ConvergenceCriterion::kNone: return "none";
    case ConvergenceCriterion::kValueChange: return "value_change";
    case ConvergenceCriterion::kZeroLevelSet: return "zero_level_set";
  }
  return "unknown";
}

bool StringToConvergenceCriterion(const std::string& name, ConvergenceCriterion* c) {
  for (ConvergenceCriterion v : {ConvergenceCriterion::kNone, ConvergenceCriterion::kValueChange,
                                 ConvergenceCriterion::kZeroLevelSet}) {
    if (name == ConvergenceCriterionToString(v)) {
      *c = v;
      return true;
    }
  }
  return false;
}

const char* TerminationToString(Termination t) {
  switch (t) {
    case Termination::kHorizon: return "horizon";
    case Termination::kConverged: return "converged";
    case Termination::kCancelled: return "cancelled";
    case Termination::kCflFailure: return "cfl_failure";
  }
  return "unknown";
}

bool StringToTermination(const std::string& name, Termination* t) {
  for (Termination v : {Termination::kHorizon, Termination::kConverged, Termination::kCancelled,
                        Termination::kCflFailure}) {
    if (name == TerminationToString(v)) {
      *t = v;
      return true;
    }
  }
  return false;
}

bool LevelSetOptions::IsValid(std::string* error) const {
  std::ostringstream os;
  if (!(cfl > 0.0 && cfl <= 1.0)) {
    os << "cfl must be in (0, 1] (cfl = " << cfl << ")";
  } else if (!(std::isfinite(horizon) && horizon > 0.0)) {
    os << "horizon must be finite and > 0 (horizon = " << horizon << ")";
  } else if (!(std::isfinite(convergence_window) && convergence_window > 0.0)) {
    os << "convergence_window must be finite and > 0 (convergence_window = " << convergence_window << ")";
  } else if (!(convergence_tolerance >= 0.0)) {
    os << "convergence_tolerance must be >= 0 (convergence_tolerance = " << convergence_tolerance << ")";
  } else if (threads < 0) {
    os << "threads must be >= 0 (threads = " << threads << ")";
  } else if (max_steps < 1) {
    os << "max_steps must be >= 1 (max_steps = " << max_steps << ")";
  } else if (!(std::isfinite(max_step) && max_step >= 0.0)) {
    os << "max_step must be finite and >= 0 (max_step = " << max_step << ")";
  } else {
    return true;
  }
  if (error != nullptr) *error = os.str();
  return false;
}

}  // namespace pkbarrier::levelset
