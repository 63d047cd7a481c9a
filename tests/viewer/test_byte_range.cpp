// The Range rule on its own: every answer stays inside the body, whatever the numbers say.
#include <gtest/gtest.h>

#include "viewer/byte_range.hpp"

namespace cloudforge::viewer::detail {
namespace {

using Kind = ByteRangeAnswer::Kind;

TEST(ByteRange, SingleRangesAreClampedAndSuffixesCountFromTheEnd) {
  ByteRangeAnswer a = answer_range("bytes=0-65535", 12);
  EXPECT_EQ(a.kind, Kind::Part);
  EXPECT_EQ(a.offset, 0u);
  EXPECT_EQ(a.length, 12u);
  EXPECT_EQ(a.content_range(), "bytes 0-11/12");
  a = answer_range("bytes=3-", 12);
  EXPECT_EQ(a.offset, 3u);
  EXPECT_EQ(a.length, 9u);
  a = answer_range("Bytes=4-4 ", 12);
  EXPECT_EQ(a.kind, Kind::Part);
  EXPECT_EQ(a.length, 1u);
  a = answer_range("bytes=-5", 12);
  EXPECT_EQ(a.offset, 7u);
  EXPECT_EQ(a.length, 5u);
  a = answer_range("bytes=-500", 12);
  EXPECT_EQ(a.offset, 0u);
  EXPECT_EQ(a.length, 12u);
  EXPECT_EQ(a.status(), 206);
}

TEST(ByteRange, RangesPastTheEndAreUnsatisfiable) {
  for (const char* header :
       {"bytes=12-", "bytes=999999999-", "bytes=18446744073709551616-",
        "bytes=99999999999999999999999999-5000000000000000000000", "bytes=-0"}) {
    const ByteRangeAnswer a = answer_range(header, 12);
    EXPECT_EQ(a.kind, Kind::Unsatisfiable) << header;
    EXPECT_EQ(a.status(), 416) << header;
    EXPECT_EQ(a.content_range(), "bytes */12") << header;
  }
  EXPECT_EQ(answer_range("bytes=0-", 0).kind, Kind::Unsatisfiable);
  EXPECT_EQ(answer_range("bytes=-1", 0).kind, Kind::Unsatisfiable);
}

TEST(ByteRange, EverythingElseGetsTheWholeBody) {
  for (const char* header : {"", "items=0-5", "bytes=0-1,3-4", "bytes=5-2", "bytes=a-b",
                             "bytes=", "bytes=-", "bytes=1-x", "bytes=+1-2"}) {
    const ByteRangeAnswer a = answer_range(header, 12);
    EXPECT_EQ(a.kind, Kind::Whole) << header;
    EXPECT_EQ(a.length, 12u) << header;
    EXPECT_EQ(a.status(), 200) << header;
  }
}

TEST(ByteRange, ServedBytesNeverPassTheEnd) {
  for (std::uint64_t total : {0ull, 1ull, 7ull, 1000ull}) {
    for (const std::uint64_t first : {0ull, 1ull, 6ull, 999ull, 1000ull, ~0ull}) {
      for (const std::uint64_t last : {0ull, 5ull, 999ull, 5000ull, ~0ull}) {
        const std::string header = "bytes=" + std::to_string(first) + "-" + std::to_string(last);
        const ByteRangeAnswer a = answer_range(header, total);
        if (a.kind == Kind::Part) {
          EXPECT_GE(a.length, 1u) << header;
          EXPECT_LE(a.offset + a.length, total) << header << " of " << total;
        }
      }
    }
  }
}

}  // namespace
}  // namespace cloudforge::viewer::detail
