// SHA-256 and base64 through OpenSSL's EVP interface, CRYPTO_memcmp (digest.h).
#include "pkbarrier/api/digest.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace pkbarrier::api {

std::string Sha256Hex(std::string_view data) {
  const std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1 ||
      EVP_DigestUpdate(ctx.get(), data.data(), data.size()) != 1 ||
      EVP_DigestFinal_ex(ctx.get(), digest, &length) != 1) {
    throw std::runtime_error("OpenSSL SHA-256 failed");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex(2 * length, '0');
  for (unsigned int i = 0; i < length; ++i) {
    hex[2 * i] = kHex[digest[i] >> 4];
    hex[2 * i + 1] = kHex[digest[i] & 15u];
  }
  return hex;
}

std::string Base64(const unsigned char* data, std::size_t size) {
  // EVP_EncodeBlock writes 4 characters per started 3 bytes and a terminating NUL; it takes
  // an int length, so encode in chunks of a multiple of 3 bytes.
  constexpr std::size_t kChunk = 3 * (1u << 20);
  std::string out;
  out.reserve((size + 2) / 3 * 4 + 1);
  std::string buffer(4 * (kChunk / 3) + 1, '\0');
  for (std::size_t offset = 0; offset < size; offset += kChunk) {
    const std::size_t n = std::min(kChunk, size - offset);
    const int written = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(buffer.data()), data + offset, static_cast<int>(n));
    out.append(buffer.data(), static_cast<std::size_t>(written));
  }
  return out;
}

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;  // the length of a digest is no secret
  return a.empty() || CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

}  // namespace pkbarrier::api
