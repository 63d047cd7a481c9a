#pragma once
// Shared by the stage tests: run stages on the built-in synthetic scan and read back the result.
#include <string>

#include <gtest/gtest.h>

#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/pipeline/executor.hpp"
#include "cloudforge/pipeline/pipeline.hpp"
#include "cloudforge/synth/range_scanner.hpp"
#include "support/test_support.hpp"

namespace cloudforge::test {

// Runs `stages` (JSON objects, comma-separated) on a 160x120 synthetic scan and returns what the
// pipeline wrote.
inline PointCloud run_stages(const std::string& stages, const TempDir& dir) {
  const std::string text = R"([{"type": "synth.range_scan", "width": 160, "height": 120}, )" +
                           stages + R"(, {"type": "writers.pcd", "filename": ")" +
                           dir.file("out.pcd") + R"("}])";
  const pipeline::RunReport r = pipeline::run_pipeline(pipeline::parse_pipeline(text, "t.json"));
  EXPECT_TRUE(r.ok) << r.error;
  return r.ok ? read_pcd(dir.file("out.pcd")) : PointCloud{};
}

// The same scan as the pipeline's synth.range_scan stage makes, for the library calls.
inline PointCloud stage_test_scan() {
  RangeScanOptions o;
  o.width = 160;
  o.height = 120;
  o.sensor_to_world = sample_scene_viewpoints(3)[0];
  return scan_sample_scene(o);
}

}  // namespace cloudforge::test
