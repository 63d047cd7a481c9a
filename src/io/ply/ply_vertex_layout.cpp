// The PLY vertex column plan and its decoders: which array each vertex property fills, and the
// decode of packed rows into those arrays, column by column over cache-sized blocks, in parallel.
#include "io/ply/ply_vertex_layout.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <initializer_list>
#include <string_view>
#include <utility>

#include "cloudforge/core/parallel.hpp"
#include "core/fresh_array.hpp"
#include "io/global_shift.hpp"
#include "io/ply/ply_values.hpp"

namespace cloudforge::io::detail::ply {
namespace {

using core::detail::allocate_array;

static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points are packed float triples");
static_assert(sizeof(Rgb8) == 3, "colours are packed byte triples");

constexpr std::size_t kRowsPerTask = std::size_t{1} << 15;  // rows per parallel chunk
constexpr std::size_t kRowsPerPass = 1024;  // rows per column pass, so the block stays in cache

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

}  // namespace

std::optional<VertexLayout> build_vertex_layout(const PlyElement& element, ReadTarget target) {
  return VertexLayoutBuilder(element, target).build();
}

namespace {

bool is_wide(ScalarType type) {
  return type != ScalarType::Float32 && scalar_size(type) >= 4;
}

bool has_wide_points(const VertexLayout& layout) {
  return std::any_of(layout.columns.begin(), layout.columns.end(), [](const VertexColumn& c) {
    return c.slot == Slot::Point && is_wide(c.type);
  });
}

}  // namespace

void allocate(const VertexLayout& layout, std::size_t n, VertexArrays& out) {
  allocate_array(out.points, n);
  if (has_wide_points(layout)) allocate_array(out.wide_points, n);
  if (layout.normals) allocate_array(out.normals, n);
  if (layout.colors) allocate_array(out.colors, n);
  if (layout.intensity) allocate_array(out.intensity, n);
  for (const ExtraSpec& spec : layout.extras) {
    std::vector<std::byte> bytes;
    allocate_array(bytes, n * spec.count * scalar_size(spec.type));
    out.extra.add(spec.name, spec.type, spec.count, 0).bytes = std::move(bytes);
  }
}

namespace {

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

}  // namespace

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
  if (!out.wide_points.empty()) {
    for (const VertexColumn& c : layout.columns) {
      if (c.slot != Slot::Point) continue;
      bound.columns.push_back(
          {DecodeKind::Double, c.type, c.offset,
           reinterpret_cast<std::byte*>(out.wide_points.data()) + c.lane * sizeof(double),
           sizeof(Eigen::Vector3d)});
    }
  }
  return bound;
}

namespace {

template <typename T, bool Swap>
void decode_floats(const std::byte* src, std::size_t stride, std::byte* dst, std::size_t step,
                   std::size_t rows) {
  for (std::size_t i = 0; i < rows; ++i) {
    const float f = to_float(load_value<T, Swap>(src + i * stride));
    std::memcpy(dst + i * step, &f, sizeof(float));
  }
}

template <typename T, bool Swap>
void decode_doubles(const std::byte* src, std::size_t stride, std::byte* dst, std::size_t step,
                    std::size_t rows) {
  for (std::size_t i = 0; i < rows; ++i) {
    const auto d = static_cast<double>(load_value<T, Swap>(src + i * stride));
    std::memcpy(dst + i * step, &d, sizeof(double));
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
      case DecodeKind::Double:
        return decode_doubles<T, Swap>(src, stride, dst, c.dst_step, count);
      case DecodeKind::Color8:
        return decode_colors<T, Swap>(src, stride, dst, c.dst_step, count);
      case DecodeKind::Raw:
        return io::detail::copy_strided<sizeof(T), Swap>(src, stride, dst, c.dst_step, count);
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

}  // namespace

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

}  // namespace cloudforge::io::detail::ply

namespace cloudforge::io::detail::ply {

Eigen::Vector3d shift_points(VertexArrays& arrays) {
  std::vector<Eigen::Vector3d> wide = std::move(arrays.wide_points);
  arrays.wide_points = {};
  const auto scan = parallel_reduce(
      wide.size(), kRowsPerTask, ShiftScan{},
      [&](std::size_t b, std::size_t e) {
        ShiftScan part;
        for (std::size_t i = b; i < e; ++i) part.add(wide[i].x(), wide[i].y(), wide[i].z());
        return part;
      },
      [](ShiftScan a, const ShiftScan& later) {
        a.append(later);
        return a;
      });
  const Eigen::Vector3d origin = scan.origin();
  if ((origin.array() == 0.0).all()) return origin;
  parallel_for(wide.size(), kRowsPerTask, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      arrays.points[i] = {shifted(wide[i].x(), origin.x()), shifted(wide[i].y(), origin.y()),
                          shifted(wide[i].z(), origin.z())};
    }
  });
  return origin;
}

}  // namespace cloudforge::io::detail::ply
