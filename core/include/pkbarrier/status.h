// Outcome of a core computation. A numerical method that has no answer for a valid
// input (no root, no singular arc, a trajectory leaving the model's domain, a CVODE
// failure) reports it as a Status with a reason; it never throws and never returns a
// silently wrong point. Bad *arguments* (violated preconditions) throw
// std::invalid_argument instead.
#ifndef PKBARRIER_STATUS_H_
#define PKBARRIER_STATUS_H_

#include <string>

namespace pkbarrier {

enum class Status {
  kOk,             // the result is complete and every check passed
  kNoSolution,     // the method has no answer here (e.g. no singular arc exists)
  kOutOfDomain,    // a state or speed left the model's domain of validity
  kSolverFailure,  // CVODE or a root finder failed (message says which and why)
  kCancelled,      // the caller's CancellationToken fired
};

const char* StatusToString(Status status);
// Returns false (and leaves *status unchanged) for an unknown name.
bool StringToStatus(const std::string& name, Status* status);

}  // namespace pkbarrier

#endif  // PKBARRIER_STATUS_H_
