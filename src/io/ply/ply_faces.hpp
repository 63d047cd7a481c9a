#pragma once
// PLY faces (internal to io/): where the indices and uvs are, the builder that fans polygons
// into triangles, and the face row readers (any layout, or a tight loop for the usual one).
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "io/ply/ply_header.hpp"
#include "io/ply/ply_values.hpp"

namespace cloudforge::io::detail::ply {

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

  void reserve(std::uint64_t faces, bool with_uvs);

  // Empty when the index of `face` is valid, else the error message naming the face.
  std::optional<std::string> check_index(std::uint64_t face, std::int64_t index) const {
    if (index >= 0 && static_cast<std::uint64_t>(index) < vertex_count_) return std::nullopt;
    return "face " + std::to_string(face) + " uses vertex " + std::to_string(index) +
           " but the file has " + std::to_string(vertex_count_) + " vertices";
  }

  void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (keep_) out_.triangles.push_back({a, b, c});
  }

  // A triangle from a triangle strip (strips carry no uvs: NaN when faces brought some).
  void add_strip_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (!keep_) return;
    out_.triangles.push_back({a, b, c});
    if (out_.uvs.empty()) return;
    out_.uvs.insert(out_.uvs.end(), 3, Eigen::Vector2f::Constant(std::nanf("")));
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

// The message for a face with fewer than 3 corners.
std::string face_too_small(std::uint64_t face, std::uint64_t corners);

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

// Reads one row of a `tristrips` element (as written by e.g. VTK and older scanners): its
// vertex_indices list is a strip in which -1 starts a new one; triangle i of a strip is
// (s[i], s[i+1], s[i+2]) for even i and (s[i+1], s[i], s[i+2]) for odd i, so all keep one
// winding; degenerate triangles (a repeated index, used to join strips) are skipped.
class StripRowReader {
 public:
  StripRowReader(const PlyElement& element, std::size_t indices, FaceBuilder& builder)
      : element_(element), indices_(indices), builder_(builder) {}

  template <typename Source>
  void read(Source& source, std::uint64_t row) {
    for (std::size_t i = 0; i < element_.properties.size(); ++i) {
      const PlyProperty& p = element_.properties[i];
      if (i == indices_) {
        read_strips(source, p, row);
      } else if (p.is_list) {
        source.skip_values(p.type, source.read_list_count(p));
      } else {
        source.skip_scalar(p.type);
      }
    }
  }

 private:
  template <typename Source>
  void read_strips(Source& source, const PlyProperty& p, std::uint64_t row) {
    const std::uint64_t n = source.read_list_count(p);
    strip_.clear();
    for (std::uint64_t k = 0; k < n; ++k) {
      const std::int64_t index = source.read_integer(p.type);
      if (index == -1) {
        emit();
        continue;
      }
      if (auto error = builder_.check_index(row, index)) source.fail("tristrips " + *error);
      strip_.push_back(static_cast<std::uint32_t>(index));
    }
    emit();
  }

  void emit() {
    for (std::size_t i = 0; i + 2 < strip_.size(); ++i) {
      std::uint32_t a = strip_[i], b = strip_[i + 1];
      const std::uint32_t c = strip_[i + 2];
      if (i % 2 == 1) std::swap(a, b);
      if (a == b || b == c || a == c) continue;
      builder_.add_strip_triangle(a, b, c);
    }
    strip_.clear();
  }

  const PlyElement& element_;
  std::size_t indices_;
  FaceBuilder& builder_;
  std::vector<std::uint32_t> strip_;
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

}  // namespace cloudforge::io::detail::ply
