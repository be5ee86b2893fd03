#include "pkbarrier/status.h"

namespace pkbarrier {

const char* StatusToString(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kNoSolution: return "no_solution";
    case Status::kOutOfDomain: return "out_of_domain";
    case Status::kSolverFailure: return "solver_failure";
    case Status::kCancelled: return "cancelled";
  }
  return "unknown";
}

bool StringToStatus(const std::string& name, Status* status) {
  for (Status s : {Status::kOk, Status::kNoSolution, Status::kOutOfDomain, Status::kSolverFailure,
                   Status::kCancelled}) {
    if (name == StatusToString(s)) {
      *status = s;
      return true;
    }
  }
  return false;
}

}  // namespace pkbarrier
