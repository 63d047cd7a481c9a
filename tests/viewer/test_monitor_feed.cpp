// The monitor's previews: looked up in the run folder's previews/ only, never through a symlink.
#include <gtest/gtest.h>

#include <fstream>

#include "cloudforge/io/io.hpp"
#include "cloudforge/pipeline/events.hpp"
#include "cloudforge/pipeline/executor.hpp"
#include "cloudforge/viewer/monitor_feed.hpp"
#include "support/test_support.hpp"

namespace cloudforge::viewer {
namespace {

namespace fs = std::filesystem;

TEST(MonitorFeed, PreviewSymlinksOutOfPreviewsAreIgnored) {
  test::TempDir dir;
  const fs::path run = dir.path() / "run";
  fs::create_directories(run / "previews");
  const PointCloud cloud = test::random_cloud(50, 2);
  write_point_cloud((run / "previews" / "ok.pcd").string(), cloud);
  write_point_cloud((dir.path() / "private.pcd").string(), cloud);
  fs::create_symlink(dir.path() / "private.pcd", run / "previews" / "leak.pcd");

  auto layers = std::make_shared<LayerStore>();
  auto log = std::make_shared<EventLog>();
  MonitorFeed feed(run, layers, log);
  auto finished = [](std::string_view stage, std::string_view preview) {
    return pipeline::events::stage_finished(
        {.stage = stage,
         .type = "filters.delay",
         .status = pipeline::stage_status_name(pipeline::StageStatus::Done),
         .preview = preview});
  };
  feed.record(finished("a", "ok.pcd"));
  feed.record(finished("b", "leak.pcd"));
  feed.record(finished("c", "../../private.pcd"));
  ASSERT_EQ(layers->size(), 1u);
  EXPECT_EQ(layers->list()[0]["name"], "a");
  const auto events = log->wait_since(0, std::chrono::milliseconds(0));
  ASSERT_EQ(events.size(), 3u);
  EXPECT_NE(events[0].find(pipeline::events::field::kPreviewLayer), std::string::npos);
  EXPECT_EQ(events[1].find(pipeline::events::field::kPreviewLayer), std::string::npos);
  EXPECT_EQ(events[2].find(pipeline::events::field::kPreviewLayer), std::string::npos);
}

}  // namespace
}  // namespace cloudforge::viewer
