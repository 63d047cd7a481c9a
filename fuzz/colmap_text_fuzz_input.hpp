#pragma once
// The COLMAP text fuzz target's input layout, shared with the suite that replays its findings:
// cameras.txt, a NUL byte, images.txt, a NUL byte, points3D.txt (missing parts are empty).
#include <algorithm>
#include <cstdlib>
#include <string_view>

#include "cloudforge/sfm/colmap_text.hpp"

namespace cloudforge {

// Parses the three parts; throws IoError as parse_colmap_text does. Aborts when the model it
// returns holds an index out of range or a track and a keypoint that disagree.
inline ColmapTextModel parse_colmap_fuzz_input(std::string_view all) {
  const std::size_t a = std::min(all.find('\0'), all.size());
  const std::string_view rest = a < all.size() ? all.substr(a + 1) : std::string_view();
  const std::size_t b = std::min(rest.find('\0'), rest.size());
  const std::string_view points = b < rest.size() ? rest.substr(b + 1) : std::string_view();
  ColmapTextModel m = parse_colmap_text(all.substr(0, a), rest.substr(0, b), points);
  const SfmReconstruction& r = m.reconstruction;
  for (const SfmImage& im : r.images) {
    if (im.camera >= r.cameras.size() || im.point3d.size() != im.points.size()) std::abort();
    for (std::uint32_t p : im.point3d) {
      if (p != kInvalidId && p >= r.points.size()) std::abort();
    }
  }
  for (std::size_t p = 0; p < r.points.size(); ++p) {
    for (const SfmObservation& o : r.points[p].track) {
      if (o.image >= r.images.size() || o.keypoint >= r.images[o.image].points.size() ||
          r.images[o.image].point3d[o.keypoint] != p) {
        std::abort();
      }
    }
  }
  return m;
}

}  // namespace cloudforge
