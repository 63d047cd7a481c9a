// PCD reader: header, then the data section decoded column by column into the cloud's arrays.
#include <algorithm>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>

extern "C" {
#include <lzf.h>
}

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "core/fresh_array.hpp"
#include "io/direct_read.hpp"
#include "io/field_codec.hpp"
#include "io/global_shift.hpp"
#include "io/mapped_file.hpp"
#include "io/pcd/pcd_header.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

using io::detail::PcdField;
using io::detail::PcdHeader;

constexpr std::size_t kGrain = 1 << 14;  // points per parallel chunk

// Where the values of one field live in the decoded data: value i at base + i * stride.
struct Column {
  const std::byte* base = nullptr;
  std::size_t stride = 0;
  const std::byte* at(std::size_t i) const { return base + i * stride; }
};

// Which cloud array each header field feeds.
struct FieldRoles {
  int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1, color = -1, intensity = -1;
  std::vector<std::size_t> extras;
};

bool is_packed_color(const PcdField& f) {
  return (f.name == "rgb" || f.name == "rgba") && f.count == 1 && scalar_size(f.type) == 4;
}

FieldRoles assign_roles(const PcdHeader& h, const std::string& file, bool require_xyz) {
  FieldRoles r;
  int* xyz_normal[] = {&r.x, &r.y, &r.z, &r.nx, &r.ny, &r.nz};
  const char* names[] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    const PcdField& f = h.fields[i];
    if (f.name == "_") continue;  // padding
    bool taken = false;
    for (int k = 0; k < 6 && !taken; ++k) {
      if (f.name == names[k] && f.count == 1) *xyz_normal[k] = static_cast<int>(i), taken = true;
    }
    if (!taken && r.color < 0 && is_packed_color(f)) r.color = static_cast<int>(i), taken = true;
    if (!taken && f.name == "intensity" && f.count == 1)
      r.intensity = static_cast<int>(i), taken = true;
    if (!taken) r.extras.push_back(i);
  }
  if ((r.x < 0 || r.y < 0 || r.z < 0) && require_xyz) {
    throw IoError(file, PositionKind::Line, h.fields_line,
                  "the header has no x y z fields (FIELDS must name x, y and z)");
  }
  // Without all three (a descriptor PCD), any of x y z present is an extra field like the rest.
  if (r.x < 0 || r.y < 0 || r.z < 0) {
    for (int* c : {&r.x, &r.y, &r.z}) {
      if (*c >= 0) r.extras.push_back(static_cast<std::size_t>(*c)), *c = -1;
    }
    std::sort(r.extras.begin(), r.extras.end());
  }
  // Normals are only normals when all three exist; otherwise keep what is there as extras.
  if (r.nx < 0 || r.ny < 0 || r.nz < 0) {
    for (int* n : {&r.nx, &r.ny, &r.nz}) {
      if (*n >= 0) r.extras.push_back(static_cast<std::size_t>(*n)), *n = -1;
    }
    std::sort(r.extras.begin(), r.extras.end());
  }
  return r;
}

// Fills out[i * out_stride + component] with the field's values as float.
void extract_floats(Column c, ScalarType type, std::size_t n, float* out, std::size_t out_stride) {
  parallel_for(n, kGrain, [&](std::size_t b, std::size_t e) {
    if (type == ScalarType::Float32) {
      for (std::size_t i = b; i < e; ++i) std::memcpy(out + i * out_stride, c.at(i), 4);
    } else {
      for (std::size_t i = b; i < e; ++i) {
        out[i * out_stride] = static_cast<float>(load_as_double(type, c.at(i)));
      }
    }
  });
}

void extract_vectors(const PcdHeader& h, const std::vector<Column>& cols, int ix, int iy, int iz,
                     std::vector<Eigen::Vector3f>& out) {
  const std::size_t n = h.points;
  core::detail::allocate_array(out, n);
  if (n == 0) return;  // empty arrays have null data: no pointer arithmetic on them
  float* dst = reinterpret_cast<float*>(out.data());
  const PcdField& fx = h.fields[ix];
  const bool contiguous_floats =
      fx.type == ScalarType::Float32 && h.fields[iy].type == ScalarType::Float32 &&
      h.fields[iz].type == ScalarType::Float32 && cols[iy].base == cols[ix].base + 4 &&
      cols[iz].base == cols[ix].base + 8 && cols[ix].stride == cols[iy].stride;
  if (contiguous_floats) {
    const Column c = cols[ix];
    if (c.stride == 12) {  // the record is exactly x y z: one straight copy
      parallel_for(n, kGrain * 8, [&](std::size_t b, std::size_t e) {
        std::memcpy(dst + 3 * b, c.at(b), 12 * (e - b));
      });
    } else {
      parallel_for(n, kGrain, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) std::memcpy(dst + 3 * i, c.at(i), 12);
      });
    }
    return;
  }
  extract_floats(cols[ix], fx.type, n, dst, 3);
  extract_floats(cols[iy], h.fields[iy].type, n, dst + 1, 3);
  extract_floats(cols[iz], h.fields[iz].type, n, dst + 2, 3);
}

// True for coordinate types that hold more digits than float (F 8, I/U 4 and 8).
bool is_wide(ScalarType type) {
  return type != ScalarType::Float32 && scalar_size(type) >= 4;
}

// The global shift (docs/FORMATS.md): with wide x y z fields and a coordinate beyond
// kShiftThreshold, rewrites `points` relative to the returned origin; otherwise leaves them.
Eigen::Vector3d shift_points(const PcdHeader& h, const std::vector<Column>& cols,
                             const FieldRoles& r, std::vector<Eigen::Vector3f>& points) {
  const ScalarType tx = h.fields[r.x].type, ty = h.fields[r.y].type, tz = h.fields[r.z].type;
  if (!is_wide(tx) && !is_wide(ty) && !is_wide(tz)) return Eigen::Vector3d::Zero();
  const Column cx = cols[r.x], cy = cols[r.y], cz = cols[r.z];
  const auto scan = parallel_reduce(
      h.points, kGrain, io::detail::ShiftScan{},
      [&](std::size_t b, std::size_t e) {
        io::detail::ShiftScan part;
        for (std::size_t i = b; i < e; ++i) {
          part.add(load_as_double(tx, cx.at(i)), load_as_double(ty, cy.at(i)),
                   load_as_double(tz, cz.at(i)));
        }
        return part;
      },
      [](io::detail::ShiftScan a, const io::detail::ShiftScan& later) {
        a.append(later);
        return a;
      });
  const Eigen::Vector3d origin = scan.origin();
  if ((origin.array() == 0.0).all()) return origin;
  parallel_for(h.points, kGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      points[i] = {io::detail::shifted(load_as_double(tx, cx.at(i)), origin.x()),
                   io::detail::shifted(load_as_double(ty, cy.at(i)), origin.y()),
                   io::detail::shifted(load_as_double(tz, cz.at(i)), origin.z())};
    }
  });
  return origin;
}

// Unpacks PCL's packed colour (0xAARRGGBB in a 4-byte field of any type); keeps a non-opaque
// alpha of an `rgba` field as the extra field "alpha".
void extract_colors(const PcdHeader& h, Column c, const PcdField& f, PointCloud& cloud) {
  const std::size_t n = h.points;
  core::detail::allocate_array(cloud.colors, n);
  std::vector<std::uint8_t> alpha(f.name == "rgba" ? n : 0);
  parallel_for(n, kGrain, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      std::uint32_t v;
      std::memcpy(&v, c.at(i), 4);
      cloud.colors[i] = {static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 8),
                         static_cast<std::uint8_t>(v)};
      if (!alpha.empty()) alpha[i] = static_cast<std::uint8_t>(v >> 24);
    }
  });
  if (std::any_of(alpha.begin(), alpha.end(), [](std::uint8_t a) { return a != 255; })) {
    Attribute& a = cloud.extra.add("alpha", ScalarType::UInt8, 1, 0);
    a.bytes.resize(n);
    std::memcpy(a.bytes.data(), alpha.data(), n);
  }
}

void extract_extra(const PcdHeader& h, Column c, const PcdField& f, PointCloud& cloud) {
  Attribute& a = cloud.extra.add(f.name, f.type, f.count, 0);
  const std::size_t bytes = f.bytes();
  core::detail::allocate_array(a.bytes, h.points * bytes);
  std::byte* dst = a.bytes.data();
  parallel_for(h.points, kGrain, [&](std::size_t b, std::size_t e) {
    if (c.stride == bytes) {
      std::memcpy(dst + b * bytes, c.at(b), (e - b) * bytes);
    } else {
      for (std::size_t i = b; i < e; ++i) std::memcpy(dst + i * bytes, c.at(i), bytes);
    }
  });
}

std::vector<Column> record_columns(const PcdHeader& h, const std::byte* data) {
  std::vector<Column> cols;
  for (const PcdField& f : h.fields) {
    cols.push_back({data ? data + f.offset : nullptr, h.point_size});  // null: no points
  }
  return cols;
}

// binary_compressed stores each field's values contiguously (field-major).
std::vector<Column> field_major_columns(const PcdHeader& h, const std::byte* data) {
  std::vector<Column> cols;
  std::size_t start = 0;
  for (const PcdField& f : h.fields) {
    cols.push_back({data ? data + start : nullptr, f.bytes()});  // null: no points
    start += f.bytes() * h.points;
  }
  return cols;
}

std::string pts(std::size_t n) {
  return std::to_string(n);
}

// Throws unless the file holds the POINTS * point_size bytes the header promises.
void check_binary_size(const PcdHeader& h, std::size_t file_size, const std::string& file) {
  const std::size_t available = file_size - h.data_offset;
  if (h.point_size != 0 && h.points > available / h.point_size) {
    throw IoError(file, PositionKind::Byte, h.data_offset,
                  "POINTS says " + pts(h.points) + " (" + pts(h.point_size) +
                      " bytes each) but DATA holds " + pts(available) + " bytes, enough for " +
                      pts(available / h.point_size) + " points");
  }
}

const std::byte* check_binary(const PcdHeader& h, std::span<const std::byte> bytes,
                              const std::string& file) {
  check_binary_size(h, bytes.size(), file);
  return h.points == 0 ? nullptr : bytes.data() + h.data_offset;
}

std::vector<std::byte> decompress(const PcdHeader& h, std::span<const std::byte> bytes,
                                  const std::string& file) {
  const std::size_t start = h.data_offset;
  if (h.points == 0 || h.point_size == 0) return {};
  if (bytes.size() - start < 8) {
    throw IoError(file, PositionKind::Byte, start,
                  "binary_compressed data is truncated: expected the 8-byte size prefix");
  }
  std::uint32_t packed = 0, unpacked = 0;
  std::memcpy(&packed, bytes.data() + start, 4);
  std::memcpy(&unpacked, bytes.data() + start + 4, 4);
  const std::size_t expected = h.points * h.point_size;
  if (h.point_size != 0 && h.points > std::numeric_limits<std::uint32_t>::max() / h.point_size) {
    throw IoError(file, PositionKind::Byte, start, "POINTS is too large for binary_compressed");
  }
  if (unpacked != expected) {
    throw IoError(file, PositionKind::Byte, start + 4,
                  "binary_compressed holds " + pts(unpacked) +
                      " bytes but POINTS=" + pts(h.points) + " needs " + pts(expected));
  }
  if (packed > bytes.size() - start - 8) {
    throw IoError(file, PositionKind::Byte, start,
                  "binary_compressed says " + pts(packed) + " compressed bytes but the file has " +
                      pts(bytes.size() - start - 8) + " after the size prefix");
  }
  std::vector<std::byte> out;
  if (expected == 0) return out;
  // LZF cannot expand data by more than ~100x; a larger claim is a lie, not worth allocating for.
  if (packed == 0 || expected / packed > 104) {
    throw IoError(file, PositionKind::Byte, start, "binary_compressed sizes are inconsistent");
  }
  core::detail::allocate_array(out, expected);
  const unsigned got =
      lzf_decompress(bytes.data() + start + 8, packed, out.data(), static_cast<unsigned>(expected));
  if (got != expected) {
    throw IoError(file, PositionKind::Byte, start + 8,
                  "binary_compressed data is corrupt (LZF decompression failed)");
  }
  return out;
}

struct LineRef {
  std::size_t offset, length, number;
};

// Parses the ascii data lines into point records laid out like binary data.
std::vector<std::byte> parse_ascii(const PcdHeader& h, std::span<const std::byte> bytes,
                                   const std::string& file) {
  io::detail::LineScanner scanner(bytes.subspan(h.data_offset));
  std::vector<LineRef> lines;
  std::string_view line;
  const char* base = reinterpret_cast<const char*>(bytes.data());
  while (scanner.next(line)) {
    if (io::detail::trim(line).empty()) continue;
    const std::size_t number = h.data_line + scanner.line_number();
    if (lines.size() == h.points) {
      throw IoError(file, PositionKind::Line, number,
                    "DATA holds more lines than POINTS=" + pts(h.points));
    }
    lines.push_back({static_cast<std::size_t>(line.data() - base), line.size(), number});
  }
  if (lines.size() < h.points) {
    throw IoError(
        file, PositionKind::Line, h.data_line + scanner.line_number(),
        "POINTS says " + pts(h.points) + " but DATA holds " + pts(lines.size()) + " lines");
  }
  std::size_t values_per_line = 0;
  for (const PcdField& f : h.fields) values_per_line += f.count;

  std::vector<std::byte> records(h.points * h.point_size);
  std::mutex error_mutex;
  std::size_t error_line = std::numeric_limits<std::size_t>::max();
  std::string error_message;
  parallel_for(lines.size(), 4096, [&](std::size_t b, std::size_t e) {
    std::vector<std::string_view> tokens;
    for (std::size_t i = b; i < e; ++i) {
      const LineRef& ref = lines[i];
      io::detail::split_tokens(std::string_view(base + ref.offset, ref.length), tokens);
      std::string problem;
      if (tokens.size() != values_per_line) {
        problem = "expected " + pts(values_per_line) + " values, found " + pts(tokens.size());
      }
      std::size_t t = 0;
      std::byte* record = records.data() + i * h.point_size;
      for (const PcdField& f : h.fields) {
        for (std::size_t c = 0; c < f.count && problem.empty(); ++c, ++t) {
          std::byte* out = record + f.offset + c * scalar_size(f.type);
          bool ok = io::detail::parse_scalar(tokens[t], f.type, out);
          // PCL prints a packed float rgb as its integer bit pattern.
          if (is_packed_color(f) && f.type == ScalarType::Float32 &&
              tokens[t].find_first_of(".eEnN") == std::string_view::npos) {
            ok = io::detail::parse_scalar(tokens[t], ScalarType::UInt32, out);
          }
          if (!ok) {
            problem = "field '" + f.name + "': expected a " + std::string(scalar_name(f.type)) +
                      " value, got '" + std::string(tokens[t].substr(0, 40)) + "'";
          }
        }
      }
      if (!problem.empty()) {
        std::lock_guard lock(error_mutex);
        if (ref.number < error_line) error_line = ref.number, error_message = problem;
        return;  // this chunk's first error is its earliest
      }
    }
  });
  if (!error_message.empty()) throw IoError(file, PositionKind::Line, error_line, error_message);
  return records;
}

void describe(const PcdHeader& h, FileDescription* d) {
  if (d == nullptr) return;
  *d = {};
  d->format = FileFormat::Pcd;
  d->encoding = h.data;
  d->version = h.version;
  for (const PcdField& f : h.fields) d->fields.push_back({f.name, f.type, f.count, false});
  d->points = h.points;
  d->width = h.width;
  d->height = h.height;
  d->comments = h.comments;
}

}  // namespace

PointCloud parse_pcd(std::span<const std::byte> bytes, std::string_view name,
                     FileDescription* description, const PcdReadOptions& options) {
  const Progress& progress = options.progress;
  const std::string file(name);
  const PcdHeader h = io::detail::parse_pcd_header(bytes, file);
  const FieldRoles roles = assign_roles(h, file, options.require_xyz);
  progress.update(0.0, "reading PCD");

  std::vector<std::byte> decoded;
  std::vector<Column> cols;
  if (h.data == Encoding::Binary) {
    cols = record_columns(h, check_binary(h, bytes, file));
  } else if (h.data == Encoding::Compressed) {
    decoded = decompress(h, bytes, file);
    cols = field_major_columns(h, decoded.data());
  } else {
    decoded = parse_ascii(h, bytes, file);
    cols = record_columns(h, decoded.data());
  }
  progress.check_cancelled();
  progress.update(0.5, "decoding fields");

  PointCloud cloud;
  if (roles.x >= 0) {
    extract_vectors(h, cols, roles.x, roles.y, roles.z, cloud.points);
    cloud.origin = shift_points(h, cols, roles, cloud.points);
  } else {
    core::detail::allocate_array(cloud.points, h.points);  // no positions: NaN, as PCL leaves them
    std::fill(cloud.points.begin(), cloud.points.end(),
              Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  }
  if (roles.nx >= 0) extract_vectors(h, cols, roles.nx, roles.ny, roles.nz, cloud.normals);
  if (roles.color >= 0) extract_colors(h, cols[roles.color], h.fields[roles.color], cloud);
  if (roles.intensity >= 0) {
    core::detail::allocate_array(cloud.intensity, h.points);
    extract_floats(cols[roles.intensity], h.fields[roles.intensity].type, h.points,
                   cloud.intensity.data(), 1);
  }
  for (std::size_t i : roles.extras) extract_extra(h, cols[i], h.fields[i], cloud);
  cloud.width = h.width;
  cloud.height = h.height;
  cloud.sensor_pose = h.viewpoint;
  // The sensor pose is relative to the origin, like the points; identity means "none" and stays.
  if (cloud.has_origin() && !cloud.sensor_pose.isApprox(Eigen::Isometry3f::Identity(), 0.0f)) {
    cloud.sensor_pose.translation() =
        (cloud.sensor_pose.translation().cast<double>() - cloud.origin).cast<float>();
  }
  describe(h, description);
  progress.update(1.0, "done");
  return cloud;
}

namespace {

// The most common large file, binary x y z floats and nothing else, is read straight into the
// points array: one copy from the page cache instead of a read and a copy.
std::optional<PointCloud> read_plain_xyz(const std::string& path, FileDescription* description) {
  const auto head = io::detail::read_head(path, 64 * 1024);
  if (!head || head->bytes.empty()) return std::nullopt;  // the general path reports why
  PcdHeader h;
  try {
    h = io::detail::parse_pcd_header(head->bytes, path);
  } catch (const IoError&) {
    return std::nullopt;  // e.g. a header beyond 64 KiB: the general path decides
  }
  const auto is_float = [&](std::size_t i, const char* name) {
    return h.fields[i].name == name && h.fields[i].type == ScalarType::Float32 &&
           h.fields[i].count == 1;
  };
  if (h.data != Encoding::Binary || h.fields.size() != 3 || !is_float(0, "x") ||
      !is_float(1, "y") || !is_float(2, "z")) {
    return std::nullopt;
  }
  check_binary_size(h, head->file_size, path);
  PointCloud cloud;
  core::detail::allocate_array(cloud.points, h.points);
  io::detail::read_range(path, h.data_offset, h.points * 12, cloud.points.data());
  cloud.width = h.width;
  cloud.height = h.height;
  cloud.sensor_pose = h.viewpoint;
  describe(h, description);
  return cloud;
}

}  // namespace

PointCloud read_pcd(const std::string& path, FileDescription* description,
                    const PcdReadOptions& options) {
  if (auto plain = read_plain_xyz(path, description)) return std::move(*plain);
  const io::detail::MappedFile file(path);
  return parse_pcd(file.bytes(), path, description, options);
}

}  // namespace cloudforge
