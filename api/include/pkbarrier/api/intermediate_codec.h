// The binary form of the intermediates (intermediates.h) that the durable and the
// distributed stores keep beside a result (issue 13): so that a partition after a restart,
// or on another machine, reuses the end points and the dispersal result computed earlier,
// and a simulate reuses a value function, instead of computing them again.
//
// The form is exact: every double is stored as its IEEE-754 bits (NaN and −0 included),
// every count, enum, flag and message as it is, so an object decoded from a blob is equal
// field by field to the one encoded, and every document rendered from it is byte for byte
// the one rendered from the original (tests/api/intermediate_codec_test.cc). It is
// self-contained: the game, the target and the grid of a value function travel with its
// values (an aircraft as its parameters and altitude, rebuilt by AircraftModel's
// constructor, which derives the rest deterministically).
//
// Layout (little-endian):
//   "PKBI"           4 bytes, the magic
//   format version   u32 (kIntermediateFormatVersion)
//   payload length   u64
//   SHA-256          64 bytes, the lower-case hex digest of the payload
//   payload          sections: a u8 tag (end points, CV or VV dispersal result, CV or VV
//                    value function), then the object's fields; each slot at most once
//
// Decoding checks everything it reads: the magic, the version, the length, the checksum,
// every count against the bytes left (no allocation beyond a small multiple of the blob's
// size), every enum's
// range and flag's value, the grids' axes and the values' count against the grid's size,
// and that the payload is consumed exactly. A blob that fails any check is refused with a
// message naming the check; nothing partly decoded is returned.
//
// Sizes: about the objects' own memory (AnalysisIntermediates::Bytes): a value function's
// blob is 8 bytes per grid node plus a few hundred; a dispersal result's about 130 bytes
// (CV) or 200 bytes (VV) per trajectory sample and event.
//
// Reentrant; no shared state.
#ifndef PKBARRIER_API_INTERMEDIATE_CODEC_H_
#define PKBARRIER_API_INTERMEDIATE_CODEC_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "pkbarrier/api/intermediates.h"

namespace pkbarrier::api {

// Bumped whenever a field is added, removed or reordered: a blob of another version is
// refused (and the intermediate computed again), never misread.
inline constexpr std::uint32_t kIntermediateFormatVersion = 1;

// Every slot `intermediates` has, in one blob.
std::string EncodeIntermediates(const AnalysisIntermediates& intermediates);

// The slots of `blob` into *out (false, *out untouched, and *error saying which check
// failed when the blob is not a valid encoding).
bool DecodeIntermediates(std::string_view blob, AnalysisIntermediates* out, std::string* error);

}  // namespace pkbarrier::api

#endif  // PKBARRIER_API_INTERMEDIATE_CODEC_H_
