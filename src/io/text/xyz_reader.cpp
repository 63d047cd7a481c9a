// Plain-text point reader: a header (or the first data line) fixes the columns; the data section
// is then cut at line boundaries into fixed-size chunks, parsed in parallel and joined in order,
// so the result never depends on the thread count.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/text/xyz.hpp"
#include "io/global_shift.hpp"
#include "io/mapped_file.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

using io::detail::LineScanner;
using io::detail::parse_number;
using io::detail::split_tokens;

constexpr std::size_t kChunkBytes = std::size_t{2} << 20;
constexpr std::size_t kMaxComments = 64;
constexpr double kFloatExactIntegers = 16777216.0;  // 2^24: above it float skips integers

enum class Role : std::uint8_t { X, Y, Z, Nx, Ny, Nz, R, G, B, Intensity, Extra };

struct Column {
  Role role = Role::Extra;
  std::string name;  // canonical for known roles, as written for extra fields
};

struct Layout {
  std::vector<Column> columns;

  // Position of the column with `role`, or -1.
  int index(Role role) const {
    for (std::size_t i = 0; i < columns.size(); ++i) {
      if (columns[i].role == role) return static_cast<int>(i);
    }
    return -1;
  }
  bool has(Role role) const { return index(role) >= 0; }
  bool is_color(std::size_t column) const {
    const Role role = columns[column].role;
    return role == Role::R || role == Role::G || role == Role::B;
  }
};

std::string_view role_name(Role role) {
  switch (role) {
    case Role::X:
      return "x";
    case Role::Y:
      return "y";
    case Role::Z:
      return "z";
    case Role::Nx:
      return "nx";
    case Role::Ny:
      return "ny";
    case Role::Nz:
      return "nz";
    case Role::R:
      return "r";
    case Role::G:
      return "g";
    case Role::B:
      return "b";
    case Role::Intensity:
      return "intensity";
    case Role::Extra:
      break;
  }
  return "extra";
}

Role role_from_name(const std::string& lower) {
  if (lower == "x") return Role::X;
  if (lower == "y") return Role::Y;
  if (lower == "z") return Role::Z;
  if (lower == "nx" || lower == "normal_x") return Role::Nx;
  if (lower == "ny" || lower == "normal_y") return Role::Ny;
  if (lower == "nz" || lower == "normal_z") return Role::Nz;
  if (lower == "r" || lower == "red") return Role::R;
  if (lower == "g" || lower == "green") return Role::G;
  if (lower == "b" || lower == "blue") return Role::B;
  if (lower == "intensity" || lower == "i" || lower == "scalar_intensity") return Role::Intensity;
  return Role::Extra;
}

Column column(Role role) {
  return {role, std::string(role_name(role))};
}

Layout layout_of(std::initializer_list<Role> roles) {
  Layout layout;
  for (Role role : roles) layout.columns.push_back(column(role));
  return layout;
}

bool is_number(std::string_view token) {
  float value = 0.0f;
  return parse_number(token, value);
}

// Digits with an optional sign: the form of a 0..255 colour value.
bool is_integer_text(std::string_view token) {
  if (!token.empty() && (token.front() == '+' || token.front() == '-')) token.remove_prefix(1);
  // A plain loop: find_first_not_of costs a memchr per character on this hot path.
  for (char ch : token) {
    if (ch < '0' || ch > '9') return false;
  }
  return !token.empty();
}

bool is_color_byte(std::string_view token) {
  std::int64_t value = 0;
  return is_integer_text(token) && parse_number(token, value) && value >= 0 && value <= 255;
}

std::string_view unquote(std::string_view token) {
  if (token.size() >= 2 && (token.front() == '"' || token.front() == '\'') &&
      token.back() == token.front()) {
    return token.substr(1, token.size() - 2);
  }
  return token;
}

// The text after a '#' or '//' comment marker, or nullopt for a line that is not a comment.
std::optional<std::string_view> comment_body(std::string_view content) {
  if (content.starts_with('#')) return content.substr(1);
  if (content.starts_with("//")) return content.substr(2);
  return std::nullopt;
}

// A group (normal or colour) named only in part keeps its columns as extra fields.
void demote_partial_group(Layout& layout, std::initializer_list<Role> group) {
  std::size_t present = 0;
  for (Role role : group) present += layout.has(role) ? 1 : 0;
  if (present == 0 || present == group.size()) return;
  for (Column& c : layout.columns) {
    for (Role role : group) {
      if (c.role == role) c.role = Role::Extra;
    }
  }
}

struct ParseError {
  std::size_t line = 0;
  std::string message;
};

// Header names -> layout; nullopt when x, y or z is missing (the line is then not a header).
std::optional<Layout> layout_from_names(const std::vector<std::string_view>& tokens,
                                        std::optional<ParseError>& error) {
  Layout layout;
  std::vector<std::string> seen;
  for (std::string_view token : tokens) {
    const std::string_view written = unquote(token);
    const Role role = role_from_name(io::detail::lowercase(written));
    Column c = role == Role::Extra ? Column{role, std::string(written)} : column(role);
    if (std::find(seen.begin(), seen.end(), c.name) != seen.end()) {
      error = ParseError{0, "column '" + c.name + "' appears twice in the header"};
      return std::nullopt;
    }
    seen.push_back(c.name);
    layout.columns.push_back(std::move(c));
  }
  demote_partial_group(layout, {Role::Nx, Role::Ny, Role::Nz});
  demote_partial_group(layout, {Role::R, Role::G, Role::B});
  if (!layout.has(Role::X) || !layout.has(Role::Y) || !layout.has(Role::Z)) return std::nullopt;
  return layout;
}

// Columns of a file without a header, from the first data line (rules in xyz.hpp).
std::optional<Layout> layout_from_count(const std::vector<std::string_view>& tokens,
                                        bool pts_order) {
  using enum Role;
  switch (tokens.size()) {
    case 3:
      return layout_of({X, Y, Z});
    case 4:
      return layout_of({X, Y, Z, Intensity});
    case 6:
      if (is_color_byte(tokens[3]) && is_color_byte(tokens[4]) && is_color_byte(tokens[5])) {
        return layout_of({X, Y, Z, R, G, B});
      }
      return layout_of({X, Y, Z, Nx, Ny, Nz});
    case 7:
      // Leica .pts lines are x y z intensity r g b.
      if (pts_order) return layout_of({X, Y, Z, Intensity, R, G, B});
      return layout_of({X, Y, Z, R, G, B, Intensity});
    case 9:
      return layout_of({X, Y, Z, Nx, Ny, Nz, R, G, B});
    default:
      return std::nullopt;
  }
}

// What precedes the data: the column layout, leading comments and where the data starts.
struct Preamble {
  Layout layout;
  bool has_data = false;
  std::size_t data_begin = 0;    // byte offset of the first data line
  std::size_t lines_before = 0;  // lines before data_begin
  std::vector<std::string> comments;
};

class PreambleScanner {
 public:
  PreambleScanner(std::string_view text, std::string_view name, bool pts_order)
      : text_(text), name_(name), pts_order_(pts_order) {}

  Preamble scan() {
    LineScanner scanner(text_);
    std::string_view line;
    for (;;) {
      const std::size_t line_begin = scanner.offset();
      if (!scanner.next(line)) break;
      line_ = scanner.line_number();
      const std::string_view content = io::detail::trim(line);
      if (content.empty()) continue;
      if (const auto body = comment_body(content)) {
        comment_line(*body);
        continue;
      }
      split_tokens(content, tokens_, /*csv=*/true);
      if (tokens_.empty()) continue;  // only separators (",,,"): an empty CSV row
      if (content_line()) {
        result_.has_data = true;
        result_.data_begin = line_begin;
        result_.lines_before = line_ - 1;
        break;
      }
    }
    return std::move(result_);
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    throw IoError(std::string(name_), PositionKind::Line, line_, message);
  }

  // A comment before the data may be the header ("# x y z", "//X,Y,Z").
  void comment_line(std::string_view body) {
    if (!header_found_) {
      split_tokens(body, tokens_, /*csv=*/true);
      if (!tokens_.empty() && !is_number(tokens_.front()) && try_header(/*required=*/false)) return;
    }
    const std::string_view text = io::detail::trim(body);
    if (!text.empty() && result_.comments.size() < kMaxComments) {
      result_.comments.emplace_back(text);
    }
  }

  // Handles a non-comment line before the data; true when it is the first data line.
  bool content_line() {
    if (header_found_) return true;  // the data parser reports anything malformed
    if (!is_number(tokens_.front())) {
      try_header(/*required=*/true);
      return false;
    }
    // Only Leica .pts files start with a point count; elsewhere one integer is a 1-column line.
    if (pts_order_ && !count_line_skipped_ && tokens_.size() == 1 &&
        is_integer_text(tokens_.front())) {
      count_line_skipped_ = true;
      return false;
    }
    const auto layout = layout_from_count(tokens_, pts_order_);
    if (!layout) {
      fail("cannot tell what " + std::to_string(tokens_.size()) +
           " columns hold without a header line (3, 4, 6, 7 or 9 columns have a default "
           "meaning; otherwise start the file with e.g. '# x y z nx ny nz')");
    }
    result_.layout = *layout;
    return true;
  }

  bool try_header(bool required) {
    std::optional<ParseError> error;
    auto layout = layout_from_names(tokens_, error);
    if (error) fail(error->message);
    if (!layout) {
      if (required) fail("the header line must name x, y and z columns");
      return false;
    }
    result_.layout = std::move(*layout);
    header_found_ = true;
    return true;
  }

  std::string_view text_;
  std::string_view name_;
  bool pts_order_;
  std::size_t line_ = 0;
  bool header_found_ = false;
  bool count_line_skipped_ = false;
  std::vector<std::string_view> tokens_;
  Preamble result_;
};

// The parsed values of one chunk of data lines, row-major.
struct Chunk {
  std::size_t begin = 0, end = 0;  // byte range in the text, whole lines
  std::vector<float> values;
  std::vector<double> coordinates;  // x y z of each row as double, for the global shift
  io::detail::ShiftScan shift;
  std::vector<double> extra_values;          // the extra columns of each row as double
  std::vector<std::uint8_t> extra_integral;  // per extra column: every value integer text
  std::vector<std::uint8_t> extra_large;     // per extra column: some |value| > 2^24
  std::size_t rows = 0;
  bool fractional_colors = false;   // some colour value has a fraction or exponent
  std::optional<ParseError> error;  // line relative to the chunk's first line
};

std::vector<Chunk> cut_chunks(std::string_view text, std::size_t begin) {
  std::vector<Chunk> chunks;
  while (begin < text.size()) {
    std::size_t end = text.size();
    if (text.size() - begin > kChunkBytes) {
      const std::size_t newline = text.find('\n', begin + kChunkBytes);
      if (newline != std::string_view::npos) end = newline + 1;
    }
    chunks.push_back({.begin = begin, .end = end});
    begin = end;
  }
  return chunks;
}

class ChunkParser {
 public:
  // `keep_wide`: also keep each row's coordinates and extra columns as double (the second pass,
  // only for a file that needs a global shift or int64 labels: the first keeps floats only,
  // since fresh memory for doubles doubled the read time of every plain file).
  ChunkParser(const Layout& layout, std::size_t bytes_per_line, bool keep_wide)
      : layout_(layout),
        bytes_per_line_(std::max<std::size_t>(bytes_per_line, 8)),
        keep_wide_(keep_wide) {
    for (std::size_t c = 0; c < layout.columns.size(); ++c) {
      color_.push_back(layout.is_color(c));
      const Role role = layout.columns[c].role;
      axis_.push_back(role == Role::X ? 0 : role == Role::Y ? 1 : role == Role::Z ? 2 : -1);
      extra_.push_back(role == Role::Extra ? static_cast<int>(extra_count_++) : -1);
    }
  }

  void parse(std::string_view text, Chunk& chunk) {
    const std::size_t columns = layout_.columns.size();
    chunk.values.reserve((text.size() / bytes_per_line_ + 1) * columns);
    if (keep_wide_) {
      chunk.coordinates.reserve((text.size() / bytes_per_line_ + 1) * 3);
      chunk.extra_values.reserve((text.size() / bytes_per_line_ + 1) * extra_count_);
    }
    chunk.extra_integral.assign(extra_count_, 1);
    chunk.extra_large.assign(extra_count_, 0);
    LineScanner scanner(text);
    std::string_view line;
    while (scanner.next(line)) {
      const std::string_view content = io::detail::trim(line);
      if (content.empty() || comment_body(content)) continue;
      split_tokens(content, tokens_, /*csv=*/true);
      if (tokens_.empty()) continue;  // only separators (",,,"): an empty CSV row
      if (tokens_.size() != columns) {
        chunk.error = ParseError{scanner.line_number(), "expected " + std::to_string(columns) +
                                                            " values, found " +
                                                            std::to_string(tokens_.size())};
        return;
      }
      if (!parse_row(chunk, scanner.line_number())) return;
      ++chunk.rows;
    }
  }

 private:
  bool parse_row(Chunk& chunk, std::size_t line) {
    double xyz[3] = {0.0, 0.0, 0.0};
    for (std::size_t c = 0; c < tokens_.size(); ++c) {
      float value = 0.0f;
      bool parsed = false;
      if (axis_[c] >= 0) {
        parsed = parse_coordinate(tokens_[c], xyz[axis_[c]], value);
      } else if (extra_[c] >= 0) {
        // Extras as double too: integer labels above 2^24 are kept exact (int64).
        double wide = 0.0;
        parsed = parse_coordinate(tokens_[c], wide, value);
        const auto e = static_cast<std::size_t>(extra_[c]);
        if (keep_wide_) chunk.extra_values.push_back(wide);
        const bool integer = is_integer_text(tokens_[c]) && std::fabs(wide) < 9.2e18;
        if (!integer) chunk.extra_integral[e] = 0;
        if (std::fabs(wide) > kFloatExactIntegers) chunk.extra_large[e] = 1;
      } else {
        parsed = parse_number(tokens_[c], value);
      }
      if (!parsed) {
        chunk.error =
            ParseError{line, "'" + std::string(tokens_[c]) + "' is not a number (column " +
                                 layout_.columns[c].name + ")"};
        return false;
      }
      if (color_[c] && !check_color(tokens_[c], value, chunk, line)) return false;
      chunk.values.push_back(value);
    }
    if (keep_wide_) chunk.coordinates.insert(chunk.coordinates.end(), xyz, xyz + 3);
    chunk.shift.add(xyz[0], xyz[1], xyz[2]);
    return true;
  }

  // Parses a coordinate as double, and as the float a float parse would give: the narrowed
  // double, except where narrowing could round differently (the double exactly halfway between
  // two floats, or outside float's normal range), where the token is parsed again as float.
  static bool parse_coordinate(std::string_view token, double& wide, float& value) {
    if (!parse_number(token, wide)) return false;
    const double magnitude = std::fabs(wide);
    constexpr double kMax = std::numeric_limits<float>::max();
    constexpr double kMin = std::numeric_limits<float>::min();
    if (!(magnitude <= kMax) || (magnitude < kMin && wide != 0.0)) {
      return parse_number(token, value);
    }
    // Exactly halfway between two floats: the 29 mantissa bits float drops are 1000...0 (a
    // bit test, not nextafter: this runs for every coordinate).
    std::uint64_t bits = 0;
    std::memcpy(&bits, &wide, sizeof bits);
    constexpr std::uint64_t kDropped = (std::uint64_t{1} << 29) - 1;
    if ((bits & kDropped) == (std::uint64_t{1} << 28)) return parse_number(token, value);
    value = static_cast<float>(wide);
    return true;
  }

  bool check_color(std::string_view token, float value, Chunk& chunk, std::size_t line) const {
    if (!is_integer_text(token)) {
      chunk.fractional_colors = true;
      return true;
    }
    if (value >= 0.0f && value <= 255.0f) return true;
    chunk.error = ParseError{line, "colour value " + std::string(token) + " is outside 0..255"};
    return false;
  }

  const Layout& layout_;
  std::size_t bytes_per_line_;
  bool keep_wide_;
  std::vector<bool> color_;
  std::vector<int> axis_;   // 0, 1, 2 for the x, y, z columns, else -1
  std::vector<int> extra_;  // index among the extra columns, else -1
  std::size_t extra_count_ = 0;
  std::vector<std::string_view> tokens_;
};

std::uint8_t color_byte(float value, bool fractional) {
  if (!fractional) return static_cast<std::uint8_t>(value);  // checked 0..255 integers
  const double scaled = static_cast<double>(value) * 255.0;
  if (!(scaled > 0.0)) return 0;  // also maps NaN to 0
  return static_cast<std::uint8_t>(std::lround(std::min(scaled, 255.0)));
}

// Moves the chunks' row-major values into the cloud's arrays.
class CloudAssembler {
 public:
  // `int64_extras`: per extra column, whether it is stored as int64 (integer labels > 2^24).
  CloudAssembler(const Layout& layout, std::size_t points, bool fractional_colors,
                 const std::vector<bool>& int64_extras, PointCloud& cloud)
      : layout_(layout), fractional_(fractional_colors), cloud_(cloud), origin_(cloud.origin) {
    cloud.points.resize(points);
    if (layout.has(Role::Nx)) cloud.normals.resize(points);
    if (layout.has(Role::R)) cloud.colors.resize(points);
    if (layout.has(Role::Intensity)) cloud.intensity.resize(points);
    for (std::size_t c = 0; c < layout.columns.size(); ++c) {
      if (layout.columns[c].role != Role::Extra) continue;
      if (int64_extras[extras_.size() + wide_extras_.size()]) {
        Attribute& a = cloud.extra.add(layout.columns[c].name, ScalarType::Int64, 1, points);
        wide_extras_.push_back({extras_.size() + wide_extras_.size(), a.as<std::int64_t>().data()});
        continue;
      }
      Attribute& a = cloud.extra.add(layout.columns[c].name, ScalarType::Float32, 1, points);
      extras_.push_back({c, a.as<float>().data()});
    }
  }

  void place(const Chunk& chunk, std::size_t first_point) const {
    const std::size_t columns = layout_.columns.size();
    const int x = layout_.index(Role::X), y = layout_.index(Role::Y), z = layout_.index(Role::Z);
    const int nx = layout_.index(Role::Nx), ny = layout_.index(Role::Ny);
    const int nz = layout_.index(Role::Nz);
    const int r = layout_.index(Role::R), g = layout_.index(Role::G), b = layout_.index(Role::B);
    const int intensity = layout_.index(Role::Intensity);
    for (std::size_t row = 0; row < chunk.rows; ++row) {
      const float* v = chunk.values.data() + row * columns;
      const std::size_t i = first_point + row;
      if (shifted_) {
        const double* w = chunk.coordinates.data() + row * 3;
        cloud_.points[i] = {io::detail::shifted(w[0], origin_.x()),
                            io::detail::shifted(w[1], origin_.y()),
                            io::detail::shifted(w[2], origin_.z())};
      } else {
        cloud_.points[i] = {v[x], v[y], v[z]};
      }
      if (nx >= 0) cloud_.normals[i] = {v[nx], v[ny], v[nz]};
      if (r >= 0) {
        cloud_.colors[i] = {color_byte(v[r], fractional_), color_byte(v[g], fractional_),
                            color_byte(v[b], fractional_)};
      }
      if (intensity >= 0) cloud_.intensity[i] = v[intensity];
      for (const auto& [c, out] : extras_) out[i] = v[c];
      const std::size_t extra_columns = extras_.size() + wide_extras_.size();
      for (const auto& [e, out] : wide_extras_) {
        out[i] = static_cast<std::int64_t>(chunk.extra_values[row * extra_columns + e]);
      }
    }
  }

 private:
  struct ExtraTarget {
    std::size_t column;
    float* out;
  };
  const Layout& layout_;
  bool fractional_;
  PointCloud& cloud_;
  Eigen::Vector3d origin_;
  bool shifted_ = cloud_.has_origin();
  std::vector<ExtraTarget> extras_;
  struct WideExtraTarget {
    std::size_t extra;  // index among the extra columns
    std::int64_t* out;
  };
  std::vector<WideExtraTarget> wide_extras_;
};

bool has_pts_extension(std::string_view name) {
  return io::detail::lowercase(std::filesystem::path(name).extension().string()) == ".pts";
}

std::size_t first_line_length(std::string_view text, std::size_t begin) {
  const std::size_t newline = text.find('\n', begin);
  return (newline == std::string_view::npos ? text.size() : newline) - begin + 1;
}

void parse_chunks(std::string_view text, const Preamble& preamble, std::vector<Chunk>& chunks,
                  bool keep_wide, const Progress& progress) {
  std::mutex progress_mutex;
  std::size_t chunks_done = 0;
  std::atomic<bool> cancelled{false};
  const std::size_t line_bytes = first_line_length(text, preamble.data_begin);
  parallel_for(chunks.size(), 1, [&](std::size_t begin, std::size_t end) {
    ChunkParser parser(preamble.layout, line_bytes, keep_wide);
    for (std::size_t k = begin; k < end; ++k) {
      if (cancelled.load(std::memory_order_relaxed)) return;
      Chunk& chunk = chunks[k];
      parser.parse(text.substr(chunk.begin, chunk.end - chunk.begin), chunk);
      const std::lock_guard lock(progress_mutex);
      progress.update(static_cast<double>(++chunks_done) / static_cast<double>(chunks.size()),
                      "reading XYZ");
      if (progress.cancel != nullptr && progress.cancel->load()) cancelled = true;
    }
  });
  progress.check_cancelled();
}

// The first error in file order, with its line made absolute.
void throw_first_error(std::string_view text, const Preamble& preamble,
                       const std::vector<Chunk>& chunks, std::string_view name) {
  for (const Chunk& chunk : chunks) {
    if (!chunk.error) continue;
    const auto data_before = text.substr(preamble.data_begin, chunk.begin - preamble.data_begin);
    const std::size_t lines_before =
        preamble.lines_before +
        static_cast<std::size_t>(std::count(data_before.begin(), data_before.end(), '\n'));
    throw IoError(std::string(name), PositionKind::Line, lines_before + chunk.error->line,
                  chunk.error->message);
  }
}

void describe(const Preamble& preamble, const PointCloud& cloud, bool fractional_colors,
              FileDescription& description) {
  description = {};
  description.format = FileFormat::Xyz;
  description.encoding = Encoding::Ascii;
  description.points = cloud.size();
  description.width = cloud.width;
  description.height = cloud.height;
  description.comments = preamble.comments;
  for (std::size_t c = 0; c < preamble.layout.columns.size(); ++c) {
    FieldInfo field;
    field.name = preamble.layout.columns[c].name;
    const bool byte_color = preamble.layout.is_color(c) && !fractional_colors;
    field.type = byte_color ? ScalarType::UInt8 : ScalarType::Float32;
    if (preamble.layout.columns[c].role == Role::Extra) {
      if (const Attribute* a = cloud.extra.find(field.name)) field.type = a->type;
    }
    description.fields.push_back(std::move(field));
  }
}

}  // namespace

PointCloud parse_xyz(std::span<const std::byte> bytes, std::string_view name,
                     FileDescription* description, const ReadOptions& options) {
  const Progress& progress = options.progress;
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  const Preamble preamble = PreambleScanner(text, name, has_pts_extension(name)).scan();
  std::vector<Chunk> chunks;
  if (preamble.has_data) chunks = cut_chunks(text, preamble.data_begin);
  parse_chunks(text, preamble, chunks, /*keep_wide=*/false, progress);
  throw_first_error(text, preamble, chunks, name);

  std::size_t points = 0;
  bool fractional_colors = false;
  std::vector<std::size_t> first_point;
  io::detail::ShiftScan shift;
  for (const Chunk& chunk : chunks) {
    first_point.push_back(points);
    points += chunk.rows;
    fractional_colors = fractional_colors || chunk.fractional_colors;
    shift.append(chunk.shift);
  }
  std::size_t extra_columns = 0;
  for (const Column& c : preamble.layout.columns) extra_columns += c.role == Role::Extra ? 1 : 0;
  std::vector<bool> int64_extras(extra_columns, false), integral(extra_columns, true);
  for (const Chunk& chunk : chunks) {
    for (std::size_t e = 0; e < chunk.extra_large.size(); ++e) {
      integral[e] = integral[e] && chunk.extra_integral[e] != 0;
      int64_extras[e] = int64_extras[e] || chunk.extra_large[e] != 0;
    }
  }
  for (std::size_t e = 0; e < extra_columns; ++e) int64_extras[e] = int64_extras[e] && integral[e];
  PointCloud cloud;
  cloud.origin = shift.origin();
  const bool any_int64 =
      std::find(int64_extras.begin(), int64_extras.end(), true) != int64_extras.end();
  if (cloud.has_origin() || any_int64) {
    // The rare file that needs doubles is parsed again, keeping them (same rows, same results).
    for (Chunk& chunk : chunks) chunk = Chunk{chunk.begin, chunk.end};
    parse_chunks(text, preamble, chunks, /*keep_wide=*/true, progress);
  }
  if (preamble.has_data) {
    const CloudAssembler assembler(preamble.layout, points, fractional_colors, int64_extras, cloud);
    parallel_for(chunks.size(), 1, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) assembler.place(chunks[k], first_point[k]);
    });
  }
  cloud.set_unorganized();
  if (description != nullptr) describe(preamble, cloud, fractional_colors, *description);
  progress.update(1.0, "reading XYZ");
  return cloud;
}

PointCloud read_xyz(const std::string& path, FileDescription* description,
                    const ReadOptions& options) {
  const io::detail::MappedFile file(path);
  return parse_xyz(file.bytes(), path, description, options);
}

}  // namespace cloudforge
