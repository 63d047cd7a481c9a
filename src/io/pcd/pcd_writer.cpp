// PCD writer: builds the field list from the cloud's arrays, then streams records.
#include <cstring>
#include <limits>

extern "C" {
#include <lzf.h>
}

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "io/atomic_file.hpp"
#include "io/field_codec.hpp"
#include "io/pcd/pcd_header.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

using io::detail::PcdField;

// One output field and where its values come from: value i at base + i * stride.
struct Source {
  PcdField field;
  const std::byte* base;
  std::size_t stride;
  bool packed_color = false;
};

const std::byte* as_bytes(const void* p) {
  return static_cast<const std::byte*>(p);
}

struct Layout {
  std::vector<Source> sources;
  std::vector<std::uint32_t> packed_colors;  // owns the bytes of the rgb/rgba source
  std::vector<Eigen::Vector3d> true_points;  // origin + point of a shifted cloud (F 8 x y z)
  std::size_t point_size = 0;
};

Layout plan_layout(const PointCloud& cloud) {
  Layout layout;
  auto add = [&](std::string name, ScalarType type, std::size_t count, const void* base,
                 std::size_t stride) {
    layout.sources.push_back(
        {{std::move(name), type, count, layout.point_size}, as_bytes(base), stride});
    layout.point_size += scalar_size(type) * count;
  };
  const char* axes[] = {"x", "y", "z"};
  if (cloud.has_origin()) {  // the global shift restored (docs/FORMATS.md)
    layout.true_points.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      layout.true_points[i] = cloud.origin + cloud.points[i].cast<double>();
    }
    for (int k = 0; k < 3; ++k) {
      add(axes[k], ScalarType::Float64, 1,
          reinterpret_cast<const double*>(layout.true_points.data()) + k, 24);
    }
  } else {
    for (int k = 0; k < 3; ++k) {
      add(axes[k], ScalarType::Float32, 1, reinterpret_cast<const float*>(cloud.points.data()) + k,
          12);
    }
  }
  if (cloud.has_normals()) {
    const char* names[] = {"normal_x", "normal_y", "normal_z"};
    for (int k = 0; k < 3; ++k) {
      add(names[k], ScalarType::Float32, 1,
          reinterpret_cast<const float*>(cloud.normals.data()) + k, 12);
    }
  }
  const Attribute* alpha = cloud.extra.find("alpha");
  const bool use_alpha = cloud.has_colors() && alpha != nullptr &&
                         alpha->type == ScalarType::UInt8 && alpha->count == 1;
  if (cloud.has_colors()) {
    layout.packed_colors.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Rgb8 c = cloud.colors[i];
      const std::uint32_t a = use_alpha ? std::to_integer<std::uint32_t>(alpha->bytes[i]) : 255u;
      layout.packed_colors[i] = a << 24 | std::uint32_t{c.r} << 16 | std::uint32_t{c.g} << 8 | c.b;
    }
    // PCL's PointXYZRGB declares rgb as F 4, PointXYZRGBA declares rgba as U 4.
    add(use_alpha ? "rgba" : "rgb", use_alpha ? ScalarType::UInt32 : ScalarType::Float32, 1,
        layout.packed_colors.data(), 4);
    layout.sources.back().packed_color = true;
  }
  if (cloud.has_intensity()) add("intensity", ScalarType::Float32, 1, cloud.intensity.data(), 4);
  for (const auto& entry : cloud.extra) {
    if (use_alpha && entry.name == "alpha") continue;
    const Attribute& a = entry.attribute;
    add(entry.name, a.type, a.count, a.bytes.data(), a.element_stride());
  }
  return layout;
}

constexpr std::size_t kChunkPoints = 1 << 16;

void write_binary(io::detail::AtomicFile& out, const Layout& layout, std::size_t n,
                  const Progress& progress) {
  std::vector<std::byte> buffer(std::min(n, kChunkPoints) * layout.point_size);
  for (std::size_t begin = 0; begin < n; begin += kChunkPoints) {
    const std::size_t end = std::min(n, begin + kChunkPoints);
    parallel_for(end - begin, 4096, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        std::byte* record = buffer.data() + i * layout.point_size;
        for (const Source& s : layout.sources) {
          std::memcpy(record + s.field.offset, s.base + (begin + i) * s.stride, s.field.bytes());
        }
      }
    });
    out.write(buffer.data(), (end - begin) * layout.point_size);
    progress.check_cancelled();
    progress.update(static_cast<double>(end) / static_cast<double>(n), "writing PCD");
  }
}

void write_compressed(io::detail::AtomicFile& out, const Layout& layout, std::size_t n,
                      const std::string& path) {
  const std::size_t raw_size = n * layout.point_size;
  if (layout.point_size != 0 && n > std::numeric_limits<std::uint32_t>::max() / layout.point_size) {
    throw InvalidArgument("encoding",
                          "binary_compressed holds at most 4 GiB of point data; write " + path +
                              " as binary instead");
  }
  std::vector<std::byte> raw(raw_size);
  std::size_t block = 0;
  for (const Source& s : layout.sources) {
    const std::size_t bytes = s.field.bytes();
    std::byte* dst = raw.data() + block;
    parallel_for(n, 1 << 14, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i)
        std::memcpy(dst + i * bytes, s.base + i * s.stride, bytes);
    });
    block += bytes * n;
  }
  // LZF worst case grows incompressible data by 1/32; leave room so compression never fails.
  std::vector<std::byte> packed(raw_size + raw_size / 16 + 64);
  std::uint32_t sizes[2] = {0, static_cast<std::uint32_t>(raw_size)};
  if (raw_size > 0) {
    sizes[0] = lzf_compress(raw.data(), static_cast<unsigned>(raw_size), packed.data(),
                            static_cast<unsigned>(packed.size()));
    if (sizes[0] == 0) throw IoError(path, "LZF compression failed");
  }
  out.write(sizes, sizeof(sizes));
  out.write(packed.data(), sizes[0]);
}

void write_ascii(io::detail::AtomicFile& out, const Layout& layout, std::size_t n,
                 const Progress& progress) {
  for (std::size_t begin = 0; begin < n; begin += kChunkPoints) {
    const std::size_t end = std::min(n, begin + kChunkPoints);
    const std::size_t pieces = (end - begin + 4095) / 4096;
    std::vector<std::string> text(pieces);
    parallel_for(pieces, 1, [&](std::size_t pb, std::size_t pe) {
      for (std::size_t piece = pb; piece < pe; ++piece) {
        std::string& s = text[piece];
        const std::size_t lo = begin + piece * 4096, hi = std::min(end, lo + 4096);
        for (std::size_t i = lo; i < hi; ++i) {
          bool first = true;
          for (const Source& src : layout.sources) {
            const std::byte* value = src.base + i * src.stride;
            for (std::size_t c = 0; c < src.field.count; ++c) {
              if (!first) s += ' ';
              first = false;
              const ScalarType type = src.packed_color ? ScalarType::UInt32 : src.field.type;
              io::detail::append_scalar(s, type, value + c * scalar_size(type));
            }
          }
          s += '\n';
        }
      }
    });
    for (const std::string& s : text) out.write(s);
    progress.check_cancelled();
    progress.update(static_cast<double>(end) / static_cast<double>(n), "writing PCD");
  }
}

}  // namespace

void write_pcd(const std::string& path, const PointCloud& cloud, const PcdWriteOptions& options) {
  cloud.validate();
  if (options.encoding == Encoding::BinaryBigEndian) {
    throw InvalidArgument("encoding", "PCD has ascii, binary and binary_compressed data only");
  }
  const Layout layout = plan_layout(cloud);
  io::detail::PcdHeader header;
  for (const Source& s : layout.sources) header.fields.push_back(s.field);
  header.points = cloud.size();
  header.width = cloud.is_organized() ? cloud.width : static_cast<std::uint32_t>(cloud.size());
  header.height = cloud.is_organized() ? cloud.height : 1;
  header.viewpoint = cloud.sensor_pose;
  // VIEWPOINT in true coordinates, like x y z (identity, "no pose", stays identity).
  if (cloud.has_origin() && !cloud.sensor_pose.isApprox(Eigen::Isometry3f::Identity(), 0.0f)) {
    header.viewpoint.translation() =
        (cloud.sensor_pose.translation().cast<double>() + cloud.origin).cast<float>();
  }
  header.data = options.encoding;

  io::detail::AtomicFile out(path, {.force = options.force});
  out.write(io::detail::format_pcd_header(header));
  switch (options.encoding) {
    case Encoding::Binary:
      write_binary(out, layout, cloud.size(), options.progress);
      break;
    case Encoding::Compressed:
      write_compressed(out, layout, cloud.size(), path);
      break;
    default:
      write_ascii(out, layout, cloud.size(), options.progress);
      break;
  }
  out.commit();
}

}  // namespace cloudforge
