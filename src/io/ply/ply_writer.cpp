// PLY writing: rows are assembled column by column into ~1 MiB blocks and written through an
// AtomicFile, so the target is replaced only by a complete file.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "io/atomic_file.hpp"
#include "io/field_codec.hpp"
#include "io/ply/ply_header.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

using io::detail::copy_strided;

constexpr std::size_t kBlockBytes = std::size_t{1} << 20;  // one write per block
constexpr std::size_t kAsciiRowsPerBlock = 16384;

// One vertex property: where its value for vertex i lives in memory.
struct WriteColumn {
  std::string name;
  ScalarType type = ScalarType::Float32;
  const std::byte* src = nullptr;  // value of vertex 0
  std::size_t src_step = 0;        // bytes from one vertex to the next
};

// What the vertex element of the file is made of.
struct VertexSource {
  const std::vector<Eigen::Vector3f>* points = nullptr;
  const std::vector<Eigen::Vector3f>* normals = nullptr;
  const std::vector<Rgb8>* colors = nullptr;
  const std::vector<float>* intensity = nullptr;  // clouds only
  const AttributeMap* extra = nullptr;
  // origin + point in double, written instead of `points` for a shifted cloud
  const std::vector<Eigen::Vector3d>* true_points = nullptr;
};

// Address `offset` bytes into an array; null for an empty array (no arithmetic on null).
const std::byte* at_offset(const void* base, std::size_t offset) {
  return base == nullptr ? nullptr : static_cast<const std::byte*>(base) + offset;
}

void add_vector_columns(std::vector<WriteColumn>& out, const std::vector<Eigen::Vector3f>& v,
                        const char* const (&names)[3]) {
  for (std::size_t lane = 0; lane < 3; ++lane) {
    out.push_back({names[lane], ScalarType::Float32, at_offset(v.data(), lane * sizeof(float)),
                   sizeof(Eigen::Vector3f)});
  }
}

// An extra "alpha" of one uint8 per point goes beside the colours as PLY's alpha.
const Attribute* colour_alpha(const VertexSource& s) {
  if (s.colors == nullptr || s.colors->empty()) return nullptr;
  const Attribute* alpha = s.extra->find("alpha");
  if (alpha == nullptr || alpha->type != ScalarType::UInt8 || alpha->count != 1) return nullptr;
  return alpha;
}

void check_extra_name(const std::string& name) {
  const bool blank = name.empty() || name.find_first_of(" \t\r\n") != std::string::npos;
  if (blank) {
    throw InvalidArgument("extra", "attribute name \"" + name + "\" cannot be a PLY property name");
  }
}

// Meshes do not validate their extras; an undersized one must not be read past its end.
void check_extra_sizes(const VertexSource& s) {
  const std::size_t n = s.points->size();
  for (const auto& entry : *s.extra) {
    const Attribute& a = entry.attribute;
    if (a.bytes.size() != n * a.element_stride()) {
      throw InvalidArgument(entry.name, "holds " + std::to_string(a.element_count()) +
                                            " elements but there are " + std::to_string(n) +
                                            " vertices");
    }
  }
}

void add_extra_columns(std::vector<WriteColumn>& out, const VertexSource& s,
                       const Attribute* alpha) {
  for (const auto& entry : *s.extra) {
    const Attribute& a = entry.attribute;
    if (&a == alpha) continue;
    check_extra_name(entry.name);
    for (std::size_t c = 0; c < a.count; ++c) {
      std::string name = a.count == 1 ? entry.name : entry.name + "_" + std::to_string(c);
      out.push_back({std::move(name), a.type, at_offset(a.bytes.data(), c * a.value_size()),
                     a.element_stride()});
    }
  }
}

void check_unique_names(const std::vector<WriteColumn>& columns) {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (columns[i].name == columns[j].name) {
        throw InvalidArgument("extra", "attribute \"" + columns[i].name +
                                           "\" clashes with another PLY vertex property");
      }
    }
  }
}

std::vector<WriteColumn> vertex_columns(const VertexSource& s) {
  check_extra_sizes(s);
  std::vector<WriteColumn> columns;
  if (s.true_points != nullptr) {
    const char* axes[3] = {"x", "y", "z"};
    for (std::size_t lane = 0; lane < 3; ++lane) {
      columns.push_back({axes[lane], ScalarType::Float64,
                         at_offset(s.true_points->data(), lane * sizeof(double)),
                         sizeof(Eigen::Vector3d)});
    }
  } else {
    add_vector_columns(columns, *s.points, {"x", "y", "z"});
  }
  if (s.normals != nullptr && !s.normals->empty()) {
    add_vector_columns(columns, *s.normals, {"nx", "ny", "nz"});
  }
  const Attribute* alpha = colour_alpha(s);
  if (s.colors != nullptr && !s.colors->empty()) {
    const char* names[3] = {"red", "green", "blue"};
    for (std::size_t lane = 0; lane < 3; ++lane) {
      columns.push_back(
          {names[lane], ScalarType::UInt8, at_offset(s.colors->data(), lane), sizeof(Rgb8)});
    }
    if (alpha != nullptr) columns.push_back({"alpha", ScalarType::UInt8, alpha->bytes.data(), 1});
  }
  if (s.intensity != nullptr && !s.intensity->empty()) {
    columns.push_back(
        {"intensity", ScalarType::Float32, at_offset(s.intensity->data(), 0), sizeof(float)});
  }
  add_extra_columns(columns, s, alpha);
  check_unique_names(columns);
  return columns;
}

// ---------------------------------------------------------------------------------------------
// Header.

std::string_view format_keyword(Encoding encoding) {
  switch (encoding) {
    case Encoding::Ascii:
      return "ascii";
    case Encoding::Binary:
      return "binary_little_endian";
    case Encoding::BinaryBigEndian:
      return "binary_big_endian";
    case Encoding::Compressed:
      break;
  }
  throw InvalidArgument("encoding",
                        "PLY has no compressed encoding (use ascii, binary or "
                        "binary big endian)");
}

// Index type of the face lists: int, or uint when the vertex count needs it.
ScalarType index_type(std::size_t vertices) {
  constexpr auto kIntMax = static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max());
  return vertices > kIntMax ? ScalarType::UInt32 : ScalarType::Int32;
}

// One comment line per line of `comment`, since a newline would end the header line.
void append_comments(std::string& header, const std::string& comment) {
  std::size_t start = 0;
  while (start < comment.size()) {
    const std::size_t end = std::min(comment.find_first_of("\r\n", start), comment.size());
    if (end > start) header += "comment " + comment.substr(start, end - start) + "\n";
    start = end + 1;
  }
}

struct FaceShape {
  std::size_t count = 0;
  bool uvs = false;
  ScalarType index = ScalarType::Int32;
};

std::string make_header(Encoding encoding, const std::string& comment, std::size_t vertices,
                        const std::vector<WriteColumn>& columns, const FaceShape* faces) {
  std::string h = "ply\nformat ";
  h += format_keyword(encoding);
  h += " 1.0\n";
  append_comments(h, comment);
  h += "element vertex " + std::to_string(vertices) + "\n";
  for (const WriteColumn& c : columns) {
    h += "property ";
    h += io::detail::ply_type_name(c.type);
    h += " " + c.name + "\n";
  }
  if (faces != nullptr) {
    h += "element face " + std::to_string(faces->count) + "\n";
    h += "property list uchar ";
    h += io::detail::ply_type_name(faces->index);
    h += " vertex_indices\n";
    if (faces->uvs) h += "property list uchar float texcoord\n";
  }
  h += "end_header\n";
  return h;
}

// ---------------------------------------------------------------------------------------------
// Vertex rows.

template <bool Swap>
void fill_column(const WriteColumn& c, std::size_t first, std::size_t rows, std::byte* dst,
                 std::size_t row_stride) {
  const std::byte* src = c.src + first * c.src_step;
  switch (scalar_size(c.type)) {
    case 1:
      return copy_strided<1, Swap>(src, c.src_step, dst, row_stride, rows);
    case 2:
      return copy_strided<2, Swap>(src, c.src_step, dst, row_stride, rows);
    case 4:
      return copy_strided<4, Swap>(src, c.src_step, dst, row_stride, rows);
    default:
      return copy_strided<8, Swap>(src, c.src_step, dst, row_stride, rows);
  }
}

bool big_endian_output(Encoding encoding) {
  return encoding == Encoding::BinaryBigEndian;
}
bool needs_swap(Encoding encoding) {
  return big_endian_output(encoding) != (std::endian::native == std::endian::big);
}

void write_binary_vertices(io::detail::AtomicFile& file, const std::vector<WriteColumn>& columns,
                           std::size_t n, Encoding encoding, const Progress& progress) {
  std::vector<std::size_t> offsets;
  std::size_t stride = 0;
  for (const WriteColumn& c : columns) {
    offsets.push_back(stride);
    stride += scalar_size(c.type);
  }
  const std::size_t rows_per_block = std::max<std::size_t>(1, kBlockBytes / stride);
  std::vector<std::byte> block(std::min(n, rows_per_block) * stride);
  const bool swap = needs_swap(encoding);
  for (std::size_t first = 0; first < n; first += rows_per_block) {
    progress.check_cancelled();
    const std::size_t rows = std::min(rows_per_block, n - first);
    for (std::size_t k = 0; k < columns.size(); ++k) {
      std::byte* dst = block.data() + offsets[k];
      if (swap) {
        fill_column<true>(columns[k], first, rows, dst, stride);
      } else {
        fill_column<false>(columns[k], first, rows, dst, stride);
      }
    }
    file.write(block.data(), rows * stride);
    progress.update(static_cast<double>(first + rows) / static_cast<double>(n), "writing vertices");
  }
}

// Formats row blocks in parallel, then writes them in order, so the output never depends on
// the thread count.
template <typename FormatRow>
void write_ascii_rows(io::detail::AtomicFile& file, std::size_t n, const Progress& progress,
                      std::string_view what, const FormatRow& format_row) {
  const std::size_t blocks_per_batch = std::max<std::size_t>(2, 2 * thread_limit());
  const std::size_t rows_per_batch = blocks_per_batch * kAsciiRowsPerBlock;
  std::vector<std::string> texts(blocks_per_batch);
  for (std::size_t batch = 0; batch < n; batch += rows_per_batch) {
    progress.check_cancelled();
    const std::size_t batch_rows = std::min(rows_per_batch, n - batch);
    const std::size_t blocks = (batch_rows + kAsciiRowsPerBlock - 1) / kAsciiRowsPerBlock;
    parallel_for(blocks, 1, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t b = b0; b < b1; ++b) {
        std::string& text = texts[b];
        text.clear();
        const std::size_t lo = batch + b * kAsciiRowsPerBlock;
        const std::size_t hi = std::min(lo + kAsciiRowsPerBlock, batch + batch_rows);
        for (std::size_t i = lo; i < hi; ++i) format_row(text, i);
      }
    });
    for (std::size_t b = 0; b < blocks; ++b) file.write(texts[b]);
    progress.update(static_cast<double>(batch + batch_rows) / static_cast<double>(n), what);
  }
}

void write_ascii_vertices(io::detail::AtomicFile& file, const std::vector<WriteColumn>& columns,
                          std::size_t n, const Progress& progress) {
  write_ascii_rows(file, n, progress, "writing vertices", [&](std::string& text, std::size_t i) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      if (k > 0) text += ' ';
      io::detail::append_scalar(text, columns[k].type, columns[k].src + i * columns[k].src_step);
    }
    text += '\n';
  });
}

// ---------------------------------------------------------------------------------------------
// Face rows: list uchar int vertex_indices [, list uchar float texcoord].

template <typename T>
void put(std::byte*& out, T value, bool swap) {
  const std::byte* src = reinterpret_cast<const std::byte*>(&value);
  if (swap) {
    copy_strided<sizeof(T), true>(src, 0, out, 0, 1);
  } else {
    copy_strided<sizeof(T), false>(src, 0, out, 0, 1);
  }
  out += sizeof(T);
}

void write_binary_faces(io::detail::AtomicFile& file, const TriangleMesh& mesh, Encoding encoding,
                        const Progress& progress) {
  const bool uvs = !mesh.triangle_uvs.empty();
  const bool swap = needs_swap(encoding);
  const std::size_t row = 1 + 3 * sizeof(std::uint32_t) + (uvs ? 1 + 6 * sizeof(float) : 0);
  const std::size_t rows_per_block = kBlockBytes / row;
  std::vector<std::byte> block(std::min(mesh.triangles.size(), rows_per_block) * row);
  for (std::size_t first = 0; first < mesh.triangles.size(); first += rows_per_block) {
    progress.check_cancelled();
    const std::size_t rows = std::min(rows_per_block, mesh.triangles.size() - first);
    std::byte* out = block.data();
    for (std::size_t t = first; t < first + rows; ++t) {
      put<std::uint8_t>(out, 3, swap);
      for (std::uint32_t v : mesh.triangles[t]) put(out, v, swap);  // int and uint share bits
      if (!uvs) continue;
      put<std::uint8_t>(out, 6, swap);
      for (std::size_t c = 0; c < 3; ++c) {
        put(out, mesh.triangle_uvs[3 * t + c].x(), swap);
        put(out, mesh.triangle_uvs[3 * t + c].y(), swap);
      }
    }
    file.write(block.data(), rows * row);
  }
}

void write_ascii_faces(io::detail::AtomicFile& file, const TriangleMesh& mesh,
                       const Progress& progress) {
  const bool uvs = !mesh.triangle_uvs.empty();
  write_ascii_rows(file, mesh.triangles.size(), progress, "writing faces",
                   [&](std::string& text, std::size_t t) {
                     text += '3';
                     for (std::uint32_t v : mesh.triangles[t]) {
                       text += ' ';
                       io::detail::append_number(text, static_cast<std::uint64_t>(v));
                     }
                     if (uvs) {
                       text += " 6";
                       for (std::size_t c = 0; c < 3; ++c) {
                         for (float value : {mesh.triangle_uvs[3 * t + c].x(),
                                             mesh.triangle_uvs[3 * t + c].y()}) {
                           text += ' ';
                           io::detail::append_number(text, value);
                         }
                       }
                     }
                     text += '\n';
                   });
}

// ---------------------------------------------------------------------------------------------

// Classic PLY has no 64-bit integers (most readers refuse int64): such extras are written as
// int / uint when every value fits, else as double when every value is exact in one, else kept
// as int64 / uint64. Returns the map to write (`extra` itself when nothing changes).
const AttributeMap& narrow_64bit_extras(const AttributeMap& extra, AttributeMap& narrowed,
                                        const std::string& path, const WriteNotes& notes) {
  const auto is_64bit = [](const Attribute& a) {
    return a.type == ScalarType::Int64 || a.type == ScalarType::UInt64;
  };
  if (std::none_of(extra.begin(), extra.end(), [&](auto& e) { return is_64bit(e.attribute); })) {
    return extra;
  }
  for (const auto& entry : extra) {
    const Attribute& a = entry.attribute;
    if (!is_64bit(a)) {
      narrowed.add(entry.name, a.type, a.count, 0) = a;
      continue;
    }
    const bool is_signed = a.type == ScalarType::Int64;
    const std::size_t values = a.bytes.size() / a.value_size();
    bool fits_32 = true, exact_double = true;
    for (std::size_t i = 0; i < values && (fits_32 || exact_double); ++i) {
      std::int64_t sv = 0;
      std::uint64_t uv = 0;
      if (is_signed)
        std::memcpy(&sv, a.bytes.data() + 8 * i, 8);
      else
        std::memcpy(&uv, a.bytes.data() + 8 * i, 8);
      constexpr std::int64_t kExact = std::int64_t{1} << 53;
      if (is_signed) {
        fits_32 = fits_32 && sv >= std::numeric_limits<std::int32_t>::min() &&
                  sv <= std::numeric_limits<std::int32_t>::max();
        exact_double = exact_double && sv >= -kExact && sv <= kExact;
      } else {
        fits_32 = fits_32 && uv <= std::numeric_limits<std::uint32_t>::max();
        exact_double = exact_double && uv <= static_cast<std::uint64_t>(kExact);
      }
    }
    const ScalarType to = fits_32        ? (is_signed ? ScalarType::Int32 : ScalarType::UInt32)
                          : exact_double ? ScalarType::Float64
                                         : a.type;
    const std::size_t elements = values / a.count;
    if (to == a.type) {
      narrowed.add(entry.name, a.type, a.count, 0) = a;
      if (notes) {
        notes(path + ": field " + entry.name + " holds 64-bit integers no other PLY type stores " +
              "exactly; written as " + std::string(io::detail::ply_type_name(a.type)) +
              ", which many PLY readers do not accept");
      }
      continue;
    }
    Attribute& out = narrowed.add(entry.name, to, a.count, elements);
    for (std::size_t i = 0; i < elements; ++i) {
      for (std::size_t c = 0; c < a.count; ++c) out.set(i, c, a.get(i, c));
    }
    if (notes) {
      notes(path + ": field " + entry.name + " (" + std::string(scalar_name(a.type)) +
            ") written as PLY " + std::string(io::detail::ply_type_name(to)) +
            " (classic PLY has no 64-bit integers; every value is exact)");
    }
  }
  return narrowed;
}

void write_file(const std::string& path, VertexSource vertices, const TriangleMesh* mesh,
                const PlyWriteOptions& options) {
  AttributeMap narrowed;
  vertices.extra = &narrow_64bit_extras(*vertices.extra, narrowed, path, options.notes);
  const std::vector<WriteColumn> columns = vertex_columns(vertices);
  const std::size_t n = vertices.points->size();
  FaceShape shape;
  if (mesh != nullptr) {
    shape = {mesh->triangles.size(), !mesh->triangle_uvs.empty(), index_type(n)};
  }
  const std::string header = make_header(options.encoding, options.comment, n, columns,
                                         mesh != nullptr ? &shape : nullptr);
  io::detail::AtomicFile file(path, {.force = options.force});
  file.write(header);
  const bool ascii = options.encoding == Encoding::Ascii;
  if (ascii) {
    write_ascii_vertices(file, columns, n, options.progress);
  } else {
    write_binary_vertices(file, columns, n, options.encoding, options.progress);
  }
  if (mesh != nullptr) {
    if (ascii) {
      write_ascii_faces(file, *mesh, options.progress);
    } else {
      write_binary_faces(file, *mesh, options.encoding, options.progress);
    }
  }
  file.commit();
  options.progress.update(1.0, "written");
}

}  // namespace

void write_ply(const std::string& path, const PointCloud& cloud, const PlyWriteOptions& options) {
  format_keyword(options.encoding);  // rejects Compressed before anything is touched
  cloud.validate();
  VertexSource source{&cloud.points, &cloud.normals, &cloud.colors, &cloud.intensity, &cloud.extra};
  std::vector<Eigen::Vector3d> true_points;  // the global shift restored (docs/FORMATS.md)
  if (cloud.has_origin()) {
    true_points.resize(cloud.size());
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      true_points[i] = cloud.origin + cloud.points[i].cast<double>();
    }
    source.true_points = &true_points;
  }
  write_file(path, source, nullptr, options);
}

void write_ply(const std::string& path, const TriangleMesh& mesh, const PlyWriteOptions& options) {
  format_keyword(options.encoding);
  mesh.validate();
  const VertexSource source{&mesh.vertices, &mesh.vertex_normals, &mesh.vertex_colors, nullptr,
                            &mesh.vertex_extra};
  write_file(path, source, &mesh, options);
}

}  // namespace cloudforge
