// The monitor's previews: looked up in the run folder's previews/ only, never through a symlink.
#include <gtest/gtest.h>

#include <fstream>

#include "cloudforge/io/io.hpp"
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
  feed.record({{"event", "stage_finished"}, {"stage", "a"}, {"preview", "ok.pcd"}});
  feed.record({{"event", "stage_finished"}, {"stage", "b"}, {"preview", "leak.pcd"}});
  feed.record({{"event", "stage_finished"}, {"stage", "c"}, {"preview", "../../private.pcd"}});
  ASSERT_EQ(layers->size(), 1u);
  EXPECT_EQ(layers->list()[0]["name"], "a");
  const auto events = log->wait_since(0, std::chrono::milliseconds(0));
  ASSERT_EQ(events.size(), 3u);
  EXPECT_NE(events[0].find("preview_layer"), std::string::npos);
  EXPECT_EQ(events[1].find("preview_layer"), std::string::npos);
  EXPECT_EQ(events[2].find("preview_layer"), std::string::npos);
}

}  // namespace
}  // namespace cloudforge::viewer
