// Wavefront OBJ reader: one sequential pass over the mapped file (relative indices depend on the
// element counts so far), every error naming the file and line.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "io/mapped_file.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

using io::detail::LineScanner;
using io::detail::parse_number;

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr std::size_t kLinesPerProgressCheck = std::size_t{1} << 16;
constexpr std::size_t kMaxComments = 64;

// One face corner with 0-based indices; kNone where the corner has no vt or vn.
struct Corner {
  std::uint32_t vertex = kNone;
  std::uint32_t uv = kNone;
  std::uint32_t normal = kNone;
};

bool ends_with_backslash(std::string_view line) {
  line = io::detail::trim(line);
  return !line.empty() && line.back() == '\\';
}

// The line up to a '#', which starts a comment anywhere on a line.
std::string_view strip_comment(std::string_view line) {
  const std::size_t hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

// One channel of a v-line colour as a byte; `scale` is 255 for 0..1 floats and 1 for 0..255.
std::uint8_t color_byte(float value, double scale) {
  const double scaled = static_cast<double>(value) * scale;
  if (!(scaled > 0.0)) return 0;  // also maps NaN to 0
  return static_cast<std::uint8_t>(std::lround(std::min(scaled, 255.0)));
}

class ObjParser {
 public:
  ObjParser(std::span<const std::byte> bytes, std::string_view name, const Progress& progress)
      : bytes_(bytes), name_(name), progress_(progress) {}

  TriangleMesh parse(FileDescription* description) {
    // A UTF-8 byte-order mark would make the first line's keyword unknown (a lost vertex).
    const bool bom = bytes_.size() >= 3 && bytes_[0] == std::byte{0xef} &&
                     bytes_[1] == std::byte{0xbb} && bytes_[2] == std::byte{0xbf};
    LineScanner scanner(bom ? bytes_.subspan(3) : bytes_);
    std::string_view line;
    while (next_logical_line(scanner, line)) {
      parse_line(line);
      if (scanner.line_number() % kLinesPerProgressCheck == 0) report(scanner.offset());
    }
    check_is_obj();
    finish_normals();
    finish_uvs();
    finish_colors();
    if (description != nullptr) describe(*description);
    progress_.update(1.0, "reading OBJ");
    return std::move(mesh_);
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    throw IoError(std::string(name_), PositionKind::Line, line_, message);
  }

  void report(std::size_t offset) const {
    progress_.check_cancelled();
    const double total = bytes_.empty() ? 1.0 : static_cast<double>(bytes_.size());
    progress_.update(static_cast<double>(offset) / total, "reading OBJ");
  }

  // Next line with '\' continuations joined; line_ is set to its first physical line.
  bool next_logical_line(LineScanner& scanner, std::string_view& line) {
    if (!scanner.next(line)) return false;
    line_ = scanner.line_number();
    if (!ends_with_backslash(line)) return true;
    joined_.clear();
    while (ends_with_backslash(line)) {
      line = io::detail::trim(line);
      joined_.append(line.substr(0, line.size() - 1));
      joined_.push_back(' ');
      if (!scanner.next(line)) line = {};
    }
    joined_.append(line);
    line = joined_;
    return true;
  }

  void parse_line(std::string_view line) {
    const std::string_view content = io::detail::trim(line);
    if (content.empty()) return;
    if (content.front() == '#') {
      keep_header_comment(content.substr(1));
      return;
    }
    seen_content_ = true;
    io::detail::split_tokens(strip_comment(content), tokens_);
    if (tokens_.empty()) return;
    const std::string_view keyword = tokens_.front();
    const std::span<const std::string_view> values(tokens_.data() + 1, tokens_.size() - 1);
    if (keyword == "v") return parse_vertex(values);
    if (keyword == "vn") return parse_normal(values);
    if (keyword == "vt") return parse_uv(values);
    if (keyword == "f") return parse_face(values);
    // o, g, s, usemtl, mtllib, l, p, vp, curves and unknown keywords carry nothing we keep; the
    // first line that is no OBJ statement decides, at the end, whether this was an OBJ at all.
    if (first_foreign_line_ == 0 && !is_obj_statement(keyword)) {
      first_foreign_line_ = line_;
      first_foreign_keyword_ = std::string(keyword.substr(0, 40));
    }
  }

  // Statements of the OBJ specification (geometry, grouping, display attributes, free-form).
  static bool is_obj_statement(std::string_view keyword) {
    static constexpr std::string_view kStatements[] = {
        "v",    "vt",         "vn",        "vp",     "f",      "l",      "p",        "o",
        "g",    "s",          "mg",        "usemtl", "mtllib", "maplib", "usemap",   "cstype",
        "deg",  "bmat",       "step",      "curv",   "curv2",  "surf",   "parm",     "trim",
        "hole", "scrv",       "sp",        "end",    "con",    "bevel",  "c_interp", "d_interp",
        "lod",  "shadow_obj", "trace_obj", "ctech",  "stech",  "call",   "csh"};
    for (std::string_view s : kStatements) {
      if (keyword == s) return true;
    }
    return false;
  }

  // A file without a single vertex or face whose content is not OBJ (a PCD, a README, random
  // bytes with an .obj name) is an error, not an empty mesh.
  void check_is_obj() const {
    if (first_foreign_line_ == 0 || !mesh_.vertices.empty() || face_lines_ > 0) return;
    throw IoError(std::string(name_), PositionKind::Line, first_foreign_line_,
                  "not an OBJ file: expected an OBJ statement (v, vn, vt, f, o, g, usemtl, ...), "
                  "found '" +
                      first_foreign_keyword_ + "', and the file defines no vertex");
  }

  // Comments above the first element describe the file (`cloudforge info` shows them).
  void keep_header_comment(std::string_view text) {
    text = io::detail::trim(text);
    while (!text.empty() && text.front() == '#') text = io::detail::trim(text.substr(1));
    if (seen_content_ || text.empty() || comments_.size() >= kMaxComments) return;
    comments_.emplace_back(text);
  }

  float number(std::string_view token) const {
    float value = 0.0f;
    if (!parse_number(token, value)) fail("'" + std::string(token) + "' is not a number");
    return value;
  }

  void parse_vertex(std::span<const std::string_view> values) {
    if (values.size() != 3 && values.size() != 4 && values.size() != 6) {
      fail("a vertex needs x y z [w] or x y z r g b, found " + std::to_string(values.size()) +
           " values");
    }
    if (mesh_.vertices.size() >= kNone) fail("more vertices than 32-bit indices can address");
    mesh_.vertices.emplace_back(number(values[0]), number(values[1]), number(values[2]));
    keep_vertex_color(values);
  }

  // Colours are kept only while every v line so far has them (see obj.hpp).
  void keep_vertex_color(std::span<const std::string_view> values) {
    if (!colors_complete_) return;
    if (values.size() != 6) {
      colors_complete_ = false;
      raw_colors_ = {};
      return;
    }
    const Eigen::Vector3f color(number(values[3]), number(values[4]), number(values[5]));
    max_color_ = std::max(max_color_, color.maxCoeff());
    raw_colors_.push_back(color);
  }

  void parse_normal(std::span<const std::string_view> values) {
    if (values.size() != 3) {
      fail("a normal needs nx ny nz, found " + std::to_string(values.size()) + " values");
    }
    normals_.emplace_back(number(values[0]), number(values[1]), number(values[2]));
  }

  void parse_uv(std::span<const std::string_view> values) {
    if (values.empty() || values.size() > 3) {
      fail("a texture coordinate needs u [v [w]], found " + std::to_string(values.size()) +
           " values");
    }
    const float v = values.size() >= 2 ? number(values[1]) : 0.0f;  // v defaults to 0 (OBJ spec)
    uvs_.emplace_back(number(values[0]), v);
  }

  void parse_face(std::span<const std::string_view> values) {
    if (values.size() < 3) {
      fail("a face needs at least 3 corners, found " + std::to_string(values.size()));
    }
    ++face_lines_;
    corners_.clear();
    for (std::string_view token : values) corners_.push_back(parse_corner(token));
    for (const Corner& corner : corners_) remember_vertex_normal(corner);
    const bool face_has_uv = std::any_of(corners_.begin(), corners_.end(),
                                         [](const Corner& c) { return c.uv != kNone; });
    if (face_has_uv && !any_uv_) {
      corner_uvs_.assign(3 * mesh_.triangles.size(), kNone);  // earlier corners had no vt
      any_uv_ = true;
    }
    // Fan triangulation keeps the polygon's winding.
    for (std::size_t i = 1; i + 1 < corners_.size(); ++i) {
      add_triangle(corners_[0], corners_[i], corners_[i + 1]);
    }
  }

  void add_triangle(const Corner& a, const Corner& b, const Corner& c) {
    mesh_.triangles.push_back({a.vertex, b.vertex, c.vertex});
    if (!any_uv_) return;
    corner_uvs_.push_back(a.uv);
    corner_uvs_.push_back(b.uv);
    corner_uvs_.push_back(c.uv);
  }

  void remember_vertex_normal(const Corner& corner) {
    if (corner.normal == kNone) return;
    if (vertex_normal_index_.size() < mesh_.vertices.size()) {
      vertex_normal_index_.resize(mesh_.vertices.size(), kNone);
    }
    vertex_normal_index_[corner.vertex] = corner.normal;  // the last reference wins
  }

  // A corner is v, v/vt, v//vn or v/vt/vn.
  Corner parse_corner(std::string_view token) const {
    std::string_view parts[3];
    std::size_t count = 0;
    for (;;) {
      const std::size_t slash = token.find('/');
      if (count == 2 && slash != std::string_view::npos) {
        fail("face corner '" + std::string(token) + "' has more than 3 parts");
      }
      parts[count++] = token.substr(0, slash);
      if (slash == std::string_view::npos) break;
      token.remove_prefix(slash + 1);
    }
    if (parts[0].empty()) fail("face corner without a vertex index");
    Corner corner;
    corner.vertex = resolve(parts[0], mesh_.vertices.size(), "vertex");
    if (!parts[1].empty()) corner.uv = resolve(parts[1], uvs_.size(), "texture coordinate");
    if (!parts[2].empty()) corner.normal = resolve(parts[2], normals_.size(), "normal");
    return corner;
  }

  // 1-based or negative (relative to the elements defined so far) index -> 0-based.
  std::uint32_t resolve(std::string_view token, std::size_t defined, const char* what) const {
    std::int64_t index = 0;
    if (!parse_number(token, index)) fail("'" + std::string(token) + "' is not a face index");
    const std::string so_far = " (" + std::to_string(defined) + " defined so far)";
    if (index == 0) fail(std::string(what) + " index 0 is invalid: OBJ indices start at 1");
    if (index > 0) {
      if (static_cast<std::uint64_t>(index) > defined) {
        fail(std::string(what) + " index " + std::to_string(index) + " is out of range" + so_far);
      }
      return static_cast<std::uint32_t>(index - 1);
    }
    if (static_cast<std::uint64_t>(-(index + 1)) >= defined) {
      fail("relative " + std::string(what) + " index " + std::to_string(index) +
           " reaches before the first one" + so_far);
    }
    return static_cast<std::uint32_t>(static_cast<std::int64_t>(defined) + index);
  }

  void finish_normals() {
    const std::size_t n = mesh_.vertices.size();
    if (vertex_normal_index_.empty()) {
      // A file without vn references (a point-only OBJ) pairs vn i with v i when the counts match.
      if (!normals_.empty() && normals_.size() == n) mesh_.vertex_normals = std::move(normals_);
      return;
    }
    vertex_normal_index_.resize(n, kNone);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    mesh_.vertex_normals.assign(n, Eigen::Vector3f::Constant(nan));
    for (std::size_t v = 0; v < n; ++v) {
      if (vertex_normal_index_[v] != kNone)
        mesh_.vertex_normals[v] = normals_[vertex_normal_index_[v]];
    }
  }

  void finish_uvs() {
    if (!any_uv_) return;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    mesh_.triangle_uvs.resize(corner_uvs_.size());
    for (std::size_t i = 0; i < corner_uvs_.size(); ++i) {
      mesh_.triangle_uvs[i] =
          corner_uvs_[i] == kNone ? Eigen::Vector2f(nan, nan) : uvs_[corner_uvs_[i]];
    }
  }

  // Values above 1 mean the file stores 0..255 colours; otherwise they are 0..1 floats.
  void finish_colors() {
    if (!colors_complete_ || raw_colors_.empty()) return;
    const double scale = max_color_ > 1.0f ? 1.0 : 255.0;
    mesh_.vertex_colors.resize(raw_colors_.size());
    for (std::size_t i = 0; i < raw_colors_.size(); ++i) {
      const Eigen::Vector3f& c = raw_colors_[i];
      mesh_.vertex_colors[i] = {color_byte(c.x(), scale), color_byte(c.y(), scale),
                                color_byte(c.z(), scale)};
    }
  }

  void describe(FileDescription& description) const {
    description = {};
    description.format = FileFormat::Obj;
    description.encoding = Encoding::Ascii;
    description.points = mesh_.vertices.size();
    description.faces = face_lines_;
    description.comments = comments_;
    for (const char* name : {"x", "y", "z"}) description.fields.push_back({name});
    if (!mesh_.vertex_normals.empty()) {
      for (const char* name : {"nx", "ny", "nz"}) description.fields.push_back({name});
    }
    if (!mesh_.vertex_colors.empty()) {
      for (const char* name : {"r", "g", "b"}) description.fields.push_back({name});
    }
  }

  std::span<const std::byte> bytes_;
  std::string_view name_;
  const Progress& progress_;

  TriangleMesh mesh_;
  std::vector<Eigen::Vector3f> normals_;            // vn lines
  std::vector<Eigen::Vector2f> uvs_;                // vt lines
  std::vector<std::uint32_t> vertex_normal_index_;  // vn per vertex; empty until a corner has one
  std::vector<std::uint32_t> corner_uvs_;           // vt per corner, kept once any_uv_
  bool any_uv_ = false;                             // some corner so far references a vt
  std::vector<Eigen::Vector3f> raw_colors_;         // v-line colours as written
  float max_color_ = 0.0f;
  bool colors_complete_ = true;
  std::size_t face_lines_ = 0;
  std::vector<std::string> comments_;
  bool seen_content_ = false;
  std::size_t first_foreign_line_ = 0;  // first line whose keyword is no OBJ statement
  std::string first_foreign_keyword_;

  std::size_t line_ = 0;
  std::string joined_;                    // a logical line built from '\' continuations
  std::vector<std::string_view> tokens_;  // reused for every line
  std::vector<Corner> corners_;           // reused for every face
};

}  // namespace

TriangleMesh parse_obj(std::span<const std::byte> bytes, std::string_view name,
                       FileDescription* description, const ReadOptions& options) {
  return ObjParser(bytes, name, options.progress).parse(description);
}

TriangleMesh read_obj(const std::string& path, FileDescription* description,
                      const ReadOptions& options) {
  const io::detail::MappedFile file(path);
  return parse_obj(file.bytes(), path, description, options);
}

}  // namespace cloudforge
