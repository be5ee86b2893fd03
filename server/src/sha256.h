// SHA-256 (FIPS 180-4), self-contained: the content hash of results (cache key and
// /v1/results/{hash}). Reentrant, no global state.
#ifndef PKBARRIER_SERVER_SHA256_H_
#define PKBARRIER_SERVER_SHA256_H_

#include <string>
#include <string_view>

namespace pkbarrier::server {

// Lower-case hex digest (64 characters) of `data`.
std::string Sha256Hex(std::string_view data);

}  // namespace pkbarrier::server

#endif  // PKBARRIER_SERVER_SHA256_H_
