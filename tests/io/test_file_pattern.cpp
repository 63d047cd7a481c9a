// File name patterns: * and ? against names, and the files of a folder they match, in name order.
#include <gtest/gtest.h>

#include <filesystem>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/file_pattern.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

TEST(FilePattern, StarAndQuestionMarkMatchAsInAShell) {
  EXPECT_TRUE(matches_pattern("frame_001_depth.png", "*_depth.png"));
  EXPECT_TRUE(matches_pattern("frame_001_depth.png", "frame_???_depth.png"));
  EXPECT_TRUE(matches_pattern("a", "*"));
  EXPECT_TRUE(matches_pattern("", "*"));
  EXPECT_TRUE(matches_pattern("abcabd", "*ab?"));
  EXPECT_TRUE(matches_pattern("aXbXc", "a*b*c"));
  EXPECT_FALSE(matches_pattern("frame_001_rgb.png", "*_depth.png"));
  EXPECT_FALSE(matches_pattern("frame_01_depth.png", "frame_???_depth.png"));
  EXPECT_FALSE(matches_pattern("Depth.png", "depth.png"));  // case-sensitive
  EXPECT_FALSE(matches_pattern("", "?"));
  EXPECT_FALSE(matches_pattern("abc", "ab"));
}

TEST(FilePattern, LongStarRunsStayFast) {
  // A naive recursive matcher takes exponential time here.
  const std::string name(200, 'a');
  EXPECT_FALSE(matches_pattern(name, "*a*a*a*a*a*a*a*a*a*a*a*a*b"));
}

TEST(FilePattern, FolderFilesInNameOrderAndNothingElse) {
  test::TempDir dir;
  for (const char* name : {"f_10_depth.png", "f_02_depth.png", "f_01_rgb.png", "f_01_depth.png"}) {
    test::write_bytes(dir.file(name), "x");
  }
  EXPECT_EQ(match_files(dir.file("*_depth.png")),
            (std::vector<std::string>{dir.file("f_01_depth.png"), dir.file("f_02_depth.png"),
                                      dir.file("f_10_depth.png")}));
  // A folder or a dangling link among the matches is refused by name: skipping it would pair
  // the frames of two patterns wrongly.
  std::filesystem::create_directory(dir.file("g_depth.png"));
  try {
    (void)match_files(dir.file("*_depth.png"));
    ADD_FAILURE() << "a folder matched";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("g_depth.png"), std::string::npos) << e.what();
  }
  std::filesystem::remove(dir.file("g_depth.png"));
  std::filesystem::create_symlink(dir.file("gone.png"), dir.file("h_depth.png"));
  EXPECT_THROW((void)match_files(dir.file("*_depth.png")), IoError);
  EXPECT_EQ(match_files(dir.file("f_01_rgb.png")),
            std::vector<std::string>{dir.file("f_01_rgb.png")});
}

TEST(FilePattern, NothingMatchingOrNoFolderIsAnErrorNamingThePattern) {
  test::TempDir dir;
  test::write_bytes(dir.file("a.png"), "x");
  for (const std::string& pattern :
       {dir.file("*.tiff"), dir.file("missing/*.png"), dir.file("missing.png")}) {
    try {
      (void)match_files(pattern);
      ADD_FAILURE() << pattern;
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(pattern), std::string::npos) << e.what();
    }
  }
}
