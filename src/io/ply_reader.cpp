// PLY reading: the header (ply_header.cpp) decides a column plan; binary vertex rows are decoded
// straight from the mapped file, column by column over cache-sized blocks, in parallel.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/ply.hpp"
#include "io/field_codec.hpp"
#include "io/mapped_file.hpp"
#include "io/direct_read.hpp"
#include "core/fresh_array.hpp"
#include "io/ply_header.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

using detail::advise_huge_pages;
using detail::allocate_array;


using io_detail::load_value;
using io_detail::PlyElement;
using io_detail::PlyHeader;
using io_detail::PlyProperty;
using io_detail::with_scalar_type;

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points are packed float triples");
static_assert(sizeof(Rgb8) == 3, "colours are packed byte triples");

constexpr std::size_t kRowsPerTask = std::size_t{1} << 15;  // rows per parallel chunk
constexpr std::size_t kRowsPerPass = 1024;  // rows per column pass, so the block stays in cache
constexpr std::size_t kAsciiRowsPerTask = 4096;
constexpr std::size_t kNoProperty = std::numeric_limits<std::size_t>::max();

// Meshes have no intensity array, so there intensity stays an extra with its own type.
enum class ReadTarget : std::uint8_t { Cloud, Mesh };

std::string quoted(std::string_view s) {
  return "\"" + std::string(s) + "\"";
}

// ---------------------------------------------------------------------------------------------
// Value conversions used by the column decoders.

// Doubles beyond float range become infinities instead of an undefined conversion.
template <typename T>
float to_float(T v) {
  if constexpr (std::is_same_v<T, double>) {
    constexpr double max = std::numeric_limits<float>::max();
    if (v > max) return std::numeric_limits<float>::infinity();
    if (v < -max) return -std::numeric_limits<float>::infinity();
  }
  return static_cast<float>(v);
}

// uchar as stored; other integers scaled from their range; floats scaled from 0..1.
template <typename T>
std::uint8_t to_color8(T v) {
  if constexpr (std::is_same_v<T, std::uint8_t>) {
    return v;
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!(v > T(0))) return 0;  // also NaN
    if (v >= T(1)) return 255;
    return static_cast<std::uint8_t>(static_cast<double>(v) * 255.0 + 0.5);
  } else {
    if (v <= T(0)) return 0;
    constexpr double scale = 255.0 / static_cast<double>(std::numeric_limits<T>::max());
    return static_cast<std::uint8_t>(std::min(255.0, static_cast<double>(v) * scale + 0.5));
  }
}

// Integers as int64 (uint64 beyond its range saturates; it is out of any index range anyway).
template <typename T>
std::int64_t to_int64(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!(std::fabs(v) < 9.0e18)) return std::numeric_limits<std::int64_t>::max();
    return static_cast<std::int64_t>(v);
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    constexpr auto max = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
    return static_cast<std::int64_t>(std::min(v, max));
  } else {
    return static_cast<std::int64_t>(v);
  }
}

// ---------------------------------------------------------------------------------------------
// Vertex column plan: which array each scalar vertex property fills.

enum class Slot : std::uint8_t { Point, Normal, Color, Alpha, Intensity, Extra };

struct VertexColumn {
  Slot slot = Slot::Extra;
  std::size_t lane = 0;  // x/y/z or r/g/b index, or the component of an extra
  ScalarType type = ScalarType::Float32;
  std::size_t offset = 0;  // byte offset in a packed row of the element's scalars
  std::string extra_name;  // Slot::Alpha and Slot::Extra
};

struct ExtraSpec {
  std::string name;
  ScalarType type = ScalarType::Float32;
  std::size_t count = 1;
};

struct VertexLayout {
  std::vector<VertexColumn> columns;
  std::vector<ExtraSpec> extras;  // in file order
  bool normals = false;
  bool colors = false;
  bool intensity = false;
  std::size_t stride = 0;  // bytes per packed scalar row
};

using NameTriple = std::array<std::string_view, 3>;
constexpr std::array<NameTriple, 1> kPointNames{{{"x", "y", "z"}}};
constexpr std::array<NameTriple, 2> kNormalNames{
    {{"nx", "ny", "nz"}, {"normal_x", "normal_y", "normal_z"}}};
constexpr std::array<NameTriple, 3> kColorNames{
    {{"red", "green", "blue"}, {"diffuse_red", "diffuse_green", "diffuse_blue"}, {"r", "g", "b"}}};

class VertexLayoutBuilder {
 public:
  VertexLayoutBuilder(const PlyElement& element, ReadTarget target)
      : element_(element), target_(target) {
    for (const PlyProperty& p : element.properties) {
      if (p.is_list) continue;  // vertex lists are parsed and dropped
      VertexColumn column;
      column.type = p.type;
      column.offset = layout_.stride;
      layout_.stride += scalar_size(p.type);
      layout_.columns.push_back(column);
      names_.push_back(p.name);
      claimed_.push_back(false);
    }
  }

  // nullopt when the element lacks scalar x, y and z.
  std::optional<VertexLayout> build() {
    if (!claim_triple(kPointNames, Slot::Point)) return std::nullopt;
    layout_.normals = claim_triple(kNormalNames, Slot::Normal);
    layout_.colors = claim_triple(kColorNames, Slot::Color);
    claim_single({"alpha"}, Slot::Alpha);
    if (target_ == ReadTarget::Cloud) {
      layout_.intensity = claim_single({"intensity", "scalar_intensity"}, Slot::Intensity);
    }
    assign_extras();
    return std::move(layout_);
  }

 private:
  std::size_t index_of(std::string_view name) const {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == name && !claimed_[i]) return i;
    }
    return kNoProperty;
  }

  template <std::size_t N>
  bool claim_triple(const std::array<NameTriple, N>& spellings, Slot slot) {
    for (const NameTriple& names : spellings) {
      std::array<std::size_t, 3> at{};
      for (std::size_t lane = 0; lane < 3; ++lane) at[lane] = index_of(names[lane]);
      if (std::find(at.begin(), at.end(), kNoProperty) != at.end()) continue;
      for (std::size_t lane = 0; lane < 3; ++lane) claim(at[lane], slot, lane);
      return true;
    }
    return false;
  }

  bool claim_single(std::initializer_list<std::string_view> spellings, Slot slot) {
    for (std::string_view name : spellings) {
      const std::size_t at = index_of(name);
      if (at == kNoProperty) continue;
      claim(at, slot, 0);
      return true;
    }
    return false;
  }

  void claim(std::size_t at, Slot slot, std::size_t lane) {
    claimed_[at] = true;
    layout_.columns[at].slot = slot;
    layout_.columns[at].lane = lane;
  }

  // In file order: alpha becomes an extra "alpha" (uint8); other unclaimed scalars become extras,
  // and runs NAME_0 .. NAME_{k-1} of one type become one extra NAME with k values (as written).
  void assign_extras() {
    for (std::size_t i = 0; i < names_.size();) {
      VertexColumn& column = layout_.columns[i];
      if (column.slot == Slot::Alpha) {
        column.extra_name = "alpha";
        layout_.extras.push_back({"alpha", ScalarType::UInt8, 1});
        ++i;
      } else if (claimed_[i]) {
        ++i;
      } else {
        i += assign_extra_run(i);
      }
    }
  }

  std::size_t assign_extra_run(std::size_t first) {
    const std::size_t run = component_run_length(first);
    const std::string& name = names_[first];
    const std::string base = run > 1 ? name.substr(0, name.size() - 2) : name;
    for (std::size_t c = 0; c < run; ++c) {
      VertexColumn& column = layout_.columns[first + c];
      column.slot = Slot::Extra;
      column.lane = c;
      column.extra_name = base;
    }
    layout_.extras.push_back({base, layout_.columns[first].type, run});
    return run;
  }

  // How many scalars from `first` on are named BASE_0, BASE_1, ... with one type (1 if not a run).
  std::size_t component_run_length(std::size_t first) const {
    const std::string& name = names_[first];
    if (name.size() < 3 || name.compare(name.size() - 2, 2, "_0") != 0) return 1;
    const std::string base = name.substr(0, name.size() - 2);
    if (element_.find(base) != nullptr) return 1;  // NAME itself exists: keep the names as they are
    std::size_t run = 1;
    while (first + run < names_.size() && !claimed_[first + run] &&
           layout_.columns[first + run].type == layout_.columns[first].type &&
           names_[first + run] == base + "_" + std::to_string(run)) {
      ++run;
    }
    return run;
  }

  const PlyElement& element_;
  ReadTarget target_;
  VertexLayout layout_;
  std::vector<std::string> names_;
  std::vector<bool> claimed_;
};

// ---------------------------------------------------------------------------------------------
// Vertex arrays and the column decoders that fill them.

struct VertexArrays {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Rgb8> colors;
  std::vector<float> intensity;
  AttributeMap extra;
};

enum class DecodeKind : std::uint8_t { Float, Color8, Raw };

// One column bound to its destination: value i goes to dst + i * dst_step.
struct BoundColumn {
  DecodeKind kind = DecodeKind::Raw;
  ScalarType type = ScalarType::Float32;
  std::size_t offset = 0;
  std::byte* dst = nullptr;
  std::size_t dst_step = 0;
};

// Three consecutive little-endian-compatible floats copied as one 12-byte block per row.
struct BoundTriple {
  std::size_t offset = 0;
  std::byte* dst = nullptr;
};

struct BoundLayout {
  std::vector<BoundColumn> columns;
  std::vector<BoundTriple> triples;
};

void allocate(const VertexLayout& layout, std::size_t n, VertexArrays& out) {
  allocate_array(out.points, n);
  if (layout.normals) allocate_array(out.normals, n);
  if (layout.colors) allocate_array(out.colors, n);
  if (layout.intensity) allocate_array(out.intensity, n);
  for (const ExtraSpec& spec : layout.extras) {
    std::vector<std::byte> bytes;
    allocate_array(bytes, n * spec.count * scalar_size(spec.type));
    out.extra.add(spec.name, spec.type, spec.count, 0).bytes = std::move(bytes);
  }
}

std::byte* float_lanes(std::vector<Eigen::Vector3f>& v) {
  return reinterpret_cast<std::byte*>(v.data());
}

BoundColumn bind_column(const VertexColumn& c, VertexArrays& out) {
  BoundColumn b;
  b.type = c.type;
  b.offset = c.offset;
  switch (c.slot) {
    case Slot::Point:
    case Slot::Normal:
      b.kind = DecodeKind::Float;
      b.dst =
          float_lanes(c.slot == Slot::Point ? out.points : out.normals) + c.lane * sizeof(float);
      b.dst_step = sizeof(Eigen::Vector3f);
      break;
    case Slot::Color:
      b.kind = DecodeKind::Color8;
      b.dst = reinterpret_cast<std::byte*>(out.colors.data()) + c.lane;
      b.dst_step = sizeof(Rgb8);
      break;
    case Slot::Intensity:
      b.kind = DecodeKind::Float;
      b.dst = reinterpret_cast<std::byte*>(out.intensity.data());
      b.dst_step = sizeof(float);
      break;
    case Slot::Alpha:
    case Slot::Extra: {
      Attribute& a = *out.extra.find(c.extra_name);
      b.kind = c.slot == Slot::Alpha ? DecodeKind::Color8 : DecodeKind::Raw;
      b.dst = a.bytes.data() + c.lane * a.value_size();
      b.dst_step = a.element_stride();
      break;
    }
  }
  return b;
}

// The index of the column for slot/lane, or kNoProperty.
std::size_t find_column(const VertexLayout& layout, Slot slot, std::size_t lane) {
  for (std::size_t i = 0; i < layout.columns.size(); ++i) {
    if (layout.columns[i].slot == slot && layout.columns[i].lane == lane) return i;
  }
  return kNoProperty;
}

// True when slot's three lanes are floats stored side by side, so a row copies as one block.
bool is_float_triple(const VertexLayout& layout, Slot slot, std::size_t& offset) {
  std::array<std::size_t, 3> at{};
  for (std::size_t lane = 0; lane < 3; ++lane) {
    at[lane] = find_column(layout, slot, lane);
    if (at[lane] == kNoProperty || layout.columns[at[lane]].type != ScalarType::Float32) {
      return false;
    }
  }
  offset = layout.columns[at[0]].offset;
  return layout.columns[at[1]].offset == offset + 4 && layout.columns[at[2]].offset == offset + 8;
}

BoundLayout bind(const VertexLayout& layout, VertexArrays& out, bool swap) {
  BoundLayout bound;
  std::array<bool, 2> as_triple{false, false};
  const std::array<Slot, 2> vector_slots{Slot::Point, Slot::Normal};
  for (std::size_t s = 0; s < vector_slots.size(); ++s) {
    std::size_t offset = 0;
    if (swap || !is_float_triple(layout, vector_slots[s], offset)) continue;
    as_triple[s] = true;
    bound.triples.push_back({offset, float_lanes(s == 0 ? out.points : out.normals)});
  }
  for (const VertexColumn& c : layout.columns) {
    if ((c.slot == Slot::Point && as_triple[0]) || (c.slot == Slot::Normal && as_triple[1])) {
      continue;
    }
    bound.columns.push_back(bind_column(c, out));
  }
  return bound;
}

template <typename T, bool Swap>
void decode_floats(const std::byte* src, std::size_t stride, std::byte* dst, std::size_t step,
                   std::size_t rows) {
  for (std::size_t i = 0; i < rows; ++i) {
    const float f = to_float(load_value<T, Swap>(src + i * stride));
    std::memcpy(dst + i * step, &f, sizeof(float));
  }
}

template <typename T, bool Swap>
void decode_colors(const std::byte* src, std::size_t stride, std::byte* dst, std::size_t step,
                   std::size_t rows) {
  for (std::size_t i = 0; i < rows; ++i) {
    dst[i * step] = static_cast<std::byte>(to_color8(load_value<T, Swap>(src + i * stride)));
  }
}

template <bool Swap>
void decode_column(const BoundColumn& c, const std::byte* rows, std::size_t stride,
                   std::size_t first, std::size_t count) {
  const std::byte* src = rows + first * stride + c.offset;
  std::byte* dst = c.dst + first * c.dst_step;
  with_scalar_type(c.type, [&](auto tag) {
    using T = decltype(tag);
    switch (c.kind) {
      case DecodeKind::Float:
        return decode_floats<T, Swap>(src, stride, dst, c.dst_step, count);
      case DecodeKind::Color8:
        return decode_colors<T, Swap>(src, stride, dst, c.dst_step, count);
      case DecodeKind::Raw:
        return io_detail::copy_strided<sizeof(T), Swap>(src, stride, dst, c.dst_step, count);
    }
  });
}

void copy_triples(const BoundTriple& t, const std::byte* rows, std::size_t stride,
                  std::size_t first, std::size_t count) {
  constexpr std::size_t kTriple = sizeof(Eigen::Vector3f);
  const std::byte* src = rows + first * stride + t.offset;
  std::byte* dst = t.dst + first * kTriple;
  if (stride == kTriple) {
    std::memcpy(dst, src, count * kTriple);  // the file's rows are exactly the points
    return;
  }
  for (std::size_t i = 0; i < count; ++i) std::memcpy(dst + i * kTriple, src + i * stride, kTriple);
}

// Decodes `count` packed rows of `stride` bytes into the bound arrays, in parallel.
void decode_rows(const std::byte* rows, std::size_t stride, std::size_t count, bool swap,
                 const BoundLayout& bound, const Progress& progress) {
  parallel_for(count, kRowsPerTask, [&](std::size_t begin, std::size_t end) {
    for (std::size_t first = begin; first < end; first += kRowsPerPass) {
      progress.check_cancelled();
      const std::size_t n = std::min(kRowsPerPass, end - first);
      for (const BoundTriple& t : bound.triples) copy_triples(t, rows, stride, first, n);
      for (const BoundColumn& c : bound.columns) {
        if (swap) {
          decode_column<true>(c, rows, stride, first, n);
        } else {
          decode_column<false>(c, rows, stride, first, n);
        }
      }
    }
  });
}

// ---------------------------------------------------------------------------------------------
// Row sources: one interface over binary bytes and ascii tokens, so row logic is written once.

class BinarySource {
 public:
  BinarySource(std::span<const std::byte> bytes, std::size_t pos, bool swap, std::string_view file)
      : bytes_(bytes), pos_(pos), swap_(swap), file_(file) {}

  std::size_t position() const { return pos_; }
  void begin_row() {}
  void end_row() {}

  // Copies a scalar's bytes as stored (the column decoders swap them later).
  void read_raw(ScalarType type, std::byte* out) {
    const std::size_t size = scalar_size(type);
    need(size);
    std::memcpy(out, bytes_.data() + pos_, size);
    pos_ += size;
  }

  void skip_scalar(ScalarType type) {
    need(scalar_size(type));
    pos_ += scalar_size(type);
  }

  std::int64_t read_integer(ScalarType type) {
    need(scalar_size(type));
    const std::byte* p = bytes_.data() + pos_;
    pos_ += scalar_size(type);
    return with_scalar_type(type, [&](auto tag) {
      using T = decltype(tag);
      return to_int64(swap_ ? load_value<T, true>(p) : load_value<T, false>(p));
    });
  }

  double read_real(ScalarType type) {
    need(scalar_size(type));
    const std::byte* p = bytes_.data() + pos_;
    pos_ += scalar_size(type);
    return with_scalar_type(type, [&](auto tag) {
      using T = decltype(tag);
      return static_cast<double>(swap_ ? load_value<T, true>(p) : load_value<T, false>(p));
    });
  }

  // The list's item count, checked against the bytes left so no caller over-reserves.
  std::uint64_t read_list_count(const PlyProperty& list) {
    const std::size_t at = pos_;
    const std::int64_t count = read_integer(list.count_type);
    if (count < 0) fail_at(at, "list " + list.name + " has a negative count");
    const auto items = static_cast<std::uint64_t>(count);
    if (items > remaining() / scalar_size(list.type)) {
      fail_at(at, "list " + list.name + " declares " + std::to_string(items) + " items but only " +
                      std::to_string(remaining()) + " bytes are left");
    }
    return items;
  }

  void skip_values(ScalarType type, std::uint64_t count) {
    const std::size_t size = static_cast<std::size_t>(count) * scalar_size(type);
    need(size);
    pos_ += size;
  }

  [[noreturn]] void fail(const std::string& message) const { fail_at(pos_, message); }

 private:
  std::size_t remaining() const { return bytes_.size() - pos_; }

  void need(std::size_t size) const {
    if (size > remaining()) {
      fail("unexpected end of data: need " + std::to_string(size) + " bytes, " +
           std::to_string(remaining()) + " left");
    }
  }

  [[noreturn]] void fail_at(std::size_t at, const std::string& message) const {
    throw IoError(std::string(file_), PositionKind::Byte, at, message);
  }

  std::span<const std::byte> bytes_;
  std::size_t pos_;
  bool swap_;
  std::string_view file_;
};

// Where the ascii data section lies, to turn a row's address into its line number on error.
struct AsciiText {
  std::string_view data;  // from the first data line to the end of the file
  std::size_t header_lines = 0;
  std::string_view file;

  std::size_t line_of(const char* p) const {
    const auto before = static_cast<std::size_t>(p - data.data());
    return header_lines + 1 +
           static_cast<std::size_t>(std::count(data.begin(), data.begin() + before, '\n'));
  }
};

// The tokens of one ascii line, consumed property by property.
class AsciiRowSource {
 public:
  AsciiRowSource(const AsciiText& text, std::string_view element)
      : text_(text), element_(element) {}

  void load(std::string_view line) {
    line_ = line;
    io_detail::split_tokens(line, tokens_);
    next_ = 0;
  }
  void begin_row() {}
  void end_row() {
    if (next_ != tokens_.size()) {
      fail("line has " + std::to_string(tokens_.size()) + " values, expected " +
           std::to_string(next_) + " for element " + std::string(element_));
    }
  }

  // Parses a scalar into native byte order.
  void read_raw(ScalarType type, std::byte* out) {
    const std::string_view token = next_token();
    if (!io_detail::parse_scalar(token, type, out)) {
      fail("invalid " + std::string(io_detail::ply_type_name(type)) + " value " + quoted(token));
    }
  }

  void skip_scalar(ScalarType type) {
    std::byte scratch[8];
    read_raw(type, scratch);
  }

  std::int64_t read_integer(ScalarType type) {
    std::byte value[8];
    read_raw(type, value);
    return with_scalar_type(type, [&](auto tag) {
      using T = decltype(tag);
      return to_int64(load_value<T, false>(value));
    });
  }

  double read_real(ScalarType type) {
    std::byte value[8];
    read_raw(type, value);
    return load_as_double(type, value);
  }

  std::uint64_t read_list_count(const PlyProperty& list) {
    const std::int64_t count = read_integer(list.count_type);
    if (count < 0) fail("list " + list.name + " has a negative count");
    const auto items = static_cast<std::uint64_t>(count);
    if (items > tokens_.size() - next_) {
      fail("list " + list.name + " declares " + std::to_string(items) + " items but the line has " +
           std::to_string(tokens_.size() - next_) + " more values");
    }
    return items;
  }

  void skip_values(ScalarType type, std::uint64_t count) {
    for (std::uint64_t i = 0; i < count; ++i) skip_scalar(type);
  }

  [[noreturn]] void fail(const std::string& message) const {
    throw IoError(std::string(text_.file), PositionKind::Line, text_.line_of(line_.data()),
                  message);
  }

 private:
  std::string_view next_token() {
    if (next_ >= tokens_.size()) {
      fail("line has only " + std::to_string(tokens_.size()) + " values, too few for element " +
           std::string(element_));
    }
    return tokens_[next_++];
  }

  const AsciiText& text_;
  std::string_view element_;
  std::string_view line_;
  std::vector<std::string_view> tokens_;
  std::size_t next_ = 0;
};

// Packs a row's scalars into `out` (a row of the element's scalars) and drops its lists.
template <typename Source>
void pack_row(Source& source, const PlyElement& element, std::byte* out) {
  std::size_t offset = 0;
  for (const PlyProperty& p : element.properties) {
    if (p.is_list) {
      source.skip_values(p.type, source.read_list_count(p));
    } else {
      source.read_raw(p.type, out + offset);
      offset += scalar_size(p.type);
    }
  }
}

template <typename Source>
void skip_row(Source& source, const PlyElement& element) {
  for (const PlyProperty& p : element.properties) {
    if (p.is_list) {
      source.skip_values(p.type, source.read_list_count(p));
    } else {
      source.skip_scalar(p.type);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Faces.

struct FaceLayout {
  std::size_t indices = kNoProperty;    // property index of vertex_indices / vertex_index
  std::size_t texcoords = kNoProperty;  // property index of texcoord
};

struct FaceArrays {
  std::vector<Triangle> triangles;
  std::vector<Eigen::Vector2f> uvs;
};

// Collects polygons as fan triangles (0, k, k+1), the uvs fanned the same way.
class FaceBuilder {
 public:
  FaceBuilder(std::uint64_t vertex_count, bool keep, FaceArrays& out)
      : vertex_count_(vertex_count), keep_(keep), out_(out) {}

  void reserve(std::uint64_t faces, bool with_uvs) {
    if (!keep_) return;
    out_.triangles.reserve(static_cast<std::size_t>(faces));
    advise_huge_pages(out_.triangles.data(), out_.triangles.capacity() * sizeof(Triangle));
    if (!with_uvs) return;
    out_.uvs.reserve(3 * static_cast<std::size_t>(faces));
    advise_huge_pages(out_.uvs.data(), out_.uvs.capacity() * sizeof(Eigen::Vector2f));
  }

  // Empty when the index of `face` is valid, else the error message naming the face.
  std::optional<std::string> check_index(std::uint64_t face, std::int64_t index) const {
    if (index >= 0 && static_cast<std::uint64_t>(index) < vertex_count_) return std::nullopt;
    return "face " + std::to_string(face) + " uses vertex " + std::to_string(index) +
           " but the file has " + std::to_string(vertex_count_) + " vertices";
  }

  void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (keep_) out_.triangles.push_back({a, b, c});
  }

  void add_polygon(std::span<const std::uint32_t> corners, std::span<const float> uvs) {
    if (!keep_) return;
    for (std::size_t k = 1; k + 1 < corners.size(); ++k) {
      out_.triangles.push_back({corners[0], corners[k], corners[k + 1]});
      if (uvs.empty()) continue;
      for (std::size_t corner : {std::size_t{0}, k, k + 1}) {
        out_.uvs.emplace_back(uvs[2 * corner], uvs[2 * corner + 1]);
      }
    }
  }

 private:
  std::uint64_t vertex_count_;
  bool keep_;
  FaceArrays& out_;
};

std::string face_too_small(std::uint64_t face, std::uint64_t corners) {
  return "face " + std::to_string(face) + " has " + std::to_string(corners) +
         " vertices; a face needs at least 3";
}

// Reads one face row of any layout through `source`.
class FaceRowReader {
 public:
  FaceRowReader(const PlyElement& element, const FaceLayout& layout, FaceBuilder& builder)
      : element_(element), layout_(layout), builder_(builder) {}

  template <typename Source>
  void read(Source& source, std::uint64_t face) {
    corners_.clear();
    uvs_.clear();
    for (std::size_t i = 0; i < element_.properties.size(); ++i) {
      const PlyProperty& p = element_.properties[i];
      if (i == layout_.indices) {
        read_corners(source, p, face);
      } else if (i == layout_.texcoords) {
        const std::uint64_t n = source.read_list_count(p);
        for (std::uint64_t k = 0; k < n; ++k) {
          uvs_.push_back(to_float(source.read_real(p.type)));
        }
      } else if (p.is_list) {
        source.skip_values(p.type, source.read_list_count(p));
      } else {
        source.skip_scalar(p.type);
      }
    }
    if (layout_.texcoords != kNoProperty && uvs_.size() != 2 * corners_.size()) {
      source.fail("face " + std::to_string(face) + " has " + std::to_string(uvs_.size()) +
                  " texcoord values for " + std::to_string(corners_.size()) +
                  " corners (needs 2 per corner)");
    }
    builder_.add_polygon(corners_, uvs_);
  }

 private:
  template <typename Source>
  void read_corners(Source& source, const PlyProperty& p, std::uint64_t face) {
    const std::uint64_t n = source.read_list_count(p);
    if (n < 3) source.fail(face_too_small(face, n));
    for (std::uint64_t k = 0; k < n; ++k) {
      const std::int64_t index = source.read_integer(p.type);
      if (auto error = builder_.check_index(face, index)) source.fail(*error);
      corners_.push_back(static_cast<std::uint32_t>(index));
    }
  }

  const PlyElement& element_;
  const FaceLayout& layout_;
  FaceBuilder& builder_;
  std::vector<std::uint32_t> corners_;
  std::vector<float> uvs_;
};

// Tight loop for the usual binary layout: one "list uchar int|uint vertex_indices" per face.
template <typename Index, bool Swap>
std::size_t read_simple_faces(std::span<const std::byte> bytes, std::size_t pos,
                              std::uint64_t faces, FaceBuilder& builder, std::string_view file,
                              const Progress& progress) {
  auto fail = [&](std::size_t at, const std::string& message) {
    throw IoError(std::string(file), PositionKind::Byte, at, message);
  };
  std::array<std::uint32_t, 256> corners{};
  for (std::uint64_t face = 0; face < faces; ++face) {
    if ((face & 0xFFFF) == 0) progress.check_cancelled();
    if (pos >= bytes.size()) fail(pos, "file ends at face " + std::to_string(face));
    const auto n = static_cast<std::size_t>(bytes[pos]);
    if (n < 3) fail(pos, face_too_small(face, n));
    if (n * sizeof(Index) >= bytes.size() - pos) {
      fail(pos, "file ends inside face " + std::to_string(face));
    }
    const std::byte* src = bytes.data() + pos + 1;
    for (std::size_t k = 0; k < n; ++k) {
      const auto index =
          static_cast<std::int64_t>(load_value<Index, Swap>(src + k * sizeof(Index)));
      if (auto error = builder.check_index(face, index)) fail(pos, *error);
      corners[k] = static_cast<std::uint32_t>(index);
    }
    if (n == 3) {
      builder.add_triangle(corners[0], corners[1], corners[2]);
    } else {
      builder.add_polygon(std::span<const std::uint32_t>(corners.data(), n), {});
    }
    pos += 1 + n * sizeof(Index);
  }
  return pos;
}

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
      if (!io_detail::trim(line).empty()) return true;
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
  io_detail::LineScanner scanner_;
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
        header_(io_detail::parse_ply_header(bytes, file)),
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
    std::optional<VertexLayout> layout = VertexLayoutBuilder(element, target_).build();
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
                            FileDescription* description, const Progress& progress) {
  PlyContents c = parse_contents(bytes, name, ReadTarget::Mesh, true, description, progress);
  TriangleMesh mesh;
  mesh.vertices = std::move(c.vertices.points);
  mesh.vertex_normals = std::move(c.vertices.normals);
  mesh.vertex_colors = std::move(c.vertices.colors);
  mesh.vertex_extra = std::move(c.vertices.extra);
  mesh.triangles = std::move(c.faces.triangles);
  mesh.triangle_uvs = std::move(c.faces.uvs);
  return mesh;
}

PointCloud parse_ply_cloud(std::span<const std::byte> bytes, std::string_view name,
                           FileDescription* description, const Progress& progress) {
  PlyContents c = parse_contents(bytes, name, ReadTarget::Cloud, false, description, progress);
  PointCloud cloud;
  cloud.points = std::move(c.vertices.points);
  cloud.normals = std::move(c.vertices.normals);
  cloud.colors = std::move(c.vertices.colors);
  cloud.intensity = std::move(c.vertices.intensity);
  cloud.extra = std::move(c.vertices.extra);
  cloud.set_unorganized();
  return cloud;
}

TriangleMesh read_ply_mesh(const std::string& path, FileDescription* description,
                           const Progress& progress) {
  const io_detail::MappedFile file(path);
  return parse_ply_mesh(file.bytes(), path, description, progress);
}

namespace {

// A binary little-endian file of float x y z vertices and nothing else is read straight into the
// points array: one copy from the page cache instead of a read and a copy.
std::optional<PointCloud> read_plain_xyz(const std::string& path, FileDescription* description) {
  const auto head = io_detail::read_head(path, 64 * 1024);
  if (!head || head->bytes.empty()) return std::nullopt;  // the general path reports why
  PlyHeader h;
  try {
    h = io_detail::parse_ply_header(head->bytes, path);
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
  io_detail::read_range(path, h.data_offset, v.count * 12, cloud.points.data());
  cloud.set_unorganized();
  if (description != nullptr) describe(h, *description);
  return cloud;
}

}  // namespace

PointCloud read_ply_cloud(const std::string& path, FileDescription* description,
                          const Progress& progress) {
  if (auto plain = read_plain_xyz(path, description)) return std::move(*plain);
  const io_detail::MappedFile file(path);
  return parse_ply_cloud(file.bytes(), path, description, progress);
}

}  // namespace cloudforge
