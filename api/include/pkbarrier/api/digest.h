// SHA-256 and base64 from OpenSSL's libcrypto (Debian libssl-dev; docs/DEPENDENCIES.md
// says why): the content hash of results, the base64 encoding of value grids, and the
// constant-time comparison of the service's access-token digests.
// Reentrant: every call uses its own digest context.
#ifndef PKBARRIER_API_DIGEST_H_
#define PKBARRIER_API_DIGEST_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace pkbarrier::api {

// Lower-case hex SHA-256 digest (64 characters) of `data` (FIPS 180-4).
std::string Sha256Hex(std::string_view data);
// RFC 4648 base64 (with padding, no line breaks) of `size` bytes.
std::string Base64(const unsigned char* data, std::size_t size);
// Whether `a` and `b` hold the same bytes, in a time that depends on their lengths only,
// never on where they differ (OpenSSL's CRYPTO_memcmp): for secrets, e.g. the SHA-256
// digests of a presented and a configured access token. Different lengths: false.
bool ConstantTimeEquals(std::string_view a, std::string_view b);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_DIGEST_H_
