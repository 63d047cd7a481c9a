// Every kind of broken PCD gives one IoError naming the file and the position, never a crash.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

const std::string kHeader =
    "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
    "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n";

// The message of the IoError parsing `text` throws (fails the test when nothing is thrown).
std::string error_of(const std::string& text) {
  try {
    parse_pcd(std::as_bytes(std::span(text.data(), text.size())), "bad.pcd");
  } catch (const IoError& e) {
    EXPECT_EQ(e.file(), "bad.pcd");
    return e.what();
  }
  ADD_FAILURE() << "no IoError for:\n" << text.substr(0, 300);
  return {};
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}

}  // namespace

TEST(PcdBadInput, EmptyFile) {
  EXPECT_NE(error_of("").find("empty file"), std::string::npos);
}

TEST(PcdBadInput, GarbageBytes) {
  std::string garbage(256, '\0');
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>(i * 37 + 11);
  const std::string msg = error_of(garbage);
  EXPECT_NE(msg.find("bad.pcd:"), std::string::npos) << msg;
}

TEST(PcdBadInput, TruncatedBinary) {
  const std::string text = kHeader + "DATA binary\n" + std::string(20, '\0');
  const std::string msg = error_of(text);
  EXPECT_NE(msg.find("byte"), std::string::npos) << msg;
  EXPECT_NE(msg.find("POINTS says 3"), std::string::npos) << msg;
}

TEST(PcdBadInput, PointsLargerThanAsciiData) {
  const std::string msg = error_of(kHeader + "DATA ascii\n1 2 3\n4 5 6\n");
  EXPECT_NE(msg.find("POINTS says 3 but DATA holds 2 lines"), std::string::npos) << msg;
}

TEST(PcdBadInput, WidthTimesHeightDiffersFromPoints) {
  const std::string msg = error_of(replace(kHeader, "HEIGHT 1", "HEIGHT 2") + "DATA ascii\n");
  EXPECT_NE(msg.find("bad.pcd:9: POINTS says 3 but WIDTH*HEIGHT is 3*2"), std::string::npos) << msg;
}

TEST(PcdBadInput, SizeTypeMismatch) {
  const std::string msg = error_of(replace(kHeader, "SIZE 4 4 4", "SIZE 4 4 3") + "DATA ascii\n");
  EXPECT_NE(msg.find("bad.pcd:3: field 'z': SIZE 3 is not valid for TYPE F"), std::string::npos)
      << msg;
}

TEST(PcdBadInput, UnknownType) {
  const std::string msg = error_of(replace(kHeader, "TYPE F F F", "TYPE F Q F") + "DATA ascii\n");
  EXPECT_NE(msg.find("expected I, U or F, got 'Q'"), std::string::npos) << msg;
}

TEST(PcdBadInput, FieldCountsDisagree) {
  const std::string msg = error_of(replace(kHeader, "SIZE 4 4 4", "SIZE 4 4") + "DATA ascii\n");
  EXPECT_NE(msg.find("SIZE has 2 values but FIELDS names 3 fields"), std::string::npos) << msg;
}

TEST(PcdBadInput, NonNumericAsciiValueNamesLineAndField) {
  const std::string msg = error_of(kHeader + "DATA ascii\n1 2 3\n4 abc 6\n7 8 9\n");
  EXPECT_NE(msg.find("bad.pcd:12: field 'y': expected a float32 value, got 'abc'"),
            std::string::npos)
      << msg;
}

TEST(PcdBadInput, WrongValueCountOnALine) {
  const std::string msg = error_of(kHeader + "DATA ascii\n1 2 3\n4 5\n7 8 9\n");
  EXPECT_NE(msg.find("bad.pcd:12: expected 3 values, found 2"), std::string::npos) << msg;
}

TEST(PcdBadInput, TooManyAsciiLines) {
  const std::string msg = error_of(kHeader + "DATA ascii\n1 2 3\n4 5 6\n7 8 9\n1 1 1\n");
  EXPECT_NE(msg.find("more lines than POINTS=3"), std::string::npos) << msg;
}

TEST(PcdBadInput, HugeDeclaredCountsAreCheckedBeforeAllocating) {
  std::string big = replace(kHeader, "WIDTH 3", "WIDTH 4000000000");
  big = replace(big, "POINTS 3", "POINTS 4000000000");
  EXPECT_NE(error_of(big + "DATA binary\n" + std::string(36, '\0')).find("POINTS says 4000000000"),
            std::string::npos);
  EXPECT_NE(error_of(big + "DATA ascii\n1 2 3\n").find("POINTS says 4000000000"),
            std::string::npos);
  // A compressed block that claims a huge uncompressed size.
  std::string compressed = big + "DATA binary_compressed\n";
  const std::uint32_t sizes[2] = {4, 0xfffffff0u};
  compressed.append(reinterpret_cast<const char*>(sizes), 8);
  compressed += "abcd";
  EXPECT_FALSE(error_of(compressed).empty());
  EXPECT_FALSE(
      error_of(replace(kHeader, "COUNT 1 1 1", "COUNT 1 1 99999999999") + "DATA ascii\n").empty());
}

TEST(PcdBadInput, CorruptCompressedData) {
  std::string text = kHeader + "DATA binary_compressed\n";
  const std::uint32_t sizes[2] = {8, 36};
  text.append(reinterpret_cast<const char*>(sizes), 8);
  text += std::string(8, '\xff');
  const std::string msg = error_of(text);
  EXPECT_NE(msg.find("corrupt"), std::string::npos) << msg;
}

TEST(PcdBadInput, CompressedSizeBeyondFile) {
  std::string text = kHeader + "DATA binary_compressed\n";
  const std::uint32_t sizes[2] = {1000, 36};
  text.append(reinterpret_cast<const char*>(sizes), 8);
  const std::string msg = error_of(text);
  EXPECT_NE(msg.find("1000 compressed bytes"), std::string::npos) << msg;
}

TEST(PcdBadInput, MissingDataLineAndUnknownKeyword) {
  EXPECT_NE(error_of(kHeader).find("without a DATA line"), std::string::npos);
  EXPECT_NE(error_of("VERSION 0.7\nFOO 1\n").find("bad.pcd:2: expected a PCD header keyword"),
            std::string::npos);
  EXPECT_NE(error_of(kHeader + "DATA zipped\n").find("expected ascii, binary or binary_compressed"),
            std::string::npos);
}

TEST(PcdBadInput, NoXyzFields) {
  const std::string text =
      "VERSION 0.7\nFIELDS a\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA "
      "ascii\n1\n";
  EXPECT_NE(error_of(text).find("no x y z fields"), std::string::npos);
}

// Issue 11 #10: the error cites the FIELDS line, not line 1.
TEST(PcdBadInput, NoXyzFieldsCitesTheFieldsLine) {
  const std::string text =
      "# a comment\nVERSION 0.7\nFIELDS a\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1\n"
      "HEIGHT 1\nPOINTS 1\nDATA ascii\n1\n";
  const std::string msg = error_of(text);
  EXPECT_EQ(msg.rfind("bad.pcd:3: ", 0), 0u) << msg;
}

// Issue 11 "info reads descriptor PCDs": with require_xyz off the fields are kept, points NaN.
TEST(PcdRead, DescriptorFileWithoutXyzReadsAsPclDoes) {
  const std::string text =
      "VERSION 0.7\nFIELDS fpfh\nSIZE 4\nTYPE F\nCOUNT 3\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
  FileDescription d;
  const PointCloud c = parse_pcd(std::as_bytes(std::span(text.data(), text.size())), "f.pcd", &d,
                                 {.require_xyz = false});
  ASSERT_EQ(c.size(), 2u);
  EXPECT_TRUE(std::isnan(c.points[1].x()));
  const Attribute* fpfh = c.extra.find("fpfh");
  ASSERT_NE(fpfh, nullptr);
  EXPECT_EQ(fpfh->count, 3u);
  EXPECT_EQ(fpfh->get(1, 2), 6.0);
  ASSERT_EQ(d.fields.size(), 1u);
  EXPECT_EQ(d.fields[0].name, "fpfh");
}

// Issue 11 #11: file bytes in a message are escaped, never sent raw to the terminal.
TEST(PcdBadInput, ControlBytesInTheMessageAreEscaped) {
  const std::string msg = error_of("VERSION 0.7\nFIELDS x y z\n\x1b[2J\x07\xff 1\n");
  EXPECT_EQ(msg.find('\x1b'), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\x07'), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\xff'), std::string::npos) << msg;
  EXPECT_NE(msg.find("\\x1b[2J"), std::string::npos) << msg;
}

// Issue 11 #15: a FIFO is refused at once (opening it for reading would wait for a writer).
TEST(PcdBadInput, FifoIsRefusedWithoutBlocking) {
  test::TempDir dir;
  const std::string fifo = dir.file("fifo.pcd");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    read_pcd(fifo);
    ADD_FAILURE() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("FIFO"), std::string::npos) << e.what();
  }
  try {
    read_pcd(dir.path().string());
    ADD_FAILURE() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

TEST(PcdBadInput, MissingFileAndDirectory) {
  test::TempDir dir;
  try {
    read_pcd(dir.file("absent.pcd"));
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("absent.pcd: no such file"), std::string::npos);
  }
  EXPECT_THROW(read_pcd(dir.path().string()), IoError);
}

TEST(PcdBadInput, PermissionDenied) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads any file; the CLI test covers this as 'nobody'";
  test::TempDir dir;
  const std::string path = dir.file("locked.pcd");
  test::write_bytes(path, kHeader + "DATA ascii\n");
  ::chmod(path.c_str(), 0);
  try {
    read_pcd(path);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("permission denied"), std::string::npos);
  }
}

TEST(PcdBadInput, NanAndInfValuesAreKept) {
  const PointCloud c = [&] {
    const std::string text = kHeader + "DATA ascii\nnan nan nan\ninf -inf 1\n+1 2 3\n";
    return parse_pcd(std::as_bytes(std::span(text.data(), text.size())), "ok.pcd");
  }();
  ASSERT_EQ(c.size(), 3u);
  EXPECT_TRUE(std::isnan(c.points[0].x()));
  EXPECT_TRUE(std::isinf(c.points[1].y()));
  EXPECT_EQ(count_finite(c), 1u);
}
