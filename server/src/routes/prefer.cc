#include "routes/prefer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace pkbarrier::server {
namespace {

std::string Trim(const std::string& s) {
  const std::size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// Splits `s` at `sep` outside quoted strings.
std::vector<std::string> SplitOutsideQuotes(const std::string& s, char sep) {
  std::vector<std::string> parts(1);
  bool quoted = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quoted && c == '\\' && i + 1 < s.size()) {
      parts.back() += c;
      parts.back() += s[++i];
      continue;
    }
    if (c == '"') quoted = !quoted;
    if (c == sep && !quoted) {
      parts.emplace_back();
    } else {
      parts.back() += c;
    }
  }
  return parts;
}

// A word: a token as it is, or a quoted-string without its quotes and escapes.
std::string Unquote(const std::string& word) {
  if (word.size() < 2 || word.front() != '"' || word.back() != '"') return word;
  std::string out;
  for (std::size_t i = 1; i + 1 < word.size(); ++i) {
    if (word[i] == '\\' && i + 2 < word.size()) ++i;
    out += word[i];
  }
  return out;
}

}  // namespace

std::map<std::string, std::string> ParsePreferences(const std::vector<std::string>& fields) {
  std::map<std::string, std::string> preferences;
  for (const std::string& field : fields) {
    for (const std::string& preference : SplitOutsideQuotes(field, ',')) {
      const std::string head = Trim(SplitOutsideQuotes(preference, ';').front());
      const std::size_t eq = head.find('=');
      std::string token = Trim(head.substr(0, eq));
      if (token.empty()) continue;
      std::transform(token.begin(), token.end(), token.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      const std::string value = eq == std::string::npos ? "" : Unquote(Trim(head.substr(eq + 1)));
      preferences.emplace(token, value);  // the first of a repeated preference counts
    }
  }
  return preferences;
}

std::optional<WaitPreference> PreferredWait(const std::vector<std::string>& fields, double max_s) {
  const auto preferences = ParsePreferences(fields);
  const auto it = preferences.find("wait");
  if (it == preferences.end()) return std::nullopt;
  const std::string& v = it->second;
  const bool number = !v.empty() && v.size() <= 20 && std::isdigit(static_cast<unsigned char>(v.front())) &&
                      std::all_of(v.begin(), v.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) || c == '.'; }) &&
                      std::count(v.begin(), v.end(), '.') <= 1 && v.back() != '.';
  if (!number) return std::nullopt;
  WaitPreference wait;
  wait.seconds = std::min(std::strtod(v.c_str(), nullptr), max_s);
  std::ostringstream applied;
  applied << "wait=" << wait.seconds;
  wait.applied = applied.str();
  return wait;
}

}  // namespace pkbarrier::server
