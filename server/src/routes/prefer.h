// The Prefer request header (RFC 7240) and the one preference the service honours,
// `wait` (§4.3: how long the client will wait for a synchronous answer).
//
// Prefer = 1#preference; preference = token [ BWS "=" BWS word ] *( OWS ";" [ OWS
// parameter ] ); word = token / quoted-string. Tokens are case-insensitive, values may be
// quoted, several Prefer fields combine, and of a preference given twice the first counts
// (§2). A preference the service does not know, or a wait that is not a number of
// seconds, is ignored, as RFC 7240 asks.
//
// Pure functions: safe from any thread.
#ifndef PKBARRIER_SERVER_ROUTES_PREFER_H_
#define PKBARRIER_SERVER_ROUTES_PREFER_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace pkbarrier::server {

// The preferences of the Prefer field values `fields` (in order): lower-case token →
// value (unquoted; empty when none). Parameters are dropped.
std::map<std::string, std::string> ParsePreferences(const std::vector<std::string>& fields);

struct WaitPreference {
  double seconds = 0.0;       // capped at `max_s`
  std::string applied;        // for Preference-Applied: "wait=N" with N the capped seconds
};

// The wait preference of `fields`, capped at `max_s`; nullopt when absent or not a
// non-negative number of seconds (delta-seconds; a decimal fraction is accepted too).
std::optional<WaitPreference> PreferredWait(const std::vector<std::string>& fields, double max_s);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_ROUTES_PREFER_H_
