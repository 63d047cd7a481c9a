// Escaping file bytes for the terminal (issue 11 #11).
#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/printable.hpp"

using namespace cloudforge;

TEST(Printable, ControlCharactersAndInvalidUtf8AreEscaped) {
  EXPECT_EQ(printable("plain text 1.5"), "plain text 1.5");
  EXPECT_EQ(printable("\x1b[31mred\x07"), "\\x1b[31mred\\x07");
  EXPECT_EQ(printable(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(printable("tab\tnl\ncr\r\x7f"), "tab\\tnl\\ncr\\r\\x7f");
  EXPECT_EQ(printable("caf\xc3\xa9 \xe2\x82\xac"), "caf\xc3\xa9 \xe2\x82\xac");  // valid UTF-8 kept
  EXPECT_EQ(printable("\xff\xc3"), "\\xff\\xc3");  // invalid, truncated
  EXPECT_EQ(printable("\xc2\x9b"
                      "2J"),
            "\\xc2\\x9b2J");                       // C1 CSI is a terminal control too
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");  // overlong encoding
}

TEST(Printable, IoErrorEscapesItsFileAndMessage) {
  const IoError e("a\x1b.pcd", PositionKind::Line, 3, "bad token '\x1b]0;x\x07'");
  EXPECT_EQ(std::string(e.what()), "a\\x1b.pcd:3: bad token '\\x1b]0;x\\x07'");
  EXPECT_EQ(e.file(), "a\x1b.pcd");  // the path itself stays usable
}
