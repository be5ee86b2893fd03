// The intermediates' binary form (intermediate_codec.h): exact, so that what a later
// analysis renders from a decoded intermediate is byte for byte what it renders from the
// original; and strict, so that a damaged or foreign blob is refused with the check it
// failed, never misread.
#include "pkbarrier/api/intermediate_codec.h"

#include <cstdint>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "pkbarrier/api/analysis.h"
#include "pkbarrier/api/digest.h"
#include "pkbarrier/vv/game.h"
#include "api_test_util.h"
#include "level_set_requests.h"

namespace pkbarrier::api {
namespace {

using nlohmann::json;

// The header's layout (intermediate_codec.h): magic, version, length, hex digest.
constexpr std::size_t kVersionAt = 4;
constexpr std::size_t kLengthAt = 8;
constexpr std::size_t kHeaderBytes = 4 + 4 + 8 + 64;

json Game(const std::string& kind, bool variable_velocity) {
  json doc = {{"kind", kind}, {"game", {{"pursuer", {{"speed_ft_s", 850}}}, {"evader", {{"speed_ft_s", 780}}}}}};
  if (variable_velocity) doc["game"]["model"] = "variable_velocity";
  return doc;
}

// The chapter VI partition on a narrow ν search (as vv_test's): seconds.
json VvPartition() {
  json doc = Game("partition", true);
  doc["search"] = {{"nu_min", -0.12}, {"nu_max", -0.08}, {"nu_samples", 5}};
  doc["band"] = {{"nu", {-0.3, 0.1, 0.3}}};
  return doc;
}

json CvPartition() {
  json doc = Game("partition", false);
  doc["band"] = {{"nu", {{"min", -2.0}, {"max", -0.1}, {"count", 5}}}};
  return doc;
}

// What `p` produces, encoded, decoded and encoded again: the second encoding is the first
// byte for byte (nothing lost or changed on the way), and the decoded slots are those
// encoded.
AnalysisIntermediates RoundTrip(const AnalysisIntermediates& produced) {
  const std::string blob = EncodeIntermediates(produced);
  AnalysisIntermediates decoded;
  std::string error;
  EXPECT_TRUE(DecodeIntermediates(blob, &decoded, &error)) << error;
  EXPECT_EQ(EncodeIntermediates(decoded), blob);
  for (IntermediateSlot slot : {IntermediateSlot::kEndPoints, IntermediateSlot::kDispersal, IntermediateSlot::kValueFunction}) {
    EXPECT_EQ(decoded.Has(slot), produced.Has(slot));
  }
  EXPECT_EQ(decoded.dispersal.index(), produced.dispersal.index());
  EXPECT_EQ(decoded.value_function.index(), produced.value_function.index());
  return decoded;
}

// The analysis `doc`'s document, and the same rendered from its own intermediates after a
// round trip: equal.
void ExpectSameDocumentFromDecoded(const json& doc) {
  const Parsed p = ParseOk(doc);
  AnalysisIntermediates produced;
  const json fresh = RunAnalysisWith(p, {}, {}, &produced);
  ASSERT_EQ(fresh["status"], "ok") << fresh["message"];
  ASSERT_FALSE(produced.Empty());
  const AnalysisIntermediates decoded = RoundTrip(produced);
  EXPECT_EQ(RunAnalysisWith(p, {}, decoded, nullptr).dump(), fresh.dump()) << doc.dump();
}

TEST(IntermediateCodec, EveryKindsOwnDocumentRendersTheSameFromTheDecodedObject) {
  ExpectSameDocumentFromDecoded(Game("endpoints", false));
  ExpectSameDocumentFromDecoded(Game("endpoints", true));
  ExpectSameDocumentFromDecoded(Game("dispersal", false));
  ExpectSameDocumentFromDecoded(Air3d("capture_region"));
  ExpectSameDocumentFromDecoded(VvLevelSet("capture_region"));
}

// A partition that takes its dispersal result and end points from decoded blobs (as one
// after a restart, or on another machine, does) is byte-identical to one that computed
// them; so is a simulate that takes its value function from one.
void ExpectSameFromDecodedDependencies(const json& doc, std::initializer_list<IntermediateSlot> slots) {
  const Parsed p = ParseOk(doc);
  const json fresh = RunAnalysisWith(p, {}, {}, nullptr);
  ASSERT_EQ(fresh["status"], "ok") << fresh["message"];
  AnalysisIntermediates given;
  for (IntermediateSlot slot : slots) {
    AnalysisIntermediates produced;
    (void)RunAnalysisWith(DependencyOf(p, slot), {}, {}, &produced);
    ASSERT_TRUE(produced.Has(slot));
    given.MergeFrom(RoundTrip(produced.Pick(slot)));
  }
  EXPECT_EQ(RunAnalysisWith(p, {}, given, nullptr).dump(), fresh.dump()) << doc.dump();
}

TEST(IntermediateCodec, APartitionFromDecodedDependenciesIsByteIdentical) {
  ExpectSameFromDecodedDependencies(CvPartition(), {IntermediateSlot::kDispersal, IntermediateSlot::kEndPoints});
  ExpectSameFromDecodedDependencies(VvPartition(), {IntermediateSlot::kDispersal});
}

TEST(IntermediateCodec, ASimulateFromADecodedValueFunctionIsByteIdentical) {
  json d = Air3d("simulate");
  d["start"] = {{"x_ft", 9.0}, {"y_ft", 0.5}, {"psi_rad", 3.14159265358979323846}};
  d["strategies"] = {{"pursuer", "optimal"}, {"evader", "hard_left"}};
  d["horizon_s"] = 10;
  ExpectSameFromDecodedDependencies(d, {IntermediateSlot::kValueFunction});
}

TEST(IntermediateCodec, NanAndSignedZeroKeepTheirBits) {
  auto set = std::make_shared<EndPointSet>();
  set->message = std::string("a\0b", 3);
  set->nus_without_root = {std::numeric_limits<double>::quiet_NaN(), -0.0, std::numeric_limits<double>::infinity()};
  AnalysisIntermediates in;
  in.end_points = set;
  const AnalysisIntermediates out = RoundTrip(in);
  ASSERT_TRUE(out.end_points);
  EXPECT_EQ(out.end_points->message, set->message);
  ASSERT_EQ(out.end_points->nus_without_root.size(), 3u);
  EXPECT_TRUE(std::isnan(out.end_points->nus_without_root[0]));
  EXPECT_TRUE(std::signbit(out.end_points->nus_without_root[1]));
  EXPECT_EQ(out.end_points->nus_without_root[2], std::numeric_limits<double>::infinity());
  // Nothing at all is a valid (empty) blob too.
  EXPECT_TRUE(RoundTrip(AnalysisIntermediates{}).Empty());
}

// A blob with `payload` and a correct header: what a writer of another build, or a bug,
// could produce; the reader's checks beyond the checksum must catch it.
std::string Sealed(const std::string& payload) {
  std::string blob = EncodeIntermediates(AnalysisIntermediates{});
  const std::uint64_t length = payload.size();
  std::memcpy(blob.data() + kLengthAt, &length, sizeof length);
  const std::string digest = Sha256Hex(payload);
  std::memcpy(blob.data() + kHeaderBytes - 64, digest.data(), 64);
  return blob + payload;
}

std::string Refusal(const std::string& blob) {
  AnalysisIntermediates out;
  out.end_points = std::make_shared<EndPointSet>();  // untouched on failure
  std::string error;
  EXPECT_FALSE(DecodeIntermediates(blob, &out, &error));
  EXPECT_TRUE(out.end_points && out.end_points->points.empty());
  EXPECT_FALSE(out.Has(IntermediateSlot::kDispersal));
  return error;
}

AnalysisIntermediates SmallEndPoints() {
  auto set = std::make_shared<EndPointSet>();
  set->points.resize(2);
  set->points[1].half_plane = HalfPlane::kLower;
  set->nus_without_root = {-1.0};
  AnalysisIntermediates in;
  in.end_points = set;
  return in;
}

TEST(IntermediateCodec, ADamagedOrForeignBlobIsRefusedNamingTheCheck) {
  const std::string good = EncodeIntermediates(SmallEndPoints());
  const std::string payload = good.substr(kHeaderBytes);
  EXPECT_NE(Refusal(good.substr(0, 10)).find("shorter than the header"), std::string::npos);
  EXPECT_NE(Refusal(good.substr(0, good.size() - 1)).find("payload of"), std::string::npos);
  EXPECT_NE(Refusal("XKBI" + good.substr(4)).find("magic"), std::string::npos);
  std::string other_version = good;
  other_version[kVersionAt] = static_cast<char>(kIntermediateFormatVersion + 1);
  EXPECT_NE(Refusal(other_version).find("format version"), std::string::npos);
  std::string flipped = good;
  flipped.back() = static_cast<char>(flipped.back() ^ 1);
  EXPECT_NE(Refusal(flipped).find("SHA-256"), std::string::npos);
  // With a correct checksum: the payload's own checks.
  EXPECT_NE(Refusal(Sealed(payload.substr(0, payload.size() - 3))).find("truncated"), std::string::npos);
  EXPECT_NE(Refusal(Sealed(payload + payload)).find("appears twice"), std::string::npos);
  EXPECT_NE(Refusal(Sealed(std::string(1, '\x09'))).find("unknown section tag 9"), std::string::npos);
  // Section tag, then the status (an i64 enum): 7 is past kCancelled.
  std::string bad_enum = payload;
  bad_enum[1] = 7;
  EXPECT_NE(Refusal(Sealed(bad_enum)).find("enum field holds 7"), std::string::npos);
  // After the status (8) and the message's count (8, zero bytes): the points' count.
  std::string huge_count = payload;
  const std::uint64_t huge = std::uint64_t{1} << 60;
  std::memcpy(huge_count.data() + 1 + 8 + 8, &huge, sizeof huge);
  EXPECT_NE(Refusal(Sealed(huge_count)).find("exceeds"), std::string::npos);
}

TEST(IntermediateCodec, AValueFunctionWhoseValuesDoNotFitItsGridIsRefused) {
  AnalysisIntermediates produced;
  (void)RunAnalysisWith(ParseOk(Air3d("capture_region")), {}, {}, &produced);
  const auto region = Held<capture::CaptureRegion>(produced.value_function);
  ASSERT_TRUE(region);
  auto short_values = std::make_shared<capture::CaptureRegion>(*region);
  short_values->values.pop_back();
  AnalysisIntermediates in;
  in.value_function = std::shared_ptr<const capture::CaptureRegion>(short_values);
  EXPECT_NE(Refusal(EncodeIntermediates(in)).find("values on a grid of"), std::string::npos);
}

// A VV dispersal result with many candidates as the blob's only section: each candidate's
// minimum size (six doubles and a flag) must not be overstated, or a valid blob is refused.
TEST(IntermediateCodec, AVvDispersalWithManyCandidatesAloneRoundTrips) {
  auto result = std::make_shared<VvDispersalResult>();
  result->candidates.resize(40);
  for (std::size_t i = 0; i < result->candidates.size(); ++i) result->candidates[i].nu = -0.01 * static_cast<double>(i);
  AnalysisIntermediates in;
  in.dispersal = std::shared_ptr<const VvDispersalResult>(result);
  const AnalysisIntermediates out = RoundTrip(in);
  ASSERT_TRUE(Held<VvDispersalResult>(out.dispersal));
  EXPECT_EQ(Held<VvDispersalResult>(out.dispersal)->candidates.size(), 40u);
}

// Tiny value functions of both models (2 nodes per axis), for the damage test.
AnalysisIntermediates TinyValueFunction(bool variable_velocity) {
  AnalysisIntermediates in;
  if (variable_velocity) {
    const VvGame game = ChapterSixGame();
    std::vector<levelset::GridAxis> axes(5, levelset::GridAxis{0.0, 1.0, 2});
    auto region = std::make_shared<capture::VvCaptureRegion>(game, capture::CaptureTarget{}, levelset::Grid(axes));
    region->values.assign(region->grid.size(), -1.0);
    in.value_function = std::shared_ptr<const capture::VvCaptureRegion>(region);
  } else {
    auto region = std::make_shared<capture::CaptureRegion>();
    region->grid = levelset::Grid(std::vector<levelset::GridAxis>(3, levelset::GridAxis{0.0, 1.0, 2}));
    region->values.assign(region->grid.size(), 2.0);
    in.value_function = std::shared_ptr<const capture::CaptureRegion>(region);
  }
  return in;
}

// Every single-byte change of a resealed payload decodes or is refused, with a message;
// none crashes, throws or reads out of bounds (the sanitizer build runs this too): an end
// point set, and value functions of both models (whose grids and aircraft are rebuilt by
// constructors with checks of their own).
TEST(IntermediateCodec, EveryOneByteDamageIsDecodedOrRefusedNeverACrash) {
  for (const AnalysisIntermediates& in : {SmallEndPoints(), TinyValueFunction(false), TinyValueFunction(true)}) {
    const std::string payload = EncodeIntermediates(in).substr(kHeaderBytes);
    int refused = 0;
    for (std::size_t i = 0; i < payload.size(); ++i) {
      for (int value : {0x00, 0x07, 0x80, 0xFF}) {
        std::string damaged = payload;
        damaged[i] = static_cast<char>(value);
        AnalysisIntermediates out;
        std::string error;
        bool decoded = false;
        EXPECT_NO_THROW(decoded = DecodeIntermediates(Sealed(damaged), &out, &error)) << "byte " << i;
        if (!decoded) {
          ++refused;
          EXPECT_FALSE(error.empty());
        }
      }
    }
    EXPECT_GT(refused, 0);
  }
}

}  // namespace
}  // namespace pkbarrier::api
