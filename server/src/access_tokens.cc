#include "access_tokens.h"

#include <arpa/inet.h>

#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include "pkbarrier/api/digest.h"

namespace pkbarrier::server {
namespace {

constexpr std::size_t kOwnerHexDigits = 12;

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

// The blank-separated fields of `line`.
std::vector<std::string_view> Fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !IsBlank(line[i])) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

// Why `scopes` ("read,submit") is not a list of known scopes, or empty; fills *caller.
std::string ReadScopes(std::string_view scopes, Caller* caller) {
  std::size_t start = 0;
  while (start <= scopes.size()) {
    const std::size_t comma = std::min(scopes.find(',', start), scopes.size());
    const std::string_view scope = scopes.substr(start, comma - start);
    if (scope == "read") {
      caller->read = true;
    } else if (scope == "submit") {
      caller->submit = true;
    } else {
      // Not quoted: a line written the wrong way round has its token there.
      return "the first field is not a list of scopes (read and submit, comma-separated, then the token)";
    }
    start = comma + 1;
  }
  return "";
}

// Why `token` is not an acceptable token (never quoting it), or empty.
std::string CheckToken(std::string_view token) {
  if (token.size() < kMinTokenLength) {
    return "the token is shorter than " + std::to_string(kMinTokenLength) + " characters";
  }
  for (char c : token) {
    if (!std::isgraph(static_cast<unsigned char>(c))) return "the token has a character that is not visible ASCII";
  }
  return "";
}

}  // namespace

const char* ScopeToString(Scope scope) { return scope == Scope::kRead ? "read" : "submit"; }

api::Expected<AccessTokens, std::string> AccessTokens::Parse(std::string_view text, const std::string& source,
                                                             bool semicolons_separate) {
  AccessTokens out;
  std::set<std::string> digests;
  std::size_t line_number = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = start;
    while (end < text.size() && text[end] != '\n' && !(semicolons_separate && text[end] == ';')) ++end;
    const std::string_view line = Trim(text.substr(start, end - start));
    start = end + 1;
    ++line_number;
    if (line.empty() || line.front() == '#') continue;
    const auto fail = [&](const std::string& why) {
      return api::MakeUnexpected(source + " line " + std::to_string(line_number) + ": " + why);
    };
    const std::vector<std::string_view> fields = Fields(line);
    if (fields.size() != 2) return fail("expected `SCOPES TOKEN` (e.g. `read,submit` and the token), two fields");
    Entry entry;
    if (const std::string why = ReadScopes(fields[0], &entry.caller); !why.empty()) return fail(why);
    if (const std::string why = CheckToken(fields[1]); !why.empty()) return fail(why);
    entry.digest = api::Sha256Hex(fields[1]);
    entry.caller.owner = entry.digest.substr(0, kOwnerHexDigits);
    if (!digests.insert(entry.digest).second) return fail("the token is listed twice");
    out.tokens_.push_back(std::move(entry));
  }
  return out;
}

api::Expected<AccessTokens, std::string> AccessTokens::Load(const std::string& tokens_file,
                                                            const std::string& tokens_env) {
  AccessTokens out;
  if (!tokens_file.empty()) {
    std::ifstream in(tokens_file, std::ios::binary);
    std::ostringstream text;
    if (in) text << in.rdbuf();
    if (!in || in.bad()) return api::MakeUnexpected("--tokens-file " + tokens_file + ": cannot be read");
    auto parsed = Parse(text.str(), "--tokens-file " + tokens_file, false);
    if (!parsed) return parsed;
    out = std::move(parsed.value());
  }
  if (!tokens_env.empty()) {
    auto parsed = Parse(tokens_env, "PKB_TOKENS", true);
    if (!parsed) return parsed;
    for (Entry& e : parsed.value().tokens_) {
      for (const Entry& known : out.tokens_) {
        if (known.digest == e.digest) {
          return api::MakeUnexpected(std::string("PKB_TOKENS: a token is also in --tokens-file ") + tokens_file);
        }
      }
      out.tokens_.push_back(std::move(e));
    }
  }
  return out;
}

AccessTokens::Presented AccessTokens::Identify(std::string_view authorization) const {
  Presented out;
  const std::optional<std::string_view> token = BearerToken(authorization);
  out.token_given = token.has_value();
  if (token) out.caller = Find(*token);
  return out;
}

std::optional<Caller> AccessTokens::Find(std::string_view presented) const {
  const std::string digest = api::Sha256Hex(presented);
  const Entry* found = nullptr;
  // Every entry is compared, so that the time does not say which one matched.
  for (const Entry& e : tokens_) {
    if (api::ConstantTimeEquals(digest, e.digest)) found = &e;
  }
  if (found == nullptr) return std::nullopt;
  return found->caller;
}

std::optional<std::string_view> BearerToken(std::string_view authorization) {
  constexpr std::string_view kScheme = "bearer";
  authorization = Trim(authorization);
  if (authorization.size() <= kScheme.size() || !IsBlank(authorization[kScheme.size()])) return std::nullopt;
  for (std::size_t i = 0; i < kScheme.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(authorization[i])) != kScheme[i]) return std::nullopt;
  }
  const std::string_view token = Trim(authorization.substr(kScheme.size()));
  if (token.empty() || Fields(token).size() != 1) return std::nullopt;
  return token;
}

bool IsLoopbackHost(const std::string& host) {
  if (host == "localhost") return true;
  in_addr v4{};
  if (::inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  if (::inet_pton(AF_INET6, host.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6);
  return false;
}

}  // namespace pkbarrier::server
