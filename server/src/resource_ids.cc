#include "resource_ids.h"

#include <cstdint>
#include <random>

namespace pkbarrier::server {
namespace {

constexpr char kHex[] = "0123456789abcdef";
constexpr std::size_t kTimeDigits = 12, kRandomDigits = 16;

std::string Hex(std::uint64_t v, std::size_t digits) {
  std::string out(digits, '0');
  for (std::size_t i = 0; i < digits; ++i) out[digits - 1 - i] = kHex[(v >> (4 * i)) & 0xf];
  return out;
}

std::uint64_t Milliseconds(std::chrono::system_clock::time_point t) {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(t.time_since_epoch()).count());
}

std::uint64_t RandomBits() {
  thread_local std::mt19937_64 rng{std::random_device{}() ^
                                   static_cast<std::uint64_t>(
                                       std::chrono::steady_clock::now().time_since_epoch().count())};
  return rng();
}

}  // namespace

std::chrono::system_clock::time_point RunStart() {
  // Whole milliseconds: what an id can carry.
  static const std::chrono::system_clock::time_point start{std::chrono::milliseconds(Milliseconds(
      std::chrono::system_clock::now()))};
  return start;
}

std::string NewResourceId() { return Hex(Milliseconds(RunStart()), kTimeDigits) + Hex(RandomBits(), kRandomDigits); }

std::optional<std::chrono::system_clock::time_point> RunStartOf(const std::string& id) {
  if (id.size() != kTimeDigits + kRandomDigits) return std::nullopt;
  std::uint64_t ms = 0;
  for (std::size_t i = 0; i < id.size(); ++i) {
    const char c = id[i];
    const bool digit = c >= '0' && c <= '9', letter = c >= 'a' && c <= 'f';
    if (!digit && !letter) return std::nullopt;
    if (i < kTimeDigits) ms = ms * 16 + static_cast<std::uint64_t>(digit ? c - '0' : c - 'a' + 10);
  }
  return std::chrono::system_clock::time_point{std::chrono::milliseconds(ms)};
}

bool FromAnotherRun(const std::string& id) {
  const auto start = RunStartOf(id);
  return start && *start != RunStart();
}

std::string RandomId() { return Hex(RandomBits(), kRandomDigits); }

}  // namespace pkbarrier::server
