// Process exit codes of the pkbarrier executable (documented in `pkbarrier help`).
#ifndef PKBARRIER_SERVER_EXIT_CODES_H_
#define PKBARRIER_SERVER_EXIT_CODES_H_

namespace pkbarrier::cli {

inline constexpr int kExitOk = 0;            // the analysis ran and its status is "ok"
inline constexpr int kExitNotOk = 1;         // the analysis ran; status != "ok" (result printed)
inline constexpr int kExitBadInput = 2;      // unreadable, malformed or invalid request; bad usage
inline constexpr int kExitInternalError = 3; // a bug in pkbarrier
inline constexpr int kExitCannotListen = 4;  // serve: the address could not be bound (in use)
inline constexpr int kExitStoreUnavailable = 5;  // serve: the data directory cannot be opened or written
inline constexpr int kExitRedisUnreachable = 6;  // serve/worker: --store names a Redis that does not answer
inline constexpr int kExitRedisAuth = 7;         // serve/worker: Redis refused --store's user or password

// The exit codes as `pkbarrier help` and `pkbarrier analyze --help` describe them.
inline constexpr char kExitCodes[] =
    "exit codes of analyze:\n"
    "  0  the analysis ran and its status is \"ok\"\n"
    "  1  the analysis ran but its status is not \"ok\" (the result, with status and message,\n"
    "     is still printed)\n"
    "  2  bad input: unreadable file, malformed JSON or an invalid request (one line per\n"
    "     violation on stderr, an RFC 9457 problem document on stdout), a request over its\n"
    "     budget (--max-result-mb, --max-memory-mb, --max-work-s: the over-budget problem\n"
    "     document on stdout), or bad usage\n"
    "  3  internal error (a bug in pkbarrier)\n";

// The exit codes of `pkbarrier serve`, as `pkbarrier help` and `serve --help` describe them.
inline constexpr char kServeExitCodes[] =
    "exit codes of serve:\n"
    "  0  stopped by SIGTERM/SIGINT after draining\n"
    "  2  bad usage: an unknown flag or a value out of its range; a --tokens-file that cannot\n"
    "     be read or a bad line in it or in PKB_TOKENS (the line number is on stderr); or a\n"
    "     --host other hosts may reach without tokens or --insecure\n"
    "  4  the address could not be bound: another process listens on the port (or the\n"
    "     address is not this host's, or the port needs privileges); the reason is on stderr\n"
    "  5  the data directory (--data-dir) cannot be created, opened or written, or its\n"
    "     database is not pkbarrier's; the reason is on stderr\n"
    "  6  (serve, worker) the Redis of --store cannot be reached at startup\n"
    "  7  (serve, worker) Redis refused the user or password of --store\n";

}  // namespace pkbarrier::cli

#endif  // PKBARRIER_SERVER_EXIT_CODES_H_
