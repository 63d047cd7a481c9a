// COLMAP 3.8's text model, written as COLMAP writes it (17 significant digits, its header
// comments), each file atomically; and the sparse points as a PLY.
#include <cstdio>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "cloudforge/sfm/camera_models.hpp"
#include "cloudforge/sfm/colmap_text.hpp"
#include "io/atomic_file.hpp"

namespace cloudforge {
namespace {

// As an ostream with precision(17) prints a double (%g with 17 significant digits).
void put(std::string& s, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  s += buf;
}
void put(std::string& s, std::uint64_t v) {
  s += std::to_string(v);
}

void write_file(const std::string& path, const std::string& text) {
  io::detail::AtomicFile file(path);
  file.write(text);
  file.commit();
}

// The POINT3D_ID (index + 1, 0 = none) of every keypoint of every image, from the tracks, checked
// against SfmImage::point3d where that is filled.
std::vector<std::vector<std::uint64_t>> keypoint_points(const SfmReconstruction& r) {
  std::vector<std::vector<std::uint64_t>> ids(r.images.size());
  for (std::size_t i = 0; i < r.images.size(); ++i) ids[i].assign(r.images[i].points.size(), 0);
  for (std::size_t p = 0; p < r.points.size(); ++p) {
    for (const SfmObservation& o : r.points[p].track) {
      const std::string where = "point " + std::to_string(p) + "'s track";
      if (o.image >= r.images.size() || !r.images[o.image].registered) {
        throw InvalidArgument("reconstruction", where + " names image " + std::to_string(o.image) +
                                                    ", not a registered image");
      }
      if (o.keypoint >= ids[o.image].size()) {
        throw InvalidArgument("reconstruction", where + " names keypoint " +
                                                    std::to_string(o.keypoint) + " of image " +
                                                    std::to_string(o.image) + ", which has " +
                                                    std::to_string(ids[o.image].size()));
      }
      if (ids[o.image][o.keypoint] != 0) {
        throw InvalidArgument("reconstruction", "keypoint " + std::to_string(o.keypoint) +
                                                    " of image " + std::to_string(o.image) +
                                                    " is in two tracks (or twice in one)");
      }
      ids[o.image][o.keypoint] = p + 1;
    }
  }
  for (std::size_t i = 0; i < r.images.size(); ++i) {
    const SfmImage& im = r.images[i];
    if (im.point3d.empty() || !im.registered) continue;
    if (im.point3d.size() != im.points.size()) {
      throw InvalidArgument("reconstruction", "image " + std::to_string(i) +
                                                  ": point3d is neither empty nor points.size()");
    }
    for (std::size_t k = 0; k < im.point3d.size(); ++k) {
      const std::uint64_t want = im.point3d[k] == kInvalidId ? 0 : std::uint64_t{im.point3d[k]} + 1;
      if (want != ids[i][k]) {
        throw InvalidArgument("reconstruction", "image " + std::to_string(i) + " keypoint " +
                                                    std::to_string(k) +
                                                    ": point3d disagrees with the tracks");
      }
    }
  }
  return ids;
}

}  // namespace

void write_colmap_text(const std::string& folder, const SfmReconstruction& r) {
  const auto ids = keypoint_points(r);
  std::string cams =
      "# Camera list with one line of data per camera:\n"
      "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      "# Number of cameras: " +
      std::to_string(r.cameras.size()) + "\n";
  for (std::size_t c = 0; c < r.cameras.size(); ++c) {
    const SfmCamera& cam = r.cameras[c];
    if (cam.params.size() != camera_num_params(cam.model)) {
      throw InvalidArgument("reconstruction", "camera " + std::to_string(c) + " has " +
                                                  std::to_string(cam.params.size()) +
                                                  " parameters, its model takes " +
                                                  std::to_string(camera_num_params(cam.model)));
    }
    put(cams, c + 1);
    cams += ' ';
    cams += name_of<CameraModel>(kCameraModelNames, cam.model);
    cams += ' ' + std::to_string(cam.width) + ' ' + std::to_string(cam.height);
    for (double v : cam.params) {
      cams += ' ';
      put(cams, v);
    }
    cams += '\n';
  }

  std::size_t registered = 0, observations = 0;
  for (const SfmImage& im : r.images) registered += im.registered ? 1 : 0;
  for (const SfmPoint& p : r.points) observations += p.track.size();
  std::string imgs =
      "# Image list with two lines of data per image:\n"
      "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      "# Number of images: " +
      std::to_string(registered) + ", mean observations per image: ";
  put(imgs,
      registered == 0 ? 0.0 : static_cast<double>(observations) / static_cast<double>(registered));
  imgs += '\n';
  for (std::size_t i = 0; i < r.images.size(); ++i) {
    const SfmImage& im = r.images[i];
    if (!im.registered) continue;
    if (im.camera >= r.cameras.size()) {
      throw InvalidArgument("reconstruction", "image " + std::to_string(i) + " names camera " +
                                                  std::to_string(im.camera) + " of " +
                                                  std::to_string(r.cameras.size()));
    }
    if (im.name.empty() || im.name.find_first_of(" \t\r\n") != std::string::npos) {
      throw InvalidArgument("reconstruction", "image " + std::to_string(i) + " name '" + im.name +
                                                  "': COLMAP's text model needs a name without "
                                                  "blanks");
    }
    put(imgs, i + 1);
    const Eigen::Quaterniond& q = im.pose.rotation;
    for (double v : {q.w(), q.x(), q.y(), q.z(), im.pose.translation.x(), im.pose.translation.y(),
                     im.pose.translation.z()}) {
      imgs += ' ';
      put(imgs, v);
    }
    imgs += ' ' + std::to_string(im.camera + std::uint64_t{1}) + ' ' + im.name + '\n';
    for (std::size_t k = 0; k < im.points.size(); ++k) {
      if (k > 0) imgs += ' ';
      put(imgs, im.points[k].x());
      imgs += ' ';
      put(imgs, im.points[k].y());
      imgs += ' ';
      imgs += ids[i][k] == 0 ? std::string("-1") : std::to_string(ids[i][k]);
    }
    imgs += '\n';
  }

  std::string pts =
      "# 3D point list with one line of data per point:\n"
      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      "# Number of points: " +
      std::to_string(r.points.size()) + ", mean track length: ";
  put(pts, r.points.empty()
               ? 0.0
               : static_cast<double>(observations) / static_cast<double>(r.points.size()));
  pts += '\n';
  for (std::size_t p = 0; p < r.points.size(); ++p) {
    const SfmPoint& pt = r.points[p];
    put(pts, p + 1);
    for (double v : {pt.position.x(), pt.position.y(), pt.position.z()}) {
      pts += ' ';
      put(pts, v);
    }
    pts += ' ' + std::to_string(pt.color.r) + ' ' + std::to_string(pt.color.g) + ' ' +
           std::to_string(pt.color.b) + ' ';
    put(pts, pt.error);
    for (const SfmObservation& o : pt.track) {
      pts += ' ' + std::to_string(o.image + std::uint64_t{1}) + ' ' + std::to_string(o.keypoint);
    }
    pts += '\n';
  }
  const std::string base = folder.empty() ? std::string(".") : folder;
  write_file(base + "/cameras.txt", cams);
  write_file(base + "/images.txt", imgs);
  write_file(base + "/points3D.txt", pts);
}

PointCloud sparse_point_cloud(const SfmReconstruction& r) {
  PointCloud cloud;
  cloud.points.reserve(r.points.size());
  cloud.colors.reserve(r.points.size());
  for (const SfmPoint& p : r.points) {
    cloud.points.push_back(p.position.cast<float>());
    cloud.colors.push_back(p.color);
  }
  return cloud;
}

void write_sparse_ply(const std::string& path, const SfmReconstruction& r) {
  write_ply(path, sparse_point_cloud(r));
}

}  // namespace cloudforge
