// SHA-256 and base64 from OpenSSL's libcrypto (Debian libssl-dev; docs/DEPENDENCIES.md
// says why): the content hash of results and the base64 encoding of value grids.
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

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_DIGEST_H_
