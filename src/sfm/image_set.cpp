// The image folder scan: which files are photographs, their sizes, and one camera per group.
#include "cloudforge/sfm/image_set.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <tuple>

#include "cloudforge/core/error.hpp"
#include "sfm/exif_info.hpp"

namespace cloudforge {
namespace {

namespace fs = std::filesystem;
using sfm::detail::ExifInfo;

// JPEG, PNG or TIFF from the first bytes; nullopt for anything else (PNM, EXR, non-images).
std::optional<ImageFormat> photo_format(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 16> head{};
  in.read(head.data(), head.size());
  const auto got = static_cast<std::size_t>(in.gcount());
  if (got < 4) return std::nullopt;
  try {
    const ImageFormat f = detect_image_format(
        std::span<const std::byte>(reinterpret_cast<const std::byte*>(head.data()), got), path);
    if (f == ImageFormat::Jpeg || f == ImageFormat::Png || f == ImageFormat::Tiff) return f;
  } catch (const IoError&) {
  }
  return std::nullopt;
}

// What makes two images share a camera.
using GroupKey = std::tuple<int, std::string, std::string, double, std::uint32_t, std::uint32_t>;

SfmCamera guessed_camera(CameraModel model, std::uint32_t w, std::uint32_t h, double f) {
  SfmCamera c;
  c.model = model;
  c.width = w;
  c.height = h;
  const double cx = w / 2.0, cy = h / 2.0;
  switch (model) {
    case CameraModel::SimplePinhole:
      c.params = {f, cx, cy};
      break;
    case CameraModel::Pinhole:
      c.params = {f, f, cx, cy};
      break;
    case CameraModel::SimpleRadial:
      c.params = {f, cx, cy, 0};
      break;
    case CameraModel::Radial:
      c.params = {f, cx, cy, 0, 0};
      break;
    case CameraModel::OpenCV:
      c.params = {f, f, cx, cy, 0, 0, 0, 0};
      break;
  }
  return c;
}

void check_options(const ImageSetOptions& o) {
  if (!(o.default_focal_factor > 0) || !std::isfinite(o.default_focal_factor)) {
    throw InvalidArgument("default_focal_factor", "must be a positive number");
  }
  if (o.max_pixels == 0) throw InvalidArgument("max_pixels", "must be at least 1");
}

}  // namespace

ImageSet scan_image_folder(const std::string& folder, const ImageSetOptions& options) {
  check_options(options);
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw IoError(folder, "not a folder");
  ImageSet set;
  set.folder = folder;

  std::string k_path = options.k_file;
  if (k_path.empty()) {
    const fs::path k = fs::path(folder) / "K.txt";
    if (fs::is_regular_file(k, ec)) k_path = k.string();
  } else if (k_path == "none") {
    k_path.clear();
  }
  std::optional<Eigen::Matrix3d> k;
  if (!k_path.empty()) k = read_k_file(k_path);

  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    names.push_back(e.path().filename().string());
  }
  if (ec) throw IoError(folder, "cannot list the folder: " + ec.message());
  std::sort(names.begin(), names.end());

  std::vector<ExifInfo> exif;
  for (const std::string& name : names) {
    const std::string path = (fs::path(folder) / name).string();
    if (!fs::is_regular_file(path, ec)) {
      set.notes.push_back(name + ": skipped (not a regular file)");
      continue;
    }
    if (!k_path.empty() && fs::equivalent(path, k_path, ec)) continue;
    const std::optional<ImageFormat> format = photo_format(path);
    if (!format) {
      set.notes.push_back(name + ": skipped (not a JPEG, PNG or TIFF image)");
      continue;
    }
    ExifInfo info;
    try {
      info = sfm::detail::read_exif_info(path);
      if (info.width == 0 || info.height == 0) throw IoError(path, "no image size in its header");
      if (static_cast<std::uint64_t>(info.width) * info.height > options.max_pixels) {
        throw IoError(path, std::to_string(info.width) + " x " + std::to_string(info.height) +
                                " pixels is over max_pixels");
      }
    } catch (const IoError& e) {
      if (!options.skip_unreadable) throw;
      set.notes.push_back(name + ": skipped (" + e.detail() + ")");
      continue;
    }
    ImageSetEntry entry;
    entry.name = name;
    entry.path = path;
    entry.format = *format;
    entry.width = info.width;
    entry.height = info.height;
    scaled_size(info.width, info.height, options.max_image_size, entry.scaled_width,
                entry.scaled_height);
    entry.make = info.make;
    entry.model = info.model;
    entry.focal_mm = info.focal_mm;
    set.images.push_back(std::move(entry));
    exif.push_back(info);
  }
  if (set.images.empty()) throw IoError(folder, "no JPEG, PNG or TIFF images in the folder");
  if (options.single_camera) {
    for (const ImageSetEntry& e : set.images) {
      if (e.width != set.images[0].width || e.height != set.images[0].height) {
        throw InvalidArgument("single_camera", e.name + " is " + std::to_string(e.width) + " x " +
                                                   std::to_string(e.height) + " but " +
                                                   set.images[0].name + " is " +
                                                   std::to_string(set.images[0].width) + " x " +
                                                   std::to_string(set.images[0].height));
      }
    }
  }

  // Cameras at the stored size, then scaled. The K.txt applies to the first image's size.
  std::map<GroupKey, std::uint32_t> groups;
  std::size_t defaulted = 0, k_mismatch = 0;
  for (std::size_t i = 0; i < set.images.size(); ++i) {
    ImageSetEntry& e = set.images[i];
    const bool use_k = k && e.width == set.images[0].width && e.height == set.images[0].height;
    if (k && !use_k) ++k_mismatch;
    bool from_35mm = false;
    const double exif_f =
        use_k ? 0 : sfm::detail::exif_focal_pixels(exif[i], e.width, e.height, from_35mm);
    e.focal_source = use_k ? FocalSource::KFile
                     : exif_f > 0
                         ? (from_35mm ? FocalSource::Exif35mm : FocalSource::ExifFocalPlane)
                         : FocalSource::Default;
    if (e.focal_source == FocalSource::Default) ++defaulted;
    // One camera per K.txt size, whatever the EXIF says; else per make, model, focal and size.
    GroupKey key =
        options.single_camera ? GroupKey{0, "", "", 0.0, 0u, 0u}
        : use_k               ? GroupKey{-1, "", "", 0.0, e.width, e.height}
                              : GroupKey{
                      static_cast<int>(e.focal_source), e.make, e.model, exif_f, e.width, e.height};
    auto [it, fresh] = groups.try_emplace(key, static_cast<std::uint32_t>(set.cameras.size()));
    if (fresh) {
      SfmCamera c;
      if (use_k) {
        c.model = CameraModel::Pinhole;
        c.width = e.width;
        c.height = e.height;
        c.params = {(*k)(0, 0), (*k)(1, 1), (*k)(0, 2), (*k)(1, 2)};
      } else {
        const double f = exif_f > 0 ? exif_f
                                    : options.default_focal_factor *
                                          static_cast<double>(std::max(e.width, e.height));
        c = guessed_camera(options.model, e.width, e.height, f);
      }
      set.cameras.push_back(scale_camera(c, e.scaled_width, e.scaled_height));
    }
    e.camera = it->second;
  }
  if (k_mismatch > 0) {
    set.notes.push_back(
        "warning: " + k_path + " applies to " + std::to_string(set.images[0].width) + " x " +
        std::to_string(set.images[0].height) + " images only; " + std::to_string(k_mismatch) +
        " image(s) of other sizes use EXIF or the " + "default focal length");
  }
  if (defaulted > 0) {
    set.notes.push_back("warning: " + std::to_string(defaulted) +
                        " image(s) without a usable EXIF focal length: f = " +
                        std::to_string(options.default_focal_factor) +
                        " * max(width, height), to be refined by bundle adjustment");
  }
  return set;
}

}  // namespace cloudforge
