// libFuzzer entry: any bytes, cut at the first two NUL bytes into cameras.txt, images.txt and
// points3D.txt, must give a checked COLMAP model or an IoError, never a crash, a leak or another
// exception (every reference the model holds is checked in range here).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "cloudforge/core/error.hpp"
#include "cloudforge/sfm/colmap_text.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::size_t a = std::min(all.find('\0'), all.size());
  const std::string_view cameras = all.substr(0, a);
  const std::string_view rest = a < all.size() ? all.substr(a + 1) : std::string_view();
  const std::size_t b = std::min(rest.find('\0'), rest.size());
  const std::string_view images = rest.substr(0, b);
  const std::string_view points = b < rest.size() ? rest.substr(b + 1) : std::string_view();
  try {
    const cloudforge::ColmapTextModel m = cloudforge::parse_colmap_text(cameras, images, points);
    const cloudforge::SfmReconstruction& r = m.reconstruction;
    for (const auto& im : r.images) {
      if (im.camera >= r.cameras.size() || im.point3d.size() != im.points.size()) std::abort();
      for (std::uint32_t p : im.point3d) {
        if (p != cloudforge::kInvalidId && p >= r.points.size()) std::abort();
      }
    }
    for (std::size_t p = 0; p < r.points.size(); ++p) {
      for (const auto& o : r.points[p].track) {
        if (o.image >= r.images.size() || o.keypoint >= r.images[o.image].points.size() ||
            r.images[o.image].point3d[o.keypoint] != p) {
          std::abort();
        }
      }
    }
  } catch (const cloudforge::IoError&) {
  }
  return 0;
}
