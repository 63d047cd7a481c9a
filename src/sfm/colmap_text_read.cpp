// COLMAP's text model read back, every number and reference checked (a fuzzed parser).
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "cloudforge/core/error.hpp"
#include "cloudforge/sfm/camera_models.hpp"
#include "cloudforge/sfm/colmap_text.hpp"
#include "sfm/colmap_text_lines.hpp"

namespace cloudforge {
namespace {

using sfm::detail::Lines;

constexpr std::uint64_t kMaxId32 = 0xffffffffu - 1;  // kInvalidId stays free
constexpr std::uint64_t kMaxPointId = std::uint64_t{1} << 62;

// Indices in ascending ID order.
template <typename Id>
std::unordered_map<Id, std::uint32_t> index_by_id(std::vector<Id>& ids) {
  std::vector<std::size_t> order(ids.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
  std::unordered_map<Id, std::uint32_t> index;
  for (std::size_t r = 0; r < order.size(); ++r)
    index[ids[order[r]]] = static_cast<std::uint32_t>(r);
  return index;
}

template <typename T, typename Id>
void permute(std::vector<T>& items, std::vector<Id>& ids,
             const std::unordered_map<Id, std::uint32_t>& index) {
  std::vector<T> sorted(items.size());
  std::vector<Id> sorted_ids(ids.size());
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::uint32_t r = index.at(ids[i]);
    sorted[r] = std::move(items[i]);
    sorted_ids[r] = ids[i];
  }
  items = std::move(sorted);
  ids = std::move(sorted_ids);
}

std::string read_whole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path, "cannot open the file");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw IoError(path, "read failed");
  return s.str();
}

}  // namespace

ColmapTextModel parse_colmap_text(std::string_view cameras, std::string_view images,
                                  std::string_view points3d, const std::string& cameras_name,
                                  const std::string& images_name,
                                  const std::string& points3d_name) {
  ColmapTextModel out;
  SfmReconstruction& r = out.reconstruction;

  Lines cl(cameras, cameras_name);
  std::unordered_map<std::uint32_t, std::uint64_t> camera_line;
  while (cl.next()) {
    const auto id = static_cast<std::uint32_t>(cl.integer(0, "CAMERA_ID", 1, kMaxId32));
    if (!camera_line.emplace(id, cl.number()).second) {
      cl.fail("CAMERA_ID " + std::to_string(id) + " again (first on line " +
              std::to_string(camera_line[id]) + ")");
    }
    SfmCamera c;
    const std::string_view model = cl.word(1, "MODEL");
    const auto m = value_named<CameraModel>(kCameraModelNames, model);
    if (!m) {
      cl.fail("camera model '" + std::string(model) +
              "' is not one of SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV");
    }
    c.model = *m;
    c.width = static_cast<std::uint32_t>(cl.integer(2, "WIDTH", 1, 1u << 30));
    c.height = static_cast<std::uint32_t>(cl.integer(3, "HEIGHT", 1, 1u << 30));
    const std::size_t n = camera_num_params(c.model);
    if (cl.words().size() != 4 + n) {
      cl.fail(std::string(model) + " takes " + std::to_string(n) + " parameters, the line has " +
              std::to_string(cl.words().size() < 4 ? 0 : cl.words().size() - 4));
    }
    for (std::size_t k = 0; k < n; ++k) c.params.push_back(cl.real(4 + k, "a camera parameter"));
    r.cameras.push_back(std::move(c));
    out.camera_ids.push_back(id);
  }
  const auto camera_index = index_by_id(out.camera_ids);
  permute(r.cameras, out.camera_ids, camera_index);

  // Images: two lines each; POINT3D_IDs resolved once points3D.txt is read.
  Lines il(images, images_name);
  std::unordered_map<std::uint32_t, std::uint64_t> image_line;
  std::vector<std::vector<std::uint64_t>> refs;  // per image, per keypoint: POINT3D_ID or 0
  std::vector<std::uint64_t> points_line;        // images.txt line of each image's POINTS2D
  while (il.next()) {
    const auto id = static_cast<std::uint32_t>(il.integer(0, "IMAGE_ID", 1, kMaxId32));
    if (!image_line.emplace(id, il.number()).second) {
      il.fail("IMAGE_ID " + std::to_string(id) + " again (first on line " +
              std::to_string(image_line[id]) + ")");
    }
    SfmImage im;
    im.registered = true;
    double v[7];
    const char* names[7] = {"QW", "QX", "QY", "QZ", "TX", "TY", "TZ"};
    for (std::size_t k = 0; k < 7; ++k) v[k] = il.real(1 + k, names[k]);
    im.pose.rotation = Eigen::Quaterniond(v[0], v[1], v[2], v[3]);
    if (!(im.pose.rotation.norm() > 0.5 && im.pose.rotation.norm() < 2)) {
      il.fail("the rotation quaternion is far from unit length");
    }
    im.pose.translation = {v[4], v[5], v[6]};
    const auto cam = static_cast<std::uint32_t>(il.integer(8, "CAMERA_ID", 1, kMaxId32));
    const auto c = camera_index.find(cam);
    if (c == camera_index.end()) {
      il.fail("CAMERA_ID " + std::to_string(cam) + " is not in " + cameras_name);
    }
    im.camera = c->second;
    const std::string_view first = il.word(9, "NAME");
    im.name =
        std::string(il.line().substr(static_cast<std::size_t>(first.data() - il.line().data())));
    while (!im.name.empty() && (im.name.back() == ' ' || im.name.back() == '\t'))
      im.name.pop_back();
    if (!il.next(true)) il.fail("image " + std::to_string(id) + " has no POINTS2D line after it");
    const auto& w = il.words();
    if (w.size() % 3 != 0) {
      il.fail("POINTS2D needs 3 numbers per keypoint (X Y POINT3D_ID), the line has " +
              std::to_string(w.size()));
    }
    std::vector<std::uint64_t> ids(w.size() / 3);
    im.points.resize(w.size() / 3);
    for (std::size_t k = 0; k < ids.size(); ++k) {
      im.points[k] = {il.real(3 * k, "X"), il.real(3 * k + 1, "Y")};
      ids[k] =
          w[3 * k + 2] == "-1" ? 0 : il.integer(3 * k + 2, "POINT3D_ID (or -1)", 1, kMaxPointId);
    }
    r.images.push_back(std::move(im));
    refs.push_back(std::move(ids));
    points_line.push_back(il.number());
    out.image_ids.push_back(id);
  }
  {
    const auto index = index_by_id(out.image_ids);
    std::vector<std::uint32_t> ids_copy = out.image_ids;
    permute(refs, ids_copy, index);
    ids_copy = out.image_ids;
    permute(points_line, ids_copy, index);
    permute(r.images, out.image_ids, index);
  }
  std::unordered_map<std::uint32_t, std::uint32_t> image_index;
  for (std::size_t i = 0; i < out.image_ids.size(); ++i) {
    image_index[out.image_ids[i]] = static_cast<std::uint32_t>(i);
  }

  Lines pl(points3d, points3d_name);
  std::unordered_map<std::uint64_t, std::uint64_t> point_line;
  while (pl.next()) {
    const std::uint64_t id = pl.integer(0, "POINT3D_ID", 1, kMaxPointId);
    if (!point_line.emplace(id, pl.number()).second) {
      pl.fail("POINT3D_ID " + std::to_string(id) + " again (first on line " +
              std::to_string(point_line[id]) + ")");
    }
    if (r.points.size() >= kMaxId32) pl.fail("too many points");
    SfmPoint p;
    p.position = {pl.real(1, "X"), pl.real(2, "Y"), pl.real(3, "Z")};
    p.color.r = static_cast<std::uint8_t>(pl.integer(4, "R", 0, 255));
    p.color.g = static_cast<std::uint8_t>(pl.integer(5, "G", 0, 255));
    p.color.b = static_cast<std::uint8_t>(pl.integer(6, "B", 0, 255));
    p.error = pl.real(7, "ERROR");
    const std::size_t n = pl.words().size();
    if (n < 8 || (n - 8) % 2 != 0) {
      pl.fail("TRACK needs 2 numbers per element (IMAGE_ID POINT2D_IDX), the line has " +
              std::to_string(n < 8 ? 0 : n - 8));
    }
    for (std::size_t k = 8; k < n; k += 2) {
      const auto image_id = static_cast<std::uint32_t>(pl.integer(k, "IMAGE_ID", 1, kMaxId32));
      const auto it = image_index.find(image_id);
      if (it == image_index.end()) {
        pl.fail("the track names IMAGE_ID " + std::to_string(image_id) + ", not in " + images_name);
      }
      const std::uint64_t kp = pl.integer(k + 1, "POINT2D_IDX", 0, kMaxId32);
      const std::vector<std::uint64_t>& image_refs = refs[it->second];
      if (kp >= image_refs.size()) {
        pl.fail("the track names POINT2D_IDX " + std::to_string(kp) + " of IMAGE_ID " +
                std::to_string(image_id) + ", which has " + std::to_string(image_refs.size()) +
                " keypoints");
      }
      if (image_refs[kp] != id) {
        pl.fail("the track names keypoint " + std::to_string(kp) + " of IMAGE_ID " +
                std::to_string(image_id) + ", but " + images_name + ":" +
                std::to_string(points_line[it->second]) + " gives it POINT3D_ID " +
                (image_refs[kp] == 0 ? std::string("-1") : std::to_string(image_refs[kp])));
      }
      p.track.push_back({it->second, static_cast<std::uint32_t>(kp)});
    }
    r.points.push_back(std::move(p));
    out.point_ids.push_back(id);
  }
  const auto point_index = index_by_id(out.point_ids);
  permute(r.points, out.point_ids, point_index);

  // Every keypoint's POINT3D_ID must exist, and its track must list the keypoint exactly once.
  std::vector<std::size_t> listed(r.points.size(), 0);
  for (std::size_t i = 0; i < r.images.size(); ++i) {
    SfmImage& im = r.images[i];
    im.point3d.assign(im.points.size(), kInvalidId);
    for (std::size_t k = 0; k < refs[i].size(); ++k) {
      if (refs[i][k] == 0) continue;
      const auto it = point_index.find(refs[i][k]);
      if (it == point_index.end()) {
        throw IoError(images_name, PositionKind::Line, points_line[i],
                      "keypoint " + std::to_string(k) + " names POINT3D_ID " +
                          std::to_string(refs[i][k]) + ", not in " + points3d_name);
      }
      im.point3d[k] = it->second;
      ++listed[it->second];
    }
  }
  for (std::size_t p = 0; p < r.points.size(); ++p) {
    if (listed[p] != r.points[p].track.size()) {
      throw IoError(points3d_name, PositionKind::Line, point_line[out.point_ids[p]],
                    "the track of POINT3D_ID " + std::to_string(out.point_ids[p]) + " lists " +
                        std::to_string(r.points[p].track.size()) + " elements but " +
                        std::to_string(listed[p]) + " keypoints in " + images_name +
                        " name it (an element twice, or one missing)");
    }
  }
  return out;
}

ColmapTextModel read_colmap_text(const std::string& folder) {
  const std::string base = folder.empty() ? std::string(".") : folder;
  const std::string c = base + "/cameras.txt", i = base + "/images.txt", p = base + "/points3D.txt";
  const std::string cameras = read_whole(c);  // in order: the first missing file is named
  const std::string images = read_whole(i);
  const std::string points = read_whole(p);
  return parse_colmap_text(cameras, images, points, c, i, p);
}

}  // namespace cloudforge
