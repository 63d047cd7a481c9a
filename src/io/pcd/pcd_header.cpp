#include "io/pcd/pcd_header.hpp"

#include <cmath>
#include <limits>

#include "cloudforge/core/error.hpp"
#include "io/text_scan.hpp"

namespace cloudforge::io::detail {
namespace {

// Largest COUNT we accept: PCL's largest descriptors hold a few thousand values per point.
constexpr std::uint64_t kMaxFieldCount = 1u << 20;
constexpr std::size_t kMaxFields = 4096;

struct HeaderParser {
  const std::string& file;
  LineScanner lines;
  std::vector<std::string_view> tokens;
  PcdHeader header;
  std::vector<std::string_view> sizes, types, counts;
  bool seen_fields = false, seen_width = false, seen_points = false;
  std::size_t points_line = 0;

  std::size_t size_line = 0, type_line = 0, count_line = 0;

  [[noreturn]] void fail(const std::string& message) const {
    throw IoError(file, PositionKind::Line, lines.line_number(), message);
  }
  [[noreturn]] void fail_at(std::size_t line, const std::string& message) const {
    throw IoError(file, PositionKind::Line, line ? line : lines.line_number(), message);
  }

  std::uint64_t unsigned_value(std::string_view token, const char* what,
                               std::size_t line = 0) const {
    std::uint64_t v = 0;
    if (!parse_number(token, v)) {
      fail_at(line, std::string(what) + ": expected a non-negative integer, got '" +
                        std::string(token) + "'");
    }
    return v;
  }

  void expect_values(const char* key, std::size_t n) const {
    if (tokens.size() - 1 != n) {
      fail(std::string(key) + ": expected " + std::to_string(n) + " values, got " +
           std::to_string(tokens.size() - 1));
    }
  }

  void parse_viewpoint() {
    expect_values("VIEWPOINT", 7);
    float v[7];
    for (int i = 0; i < 7; ++i) {
      if (!parse_number(tokens[i + 1], v[i])) {
        fail("VIEWPOINT: expected a number, got '" + std::string(tokens[i + 1]) + "'");
      }
    }
    Eigen::Quaternionf q(v[3], v[4], v[5], v[6]);
    const float norm = q.norm();
    if (!(norm > 0) || !std::isfinite(norm)) fail("VIEWPOINT: the rotation quaternion is zero");
    header.viewpoint = Eigen::Isometry3f::Identity();
    header.viewpoint.linear() = q.normalized().toRotationMatrix();
    header.viewpoint.translation() = Eigen::Vector3f(v[0], v[1], v[2]);
  }

  void parse_data() {
    expect_values("DATA", 1);
    const std::string mode = lowercase(tokens[1]);
    if (mode == "ascii")
      header.data = Encoding::Ascii;
    else if (mode == "binary")
      header.data = Encoding::Binary;
    else if (mode == "binary_compressed")
      header.data = Encoding::Compressed;
    else
      fail("DATA: expected ascii, binary or binary_compressed, got '" + std::string(tokens[1]) +
           "'");
  }

  // Builds the field list once SIZE, TYPE and COUNT are known.
  void build_fields() {
    if (!seen_fields) fail("the header has no FIELDS line");
    const std::size_t n = header.fields.size();
    if (sizes.size() != n) {
      fail_at(size_line, "SIZE has " + std::to_string(sizes.size()) + " values but FIELDS names " +
                             std::to_string(n) + " fields");
    }
    if (types.size() != n) {
      fail_at(type_line, "TYPE has " + std::to_string(types.size()) + " values but FIELDS names " +
                             std::to_string(n) + " fields");
    }
    if (!counts.empty() && counts.size() != n) {
      fail_at(count_line, "COUNT has " + std::to_string(counts.size()) +
                              " values but FIELDS names " + std::to_string(n) + " fields");
    }
    std::size_t offset = 0;
    for (std::size_t i = 0; i < n; ++i) {
      PcdField& f = header.fields[i];
      const std::uint64_t size = unsigned_value(sizes[i], "SIZE", size_line);
      const std::string_view type = types[i];
      const auto scalar = type.size() == 1 ? scalar_from_pcd(type[0], size) : std::nullopt;
      if (!scalar) {
        if (type != "I" && type != "U" && type != "F") {
          fail_at(type_line, "TYPE of field '" + f.name + "': expected I, U or F, got '" +
                                 std::string(type) + "'");
        }
        fail_at(size_line, "field '" + f.name + "': SIZE " + std::to_string(size) +
                               " is not valid for TYPE " + std::string(type) +
                               (type == "F" ? " (expected 4 or 8)" : " (expected 1, 2, 4 or 8)"));
      }
      f.type = *scalar;
      f.count = counts.empty() ? 1 : unsigned_value(counts[i], "COUNT", count_line);
      if (f.count == 0 || f.count > kMaxFieldCount) {
        fail_at(count_line,
                "COUNT of field '" + f.name + "' must be 1 to " + std::to_string(kMaxFieldCount));
      }
      f.offset = offset;
      offset += f.bytes();
    }
    header.point_size = offset;
  }

  void parse_line(std::string_view line) {
    split_tokens(line, tokens);
    if (tokens.empty()) return;
    const std::string key = lowercase(tokens[0]);
    auto rest = [&] { return std::vector<std::string_view>(tokens.begin() + 1, tokens.end()); };
    if (key == "version") {
      expect_values("VERSION", 1);
      header.version = std::string(tokens[1]);
    } else if (key == "fields" || key == "columns") {
      if (tokens.size() < 2) fail("FIELDS: expected at least one field name");
      if (tokens.size() - 1 > kMaxFields) fail("FIELDS: too many fields");
      header.fields.clear();
      for (std::string_view name : rest()) {
        for (const PcdField& f : header.fields) {
          if (f.name == name && name != "_")
            fail("FIELDS: field '" + std::string(name) + "' appears twice");
        }
        header.fields.push_back({std::string(name)});
      }
      seen_fields = true;
      header.fields_line = lines.line_number();
    } else if (key == "size") {
      sizes = rest();
      size_line = lines.line_number();
    } else if (key == "type") {
      types = rest();
      type_line = lines.line_number();
    } else if (key == "count") {
      counts = rest();
      count_line = lines.line_number();
    } else if (key == "width") {
      expect_values("WIDTH", 1);
      const std::uint64_t w = unsigned_value(tokens[1], "WIDTH");
      if (w > std::numeric_limits<std::uint32_t>::max()) fail("WIDTH is too large");
      header.width = static_cast<std::uint32_t>(w);
      seen_width = true;
    } else if (key == "height") {
      expect_values("HEIGHT", 1);
      const std::uint64_t h = unsigned_value(tokens[1], "HEIGHT");
      if (h > std::numeric_limits<std::uint32_t>::max()) fail("HEIGHT is too large");
      header.height = static_cast<std::uint32_t>(h);
    } else if (key == "viewpoint") {
      parse_viewpoint();
    } else if (key == "points") {
      expect_values("POINTS", 1);
      header.points = unsigned_value(tokens[1], "POINTS");
      seen_points = true;
      points_line = lines.line_number();
    } else if (key == "data") {
      parse_data();
    } else {
      fail(
          "expected a PCD header keyword (VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, "
          "VIEWPOINT, POINTS, DATA), got '" +
          std::string(tokens[0].substr(0, 40)) + "'");
    }
  }

  void check_layout() {
    const std::uint64_t cells = static_cast<std::uint64_t>(header.width) * header.height;
    if (!seen_points && !seen_width) fail("the header has neither WIDTH nor POINTS");
    if (!seen_points) header.points = cells;
    if (!seen_width) {
      if (header.points > std::numeric_limits<std::uint32_t>::max()) fail("POINTS is too large");
      header.width = static_cast<std::uint32_t>(header.points);
      header.height = 1;
    } else if (cells != header.points) {
      throw IoError(file, PositionKind::Line, points_line,
                    "POINTS says " + std::to_string(header.points) + " but WIDTH*HEIGHT is " +
                        std::to_string(header.width) + "*" + std::to_string(header.height) + " = " +
                        std::to_string(cells));
    }
  }
};

}  // namespace

PcdHeader parse_pcd_header(std::span<const std::byte> bytes, const std::string& file) {
  if (bytes.empty()) throw IoError(file, "empty file (expected a PCD header)");
  HeaderParser p{file, LineScanner(bytes), {}, {}, {}, {}, {}};
  std::string_view line;
  while (p.lines.next(line)) {
    const std::string_view t = trim(line);
    if (t.empty()) continue;
    if (t.front() == '#') {
      p.header.comments.emplace_back(t.substr(1));
      continue;
    }
    p.parse_line(t);
    if (!p.tokens.empty() && lowercase(p.tokens[0]) == "data") {
      p.build_fields();
      p.check_layout();
      p.header.data_offset = p.lines.offset();
      p.header.data_line = p.lines.line_number();
      return p.header;
    }
  }
  throw IoError(file, PositionKind::Line, p.lines.line_number(),
                "the header ends without a DATA line");
}

std::string format_pcd_header(const PcdHeader& header) {
  std::string out = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& f : header.fields) out += " " + f.name;
  out += "\nSIZE";
  for (const auto& f : header.fields) out += " " + std::to_string(scalar_size(f.type));
  out += "\nTYPE";
  for (const auto& f : header.fields) out += std::string(" ") + pcd_letter(f.type);
  out += "\nCOUNT";
  for (const auto& f : header.fields) out += " " + std::to_string(f.count);
  out += "\nWIDTH " + std::to_string(header.width) + "\nHEIGHT " + std::to_string(header.height);
  out += "\nVIEWPOINT";
  const Eigen::Vector3f t = header.viewpoint.translation();
  const Eigen::Quaternionf q(header.viewpoint.linear());
  for (float v : {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()}) {
    out += ' ';
    append_number(out, v);
  }
  out += "\nPOINTS " + std::to_string(header.points) + "\nDATA ";
  out += header.data == Encoding::Ascii    ? "ascii"
         : header.data == Encoding::Binary ? "binary"
                                           : "binary_compressed";
  out += '\n';
  return out;
}

}  // namespace cloudforge::io::detail
