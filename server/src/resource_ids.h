// The ids of operations and batches. Operations survive a restart only with a data
// directory (--data-dir) and batches not at all, so an id says which run of the service
// made it: 12 hex digits of that run's start time (milliseconds since 1970, UTC) followed
// by 16 random hex digits (28 in all). A lookup that fails can then tell an id of this run (expired, or never
// made) from one of another run (not stored, or expired), and say which.
//
// Thread-safe: the run's start time is fixed at first use; ids draw on a per-thread
// random generator.
#ifndef PKBARRIER_SERVER_RESOURCE_IDS_H_
#define PKBARRIER_SERVER_RESOURCE_IDS_H_

#include <chrono>
#include <optional>
#include <string>

namespace pkbarrier::server {

// When this run started (the first call; AnalysisService's constructor makes it).
std::chrono::system_clock::time_point RunStart();
// A new id of this run.
std::string NewResourceId();
// The start of the run that made `id`, when it has the form of an id; nullopt otherwise.
std::optional<std::chrono::system_clock::time_point> RunStartOf(const std::string& id);
// Whether `id` has the form of an id made by another run than this one.
bool FromAnotherRun(const std::string& id);

// A random id of 16 lower-case hex digits (request ids).
std::string RandomId();

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_RESOURCE_IDS_H_
