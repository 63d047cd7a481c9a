// Replays every input the fuzzers ever crashed on (tests/fixtures/fuzz_regressions/<format>/):
// each must now parse or throw IoError, nothing else.
#include <filesystem>
#include <functional>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/gltf/gltf.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "cloudforge/io/text/xyz.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"
#include "support/test_support.hpp"

using namespace cloudforge;

namespace {

using Parser = std::function<void(std::span<const std::byte>)>;

void replay(const std::string& format, const Parser& parse) {
  const std::filesystem::path dir =
      std::filesystem::path(CLOUDFORGE_FIXTURES_DIR) / "fuzz_regressions" / format;
  if (!std::filesystem::exists(dir)) return;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    SCOPED_TRACE(entry.path().string());
    const std::string bytes = test::read_bytes(entry.path().string());
    try {
      parse(std::as_bytes(std::span(bytes.data(), bytes.size())));
    } catch (const IoError&) {
      // A clear error is the right answer for garbage.
    }
  }
}

}  // namespace

TEST(FuzzRegressions, PcdInputs) {
  replay("pcd", [](auto b) { parse_pcd(b, "regression.pcd"); });
}
TEST(FuzzRegressions, PlyInputs) {
  replay("ply", [](auto b) { parse_ply_mesh(b, "regression.ply"); });
}
TEST(FuzzRegressions, ObjInputs) {
  replay("obj", [](auto b) { parse_obj(b, "regression.obj"); });
}
TEST(FuzzRegressions, GltfInputs) {
  replay("gltf", [](auto b) {
    parse_gltf(b, "regression.glb");
    parse_gltf_cloud(b, "regression.gltf");
  });
}
TEST(FuzzRegressions, ImageInputs) {
  replay("image", [](auto b) { parse_image(b, "regression.img"); });
}
TEST(FuzzRegressions, CalibrationInputs) {
  replay("calibration", [](auto b) {
    parse_rgbd_calibration(std::string_view(reinterpret_cast<const char*>(b.data()), b.size()),
                           "regression.xml", {.width = 640, .height = 480});
  });
}
TEST(FuzzRegressions, XyzInputs) {
  replay("xyz", [](auto b) { parse_xyz(b, "regression.xyz"); });
}
