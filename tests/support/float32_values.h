// The document's level-set value grid decoded for the tests: its `values` member
// ({encoding base64_float32_le, count, data}) as the floats it holds, by RFC 4648 base64
// (with padding) and little-endian float32. Throws std::runtime_error on another encoding,
// on text that is not base64, or on a byte count that is not whole floats. Header-only.
#ifndef PKBARRIER_TESTS_SUPPORT_FLOAT32_VALUES_H_
#define PKBARRIER_TESTS_SUPPORT_FLOAT32_VALUES_H_

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pkbarrier::testing {

// The document's `values` ({encoding base64_float32_le, count, data}) as floats.
inline std::vector<float> DecodeFloat32Values(const nlohmann::json& values) {
  if (values.at("encoding") != "base64_float32_le") throw std::runtime_error("not base64_float32_le");
  const std::string data = values.at("data").get<std::string>();
  static const std::string kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<unsigned char> bytes;
  std::uint32_t buffer = 0;
  int bits = 0;
  for (char ch : data) {
    if (ch == '=') break;
    const std::size_t k = kAlphabet.find(ch);
    if (k == std::string::npos) throw std::runtime_error("not base64");
    buffer = (buffer << 6) | static_cast<std::uint32_t>(k);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      bytes.push_back(static_cast<unsigned char>((buffer >> bits) & 0xff));
    }
  }
  if (bytes.size() % 4 != 0) throw std::runtime_error("not whole float32 values");
  std::vector<float> out(bytes.size() / 4);
  for (std::size_t i = 0; i < out.size(); ++i) {
    std::uint32_t u = 0;
    for (int b = 0; b < 4; ++b) u |= static_cast<std::uint32_t>(bytes[i * 4 + static_cast<std::size_t>(b)]) << (8 * b);
    std::memcpy(&out[i], &u, 4);
  }
  return out;
}

}  // namespace pkbarrier::testing

#endif  // PKBARRIER_TESTS_SUPPORT_FLOAT32_VALUES_H_
