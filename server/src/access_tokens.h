// Who may do what (issue 13, "once it leaves loopback"): the bearer tokens of
// `pkbarrier serve`, their scopes, and the non-secret identity of each (its owner id).
//
// Tokens come from --tokens-file PATH (PKB_TOKENS_FILE) and/or the environment variable
// PKB_TOKENS, never from the command line: one token per line (PKB_TOKENS: lines separated
// by ';' or newlines) as `SCOPES TOKEN`, SCOPES comma-separated from `read` and `submit`;
// blank lines and lines starting with '#' are skipped. A token is at least 16 visible
// ASCII characters. Neither a token nor a line that may hold one is ever written to a log
// or an error message: errors name the source and the line number only.
//
// Scopes: read = GET of results, operations, batches, /metrics, /openapi.json; submit =
// POST of analyses and batches and :cancel. One does not imply the other.
//
// Only SHA-256 digests of the tokens are kept. Find() compares the presented token's digest
// with every configured one in constant time (api::ConstantTimeEquals), so the time it takes
// does not depend on which token matches or where a wrong one differs.
//
// Thread-safety: immutable once built; Find() may be called from any thread.
#ifndef PKBARRIER_SERVER_ACCESS_TOKENS_H_
#define PKBARRIER_SERVER_ACCESS_TOKENS_H_

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pkbarrier/api/expected.h"

namespace pkbarrier::server {

enum class Scope { kRead, kSubmit };
const char* ScopeToString(Scope scope);

// The shortest token accepted, characters.
inline constexpr std::size_t kMinTokenLength = 16;

// A configured token as the service knows it: its scopes and its owner id.
struct Caller {
  // The first 12 hex digits of the token's SHA-256: names the submitter of an operation
  // in the durable store; not a secret (the token cannot be recovered from it).
  std::string owner;
  bool read = false;
  bool submit = false;
  bool Has(Scope scope) const { return scope == Scope::kRead ? read : submit; }
};

class AccessTokens {
 public:
  AccessTokens() = default;  // none: every request is allowed, as without authentication

  // Reads `text` (the format above). `source` names it in errors ("--tokens-file PATH",
  // "PKB_TOKENS"); `semicolons_separate`: ';' ends a line too (PKB_TOKENS). The error:
  // "SOURCE line N: why" (a malformed line, an unknown scope, a short token, a token
  // listed twice).
  static api::Expected<AccessTokens, std::string> Parse(std::string_view text, const std::string& source,
                                                        bool semicolons_separate);
  // The tokens of the file `tokens_file` (none when empty) and of `tokens_env` (the value
  // of PKB_TOKENS, none when empty), together; the error says which line of which source
  // is wrong, or that the file cannot be read.
  static api::Expected<AccessTokens, std::string> Load(const std::string& tokens_file, const std::string& tokens_env);

  bool empty() const { return tokens_.empty(); }
  std::size_t size() const { return tokens_.size(); }
  // The caller whose token `presented` is, or nullopt for an unknown token.
  std::optional<Caller> Find(std::string_view presented) const;
  // Who an `Authorization` field value names: whether it carries a bearer token at all,
  // and the caller of that token (nullopt: an unknown one). The one reading of the field
  // that the access check and the owner of a submission share.
  struct Presented {
    bool token_given = false;
    std::optional<Caller> caller;
  };
  Presented Identify(std::string_view authorization) const;

 private:
  struct Entry {
    std::string digest;  // hex SHA-256 of the token
    Caller caller;
  };
  std::vector<Entry> tokens_;
};

// The token of an `Authorization: Bearer TOKEN` field value (RFC 6750 §2.1; the scheme is
// case-insensitive), or nullopt when `authorization` is not one.
std::optional<std::string_view> BearerToken(std::string_view authorization);

// Whether binding `host` listens on loopback only: 127.0.0.0/8, ::1 or "localhost".
// Anything else (0.0.0.0, ::, another address or host name) may be reached from other hosts.
bool IsLoopbackHost(const std::string& host);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_ACCESS_TOKENS_H_
