// The text of `cloudforge run`'s progress view, without a terminal: bars, times, estimates, the
// lines finished stages leave, and the redraw sequence.
#include <gtest/gtest.h>

#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/pipeline/progress_board.hpp"

using namespace cloudforge::pipeline;
using nlohmann::json;

namespace {

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST(ProgressBoard, ABarPerRunningStageWithElapsedTimeAndAnEstimate) {
  const std::vector<RunningStage> stages = {{"voxel", 0.4, 10.0}, {"normals_long", 0.0, 11.5}};
  const auto lines = render_progress_lines(stages, 12.0, 200);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "  [########............]  40%  voxel         2.0 s, about 3.0 s left");
  // Nothing done yet: no estimate (it would be a guess).
  EXPECT_EQ(lines[1], "  [....................]   0%  normals_long  0.5 s");
}

TEST(ProgressBoard, NoEstimateTooEarlyOrWhenDone) {
  EXPECT_FALSE(has(render_progress_lines({{"s", 0.5, 0.0}}, 0.2, 200)[0], "left"));
  EXPECT_FALSE(has(render_progress_lines({{"s", 0.01, 0.0}}, 5.0, 200)[0], "left"));
  EXPECT_FALSE(has(render_progress_lines({{"s", 1.0, 0.0}}, 5.0, 200)[0], "left"));
  EXPECT_TRUE(has(render_progress_lines({{"s", 0.5, 0.0}}, 120.0, 200)[0],
                  "2 min 00 s, about 2 min 00 s left"));
}

TEST(ProgressBoard, LinesFitTheTerminalAndTagsCannotMoveTheCursor) {
  const auto narrow = render_progress_lines({{"a_rather_long_stage_name", 0.3, 0.0}}, 3.0, 30);
  EXPECT_EQ(narrow[0].size(), 30u);
  const auto utf8 = render_progress_lines({{"\xc3\xa9t\xc3\xa9", 0.3, 0.0}}, 3.0, 32);
  EXPECT_EQ(utf8[0].substr(utf8[0].size() - 2), "\xc3\xa9");  // clipped between characters
  const auto hostile = render_progress_lines({{"x\033[2Jy", 0.3, 0.0}}, 3.0, 200);
  EXPECT_FALSE(has(hostile[0], "\033")) << hostile[0];
}

TEST(ProgressBoard, Durations) {
  EXPECT_EQ(format_duration(0.04), "0.0 s");
  EXPECT_EQ(format_duration(9.94), "9.9 s");
  EXPECT_EQ(format_duration(42.4), "42 s");
  EXPECT_EQ(format_duration(185), "3 min 05 s");
  EXPECT_EQ(format_duration(3725), "1 h 02 min");
  EXPECT_EQ(format_duration(-1), "0.0 s");
}

TEST(ProgressBoard, FollowsEventsAndSaysHowEachStageEnded) {
  ProgressBoard board;
  EXPECT_FALSE(board.record(events::stage_started("a", "filters.delay"), 1.0));
  EXPECT_FALSE(board.record(events::stage_started("b", "filters.voxel"), 2.0));
  EXPECT_FALSE(board.record(events::progress("a", 0.5, ""), 3.0));
  ASSERT_EQ(board.running().size(), 2u);
  EXPECT_EQ(board.running()[0].fraction, 0.5);
  EXPECT_EQ(board.running()[1].started_s, 2.0);
  const auto done =
      board.record(events::stage_finished(
                       {.stage = "a", .type = "filters.delay", .status = "done", .wall_s = 2}),
                   3.0);
  EXPECT_EQ(done, "  done      a (2.00 s)");
  ASSERT_EQ(board.running().size(), 1u);
  EXPECT_EQ(board.running()[0].tag, "b");
  EXPECT_EQ(board.record(events::error("b", "out of memory"), 4.0), "  failed    b: out of memory");
  EXPECT_TRUE(board.running().empty());
  EXPECT_EQ(
      board.record(events::stage_finished({.stage = "c", .type = "t", .status = "cached"}), 4),
      "  cached    c");
  EXPECT_EQ(board.record(events::stage_cancelled("d"), 4.0), "  cancelled d");
  EXPECT_EQ(board.record(events::warning("e", "no preview"), 4.0),
            "cloudforge: warning: e: no preview");
}

TEST(ProgressBoard, RedrawMovesUpOverTheOldBlockAndClearsIt) {
  EXPECT_EQ(redraw_block(0, {}, {"bar 1", "bar 2"}), "\r\033[Jbar 1\nbar 2\n");
  EXPECT_EQ(redraw_block(2, {"  done      a (1.00 s)"}, {"bar 2"}),
            "\033[2A\r\033[J  done      a (1.00 s)\nbar 2\n");
  EXPECT_EQ(redraw_block(1, {}, {}), "\033[1A\r\033[J");  // cleared when the run ends
}
