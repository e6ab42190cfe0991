// FNV-1a 64 against the published test vectors of its authors (Fowler, Noll, Vo).
#include "granflow/io/digest.hpp"

#include <gtest/gtest.h>

namespace granflow {
namespace {

TEST(Digest, Fnv1a64KnownVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
}

TEST(Digest, HexIsSixteenLowercaseDigits) {
  EXPECT_EQ(digest_hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(digest_hex(""), "cbf29ce484222325");
  EXPECT_NE(digest_hex("case.toml A"), digest_hex("case.toml B"));
}

TEST(Digest, SeedContinuesAHash) {
  EXPECT_EQ(fnv1a64("bar", fnv1a64("foo")), fnv1a64("foobar"));
}

}  // namespace
}  // namespace granflow
