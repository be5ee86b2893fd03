// SHA-256 and base64 through OpenSSL (digest.h) against the published test vectors.
#include "pkbarrier/api/digest.h"

#include <string>

#include <gtest/gtest.h>

namespace pkbarrier::api {
namespace {

std::string Base64Of(const std::string& s) {
  return Base64(reinterpret_cast<const unsigned char*>(s.data()), s.size());
}

// FIPS 180-4 examples (NIST CSRC "SHA256.pdf") and the million-'a' vector.
TEST(Sha256, KnownVectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// RFC 4648 §10 test vectors, and a binary input across the encoder's chunk boundary.
TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(Base64Of(""), "");
  EXPECT_EQ(Base64Of("f"), "Zg==");
  EXPECT_EQ(Base64Of("fo"), "Zm8=");
  EXPECT_EQ(Base64Of("foo"), "Zm9v");
  EXPECT_EQ(Base64Of("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64Of("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64Of("foobar"), "Zm9vYmFy");
  const std::string big(3 * (1u << 20) + 2, '\xff');  // one full chunk and 2 bytes more
  const std::string encoded = Base64Of(big);
  EXPECT_EQ(encoded.size(), (big.size() + 2) / 3 * 4);
  EXPECT_EQ(encoded.substr(0, 4), "////");
  EXPECT_EQ(encoded.substr(encoded.size() - 4), "//8=");
}

// Equal, unequal (first byte, last byte), different lengths, empty; and the digests the
// service compares (64 hex characters each).
TEST(ConstantTimeEquals, EqualUnequalAndDifferentLengths) {
  EXPECT_TRUE(ConstantTimeEquals("", ""));
  EXPECT_TRUE(ConstantTimeEquals("token-0123456789", "token-0123456789"));
  EXPECT_FALSE(ConstantTimeEquals("token-0123456789", "Token-0123456789"));
  EXPECT_FALSE(ConstantTimeEquals("token-0123456789", "token-012345678X"));
  EXPECT_FALSE(ConstantTimeEquals("token-0123456789", "token-012345678"));
  EXPECT_FALSE(ConstantTimeEquals("token-012345678", "token-0123456789"));
  EXPECT_FALSE(ConstantTimeEquals("", "x"));
  const std::string nul_inside("ab\0cd", 5);
  EXPECT_TRUE(ConstantTimeEquals(nul_inside, std::string("ab\0cd", 5)));
  EXPECT_FALSE(ConstantTimeEquals(nul_inside, std::string("ab\0ce", 5)));
  EXPECT_TRUE(ConstantTimeEquals(Sha256Hex("abc"), Sha256Hex("abc")));
  EXPECT_FALSE(ConstantTimeEquals(Sha256Hex("abc"), Sha256Hex("abd")));
}

}  // namespace
}  // namespace pkbarrier::api
