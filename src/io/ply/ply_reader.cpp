// PLY reading: the header (ply_header.cpp) decides a column plan; binary vertex rows are decoded
// straight from the mapped file, column by column over cache-sized blocks, in parallel.
// The plan and the decoders are in ply_vertex_layout, the binary and ascii row sources in
// ply_row_sources.hpp, the faces in ply_faces; here the body reader and the entry points.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "core/fresh_array.hpp"
#include "io/direct_read.hpp"
#include "io/mapped_file.hpp"
#include "io/ply/ply_faces.hpp"
#include "io/ply/ply_header.hpp"
#include "io/ply/ply_row_sources.hpp"
#include "io/ply/ply_values.hpp"
#include "io/ply/ply_vertex_layout.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

using core::detail::allocate_array;

using io::detail::PlyElement;
using io::detail::PlyHeader;
using io::detail::PlyProperty;

using io::detail::ply::allocate;
using io::detail::ply::AsciiRowSource;
using io::detail::ply::AsciiText;
using io::detail::ply::BinarySource;
using io::detail::ply::bind;
using io::detail::ply::BoundLayout;
using io::detail::ply::build_vertex_layout;
using io::detail::ply::decode_rows;
using io::detail::ply::FaceArrays;
using io::detail::ply::FaceBuilder;
using io::detail::ply::FaceLayout;
using io::detail::ply::FaceRowReader;
using io::detail::ply::kNoProperty;
using io::detail::ply::pack_row;
using io::detail::ply::read_simple_faces;
using io::detail::ply::ReadTarget;
using io::detail::ply::skip_row;
using io::detail::ply::StripRowReader;
using io::detail::ply::VertexArrays;
using io::detail::ply::VertexLayout;

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points are packed float triples");

constexpr std::size_t kAsciiRowsPerTask = 4096;

// ---------------------------------------------------------------------------------------------
// The body reader: walks the elements in header order.

struct PlyContents {
  VertexArrays vertices;
  FaceArrays faces;
};

// Sequential ascii rows, blank lines skipped.
class AsciiLines {
 public:
  explicit AsciiLines(const AsciiText& text) : text_(text), scanner_(text.data) {}

  bool next_row(std::string_view& line) {
    while (scanner_.next(line)) {
      if (!io::detail::trim(line).empty()) return true;
    }
    return false;
  }
  std::size_t offset() const { return scanner_.offset(); }

  [[noreturn]] void fail_at_end(const PlyElement& element, std::uint64_t rows_read) const {
    throw IoError(std::string(text_.file), PositionKind::Line,
                  text_.header_lines + scanner_.line_number() + 1,
                  "file ends after " + std::to_string(rows_read) + " of " +
                      std::to_string(element.count) + " " + element.name + " lines");
  }

 private:
  const AsciiText& text_;
  io::detail::LineScanner scanner_;
};

// Keeps the first (lowest-row) error of a parallel ascii parse, so errors are deterministic.
class FirstError {
 public:
  void record(std::size_t row) {
    std::lock_guard lock(mutex_);
    if (row < row_) {
      row_ = row;
      error_ = std::current_exception();
    }
  }
  void rethrow_if_any() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::mutex mutex_;
  std::size_t row_ = kNoProperty;
  std::exception_ptr error_;
};

class PlyBodyReader {
 public:
  PlyBodyReader(std::span<const std::byte> bytes, std::string_view file, ReadTarget target,
                bool keep_faces, const Progress& progress)
      : bytes_(bytes),
        file_(file),
        header_(io::detail::parse_ply_header(bytes, file)),
        target_(target),
        keep_faces_(keep_faces),
        progress_(progress),
        pos_(header_.data_offset),
        text_{as_text(bytes.subspan(header_.data_offset)), header_.header_lines, file},
        lines_(text_) {
    const PlyElement* vertex = header_.find("vertex");
    vertex_count_ = vertex != nullptr ? vertex->count : 0;
  }

  const PlyHeader& header() const { return header_; }

  PlyContents read() {
    for (const PlyElement& element : header_.elements) {
      progress_.check_cancelled();
      if (element.name == "vertex") {
        read_vertices(element);
      } else if (element.name == "face") {
        read_faces(element);
      } else if (element.name == "tristrips") {
        read_strips(element);
      } else {
        skip_element(element);
      }
      progress_.update(fraction_done(), "reading " + element.name);
    }
    return std::move(contents_);
  }

 private:
  static std::string_view as_text(std::span<const std::byte> bytes) {
    return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
  }
  bool is_ascii() const { return header_.encoding == Encoding::Ascii; }
  bool swap() const {
    const bool file_big = header_.encoding == Encoding::BinaryBigEndian;
    return file_big != (std::endian::native == std::endian::big);
  }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  double fraction_done() const {
    const std::size_t done = is_ascii() ? header_.data_offset + lines_.offset() : pos_;
    return bytes_.empty() ? 1.0 : static_cast<double>(done) / static_cast<double>(bytes_.size());
  }

  [[noreturn]] void fail_header(const PlyElement& element, const std::string& message) const {
    throw IoError(std::string(file_), PositionKind::Line, element.line, message);
  }
  [[noreturn]] void fail_byte(std::size_t at, const std::string& message) const {
    throw IoError(std::string(file_), PositionKind::Byte, at, message);
  }

  // Binary: a declared count must fit the bytes left at `min_row` bytes per row.
  void check_binary_count(const PlyElement& element, std::size_t min_row) const {
    if (min_row == 0 || element.count <= remaining() / min_row) return;
    const std::uint64_t needed = element.count * min_row;  // exact when it does not overflow
    const bool overflow = needed / min_row != element.count;
    fail_byte(pos_,
              "expected " + (overflow ? std::string("more than 2^64") : std::to_string(needed)) +
                  " bytes for " + element.name + " data, file has " + std::to_string(remaining()));
  }

  // Ascii: a row of `tokens` values takes at least 2 * tokens bytes (value, separator or newline).
  std::size_t ascii_row_bound(std::size_t min_tokens) const {
    const std::size_t left = text_.data.size() - lines_.offset() + 1;
    return min_tokens == 0 ? 0 : left / (2 * min_tokens);
  }

  void read_vertices(const PlyElement& element) {
    std::optional<VertexLayout> layout = build_vertex_layout(element, target_);
    if (!layout) fail_header(element, "element vertex has no x, y and z scalar properties");
    if (is_ascii()) {
      read_vertices_ascii(element, *layout);
    } else {
      read_vertices_binary(element, *layout);
    }
  }

  void read_vertices_binary(const PlyElement& element, const VertexLayout& layout) {
    check_binary_count(element, element.min_binary_row_size());
    const auto n = static_cast<std::size_t>(element.count);
    allocate(layout, n, contents_.vertices);
    if (n == 0) return;  // empty arrays have no addresses to bind
    const BoundLayout bound = bind(layout, contents_.vertices, swap());
    if (!element.has_lists()) {
      decode_rows(bytes_.data() + pos_, layout.stride, n, swap(), bound, progress_);
      pos_ += n * layout.stride;
      return;
    }
    // Lists make rows variable-sized: gather the scalars into fixed rows first.
    std::vector<std::byte> packed;
    allocate_array(packed, n * layout.stride);
    BinarySource source(bytes_, pos_, swap(), file_);
    for (std::size_t i = 0; i < n; ++i) {
      if ((i & 0xFFFF) == 0) progress_.check_cancelled();
      pack_row(source, element, packed.data() + i * layout.stride);
    }
    pos_ = source.position();
    decode_rows(packed.data(), layout.stride, n, swap(), bound, progress_);
  }

  void read_vertices_ascii(const PlyElement& element, const VertexLayout& layout) {
    const std::vector<std::string_view> rows = collect_ascii_rows(element);
    const std::size_t n = rows.size();
    std::vector<std::byte> packed;
    allocate_array(packed, n * layout.stride);
    FirstError first_error;
    parallel_for(n, kAsciiRowsPerTask, [&](std::size_t begin, std::size_t end) {
      progress_.check_cancelled();
      AsciiRowSource source(text_, element.name);
      for (std::size_t i = begin; i < end; ++i) {
        try {
          source.load(rows[i]);
          pack_row(source, element, packed.data() + i * layout.stride);
          source.end_row();
        } catch (const IoError&) {
          first_error.record(i);
          return;
        }
      }
    });
    first_error.rethrow_if_any();
    allocate(layout, n, contents_.vertices);
    if (n == 0) return;
    decode_rows(packed.data(), layout.stride, n, false, bind(layout, contents_.vertices, false),
                progress_);
  }

  std::vector<std::string_view> collect_ascii_rows(const PlyElement& element) {
    std::vector<std::string_view> rows;
    rows.reserve(
        std::min<std::uint64_t>(element.count, ascii_row_bound(element.properties.size())));
    std::string_view line;
    while (rows.size() < element.count) {
      if (!lines_.next_row(line)) lines_.fail_at_end(element, rows.size());
      rows.push_back(line);
    }
    return rows;
  }

  FaceLayout plan_faces(const PlyElement& element) const {
    FaceLayout layout;
    for (std::size_t i = 0; i < element.properties.size(); ++i) {
      const PlyProperty& p = element.properties[i];
      const bool is_index = p.name == "vertex_indices" || p.name == "vertex_index";
      if (is_index && layout.indices == kNoProperty) {
        if (!p.is_list || is_floating(p.type)) {
          fail_header(element, "face property " + p.name + " must be a list of integers");
        }
        layout.indices = i;
      } else if (p.name == "texcoord" && p.is_list) {
        layout.texcoords = i;
      }
    }
    if (layout.indices == kNoProperty) {
      fail_header(element, "element face has no vertex_indices list");
    }
    return layout;
  }

  // The fewest bytes (binary) or values (ascii) a face row takes: indices need 3 corners.
  static std::size_t min_face_row(const PlyElement& element, const FaceLayout& layout, bool ascii) {
    std::size_t size = 0;
    for (std::size_t i = 0; i < element.properties.size(); ++i) {
      const PlyProperty& p = element.properties[i];
      const std::size_t unit = ascii ? 1 : scalar_size(p.is_list ? p.count_type : p.type);
      size += unit;
      if (i == layout.indices) size += 3 * (ascii ? 1 : scalar_size(p.type));
    }
    return size;
  }

  void read_faces(const PlyElement& element) {
    const FaceLayout layout = plan_faces(element);
    FaceBuilder builder(vertex_count_, keep_faces_, contents_.faces);
    const bool with_uvs = layout.texcoords != kNoProperty;
    if (is_ascii()) {
      builder.reserve(std::min<std::uint64_t>(element.count,
                                              ascii_row_bound(min_face_row(element, layout, true))),
                      with_uvs);
      read_faces_ascii(element, layout, builder);
      return;
    }
    check_binary_count(element, min_face_row(element, layout, false));
    builder.reserve(element.count, with_uvs);
    if (!read_simple_faces_if_possible(element, builder)) {
      read_faces_binary(element, layout, builder);
    }
  }

  bool read_simple_faces_if_possible(const PlyElement& element, FaceBuilder& builder) {
    if (element.properties.size() != 1) return false;
    const PlyProperty& p = element.properties[0];
    if (p.count_type != ScalarType::UInt8) return false;
    if (p.type == ScalarType::Int32) {
      pos_ = swap() ? read_simple_faces<std::int32_t, true>(bytes_, pos_, element.count, builder,
                                                            file_, progress_)
                    : read_simple_faces<std::int32_t, false>(bytes_, pos_, element.count, builder,
                                                             file_, progress_);
      return true;
    }
    if (p.type == ScalarType::UInt32) {
      pos_ = swap() ? read_simple_faces<std::uint32_t, true>(bytes_, pos_, element.count, builder,
                                                             file_, progress_)
                    : read_simple_faces<std::uint32_t, false>(bytes_, pos_, element.count, builder,
                                                              file_, progress_);
      return true;
    }
    return false;
  }

  void read_faces_binary(const PlyElement& element, const FaceLayout& layout,
                         FaceBuilder& builder) {
    BinarySource source(bytes_, pos_, swap(), file_);
    FaceRowReader reader(element, layout, builder);
    for (std::uint64_t face = 0; face < element.count; ++face) {
      if ((face & 0xFFFF) == 0) progress_.check_cancelled();
      reader.read(source, face);
    }
    pos_ = source.position();
  }

  void read_faces_ascii(const PlyElement& element, const FaceLayout& layout, FaceBuilder& builder) {
    AsciiRowSource source(text_, element.name);
    FaceRowReader reader(element, layout, builder);
    std::string_view line;
    for (std::uint64_t face = 0; face < element.count; ++face) {
      if ((face & 0xFFFF) == 0) progress_.check_cancelled();
      if (!lines_.next_row(line)) lines_.fail_at_end(element, face);
      source.load(line);
      reader.read(source, face);
      source.end_row();
    }
  }

  void read_strips(const PlyElement& element) {
    std::size_t indices = kNoProperty;
    for (std::size_t i = 0; i < element.properties.size() && indices == kNoProperty; ++i) {
      const PlyProperty& p = element.properties[i];
      if (p.name == "vertex_indices" || p.name == "vertex_index") indices = i;
    }
    if (indices == kNoProperty || !element.properties[indices].is_list ||
        is_floating(element.properties[indices].type)) {
      fail_header(element, "element tristrips needs a vertex_indices list of integers");
    }
    FaceBuilder builder(vertex_count_, keep_faces_, contents_.faces);
    StripRowReader reader(element, indices, builder);
    if (is_ascii()) {
      AsciiRowSource source(text_, element.name);
      std::string_view line;
      for (std::uint64_t row = 0; row < element.count; ++row) {
        if (!lines_.next_row(line)) lines_.fail_at_end(element, row);
        source.load(line);
        reader.read(source, row);
        source.end_row();
      }
      return;
    }
    BinarySource source(bytes_, pos_, swap(), file_);
    for (std::uint64_t row = 0; row < element.count; ++row) {
      if ((row & 0xFFFF) == 0) progress_.check_cancelled();
      reader.read(source, row);
    }
    pos_ = source.position();
  }

  void skip_element(const PlyElement& element) {
    if (element.properties.empty()) return;  // rows without properties hold nothing
    if (is_ascii()) {
      AsciiRowSource source(text_, element.name);
      std::string_view line;
      for (std::uint64_t row = 0; row < element.count; ++row) {
        if (!lines_.next_row(line)) lines_.fail_at_end(element, row);
        source.load(line);
        skip_row(source, element);
        source.end_row();
      }
      return;
    }
    check_binary_count(element, element.min_binary_row_size());
    if (!element.has_lists()) {
      pos_ += static_cast<std::size_t>(element.count) * element.scalar_stride();
      return;
    }
    BinarySource source(bytes_, pos_, swap(), file_);
    for (std::uint64_t row = 0; row < element.count; ++row) skip_row(source, element);
    pos_ = source.position();
  }

  std::span<const std::byte> bytes_;
  std::string_view file_;
  PlyHeader header_;
  ReadTarget target_;
  bool keep_faces_;
  const Progress& progress_;
  std::size_t pos_;  // binary read position
  AsciiText text_;
  AsciiLines lines_;
  std::uint64_t vertex_count_ = 0;
  PlyContents contents_;
};

void describe(const PlyHeader& header, FileDescription& d) {
  d = FileDescription{};
  d.format = FileFormat::Ply;
  d.encoding = header.encoding;
  d.version = header.version;
  d.comments = header.comments;
  if (const PlyElement* vertex = header.find("vertex")) {
    for (const PlyProperty& p : vertex->properties) {
      d.fields.push_back({p.name, p.type, 1, p.is_list});
    }
    d.points = static_cast<std::size_t>(vertex->count);
  }
  if (const PlyElement* face = header.find("face")) d.faces = static_cast<std::size_t>(face->count);
  constexpr std::size_t kMaxWidth = std::numeric_limits<std::uint32_t>::max();
  d.width = static_cast<std::uint32_t>(std::min(d.points, kMaxWidth));
  d.height = 1;
}

PlyContents parse_contents(std::span<const std::byte> bytes, std::string_view name,
                           ReadTarget target, bool keep_faces, FileDescription* description,
                           const Progress& progress) {
  PlyBodyReader reader(bytes, name, target, keep_faces, progress);
  PlyContents contents = reader.read();
  if (description != nullptr) describe(reader.header(), *description);
  progress.update(1.0, "read");
  return contents;
}

}  // namespace

TriangleMesh parse_ply_mesh(std::span<const std::byte> bytes, std::string_view name,
                            FileDescription* description, const ReadOptions& options) {
  PlyContents c =
      parse_contents(bytes, name, ReadTarget::Mesh, true, description, options.progress);
  TriangleMesh mesh;
  c.vertices.wide_points = {};  // meshes keep float vertices (no origin; docs/FORMATS.md)
  mesh.vertices = std::move(c.vertices.points);
  mesh.vertex_normals = std::move(c.vertices.normals);
  mesh.vertex_colors = std::move(c.vertices.colors);
  mesh.vertex_extra = std::move(c.vertices.extra);
  mesh.triangles = std::move(c.faces.triangles);
  mesh.triangle_uvs = std::move(c.faces.uvs);
  return mesh;
}

PointCloud parse_ply_cloud(std::span<const std::byte> bytes, std::string_view name,
                           FileDescription* description, const ReadOptions& options) {
  PlyContents c =
      parse_contents(bytes, name, ReadTarget::Cloud, false, description, options.progress);
  PointCloud cloud;
  cloud.origin = io::detail::ply::shift_points(c.vertices);
  cloud.points = std::move(c.vertices.points);
  cloud.normals = std::move(c.vertices.normals);
  cloud.colors = std::move(c.vertices.colors);
  cloud.intensity = std::move(c.vertices.intensity);
  cloud.extra = std::move(c.vertices.extra);
  cloud.set_unorganized();
  return cloud;
}

TriangleMesh read_ply_mesh(const std::string& path, FileDescription* description,
                           const ReadOptions& options) {
  const io::detail::MappedFile file(path);
  return parse_ply_mesh(file.bytes(), path, description, options);
}

namespace {

// A binary little-endian file of float x y z vertices and nothing else is read straight into the
// points array: one copy from the page cache instead of a read and a copy.
std::optional<PointCloud> read_plain_xyz(const std::string& path, FileDescription* description) {
  const auto head = io::detail::read_head(path, 64 * 1024);
  if (!head || head->bytes.empty()) return std::nullopt;  // the general path reports why
  PlyHeader h;
  try {
    h = io::detail::parse_ply_header(head->bytes, path);
  } catch (const IoError&) {
    return std::nullopt;
  }
  if (std::endian::native != std::endian::little || h.encoding != Encoding::Binary ||
      h.elements.size() != 1 || h.elements[0].name != "vertex") {
    return std::nullopt;
  }
  const PlyElement& v = h.elements[0];
  const char* axes[] = {"x", "y", "z"};
  if (v.properties.size() != 3) return std::nullopt;
  for (int k = 0; k < 3; ++k) {
    const PlyProperty& p = v.properties[k];
    if (p.name != axes[k] || p.is_list || p.type != ScalarType::Float32) return std::nullopt;
  }
  if (v.count > (head->file_size - h.data_offset) / 12) return std::nullopt;  // let it say why
  PointCloud cloud;
  allocate_array(cloud.points, v.count);
  io::detail::read_range(path, h.data_offset, v.count * 12, cloud.points.data());
  cloud.set_unorganized();
  if (description != nullptr) describe(h, *description);
  return cloud;
}

}  // namespace

PointCloud read_ply_cloud(const std::string& path, FileDescription* description,
                          const ReadOptions& options) {
  if (auto plain = read_plain_xyz(path, description)) return std::move(*plain);
  const io::detail::MappedFile file(path);
  return parse_ply_cloud(file.bytes(), path, description, options);
}

}  // namespace cloudforge
