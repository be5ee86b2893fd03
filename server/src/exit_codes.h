// Process exit codes of the pkbarrier executable (documented in `pkbarrier help`).
#ifndef PKBARRIER_SERVER_EXIT_CODES_H_
#define PKBARRIER_SERVER_EXIT_CODES_H_

namespace pkbarrier::cli {

inline constexpr int kExitOk = 0;            // the analysis ran and its status is "ok"
inline constexpr int kExitNotOk = 1;         // the analysis ran; status != "ok" (result printed)
inline constexpr int kExitBadInput = 2;      // unreadable, malformed or invalid request; bad usage
inline constexpr int kExitInternalError = 3; // a bug in pkbarrier

}  // namespace pkbarrier::cli

#endif  // PKBARRIER_SERVER_EXIT_CODES_H_
