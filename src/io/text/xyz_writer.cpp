// Plain-text point writer: blocks of points are formatted in parallel and written in order, so
// the bytes never depend on the thread count; floats in shortest round-trip form; atomic replace.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "cloudforge/core/parallel.hpp"
#include "cloudforge/io/text/xyz.hpp"
#include "io/atomic_file.hpp"
#include "io/field_codec.hpp"
#include "io/global_shift.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {
namespace {

using io::detail::append_number;

constexpr std::size_t kBlockPoints = 32768;

// Header names must survive the reader's tokenizer, so separators inside them become '_'.
std::string column_name(std::string_view name) {
  std::string out(name);
  for (char& ch : out) {
    if (ch == ' ' || ch == '\t' || ch == ',' || ch == ';' || ch == '\r' || ch == '\n') ch = '_';
  }
  return out;
}

class XyzFormatter {
 public:
  XyzFormatter(const PointCloud& cloud, char separator) : cloud_(cloud), separator_(separator) {}

  // "# x y z ..." for space-separated files; a plain "x,y,z,..." row for .csv so that
  // spreadsheets and CSV libraries see the names as column titles.
  std::string header() const {
    std::vector<std::string> names = {"x", "y", "z"};
    if (cloud_.has_normals()) names.insert(names.end(), {"nx", "ny", "nz"});
    if (cloud_.has_colors()) names.insert(names.end(), {"r", "g", "b"});
    if (cloud_.has_intensity()) names.emplace_back("intensity");
    for (const auto& entry : cloud_.extra) {
      const std::string base = column_name(entry.name);
      const std::size_t count = entry.attribute.count;
      // Multi-valued fields are spread over name_0, name_1, ... columns.
      for (std::size_t c = 0; c < count; ++c) {
        names.push_back(count == 1 ? base : base + "_" + std::to_string(c));
      }
    }
    std::string line = separator_ == ',' ? "" : "# ";
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (i > 0) line.push_back(separator_);
      line += names[i];
    }
    line.push_back('\n');
    return line;
  }

  void append_points(std::string& out, std::size_t begin, std::size_t end) const {
    for (std::size_t i = begin; i < end; ++i) append_point(out, i);
  }

 private:
  void append_float(std::string& out, float value, bool first = false) const {
    if (!first) out.push_back(separator_);
    append_number(out, value);
  }

  // Above the shift threshold the float's exact value, written as a double: the reader parses
  // coordinates as double, and the shortest float text (4100000.2 for 4100000.25) would read
  // back as another value, and a shifted one.
  void append_position(std::string& out, float value, bool first = false) const {
    if (!first) out.push_back(separator_);
    if (std::fabs(value) >= io::detail::kShiftThreshold) {
      append_number(out, static_cast<double>(value));
    } else {
      append_number(out, value);
    }
  }

  void append_point(std::string& out, std::size_t i) const {
    const Eigen::Vector3f& p = cloud_.points[i];
    if (cloud_.has_origin()) {  // true coordinates (docs/FORMATS.md, global shift)
      io::detail::append_coordinate(out, cloud_.origin.x(), p.x());
      out.push_back(separator_);
      io::detail::append_coordinate(out, cloud_.origin.y(), p.y());
      out.push_back(separator_);
      io::detail::append_coordinate(out, cloud_.origin.z(), p.z());
    } else {
      append_position(out, p.x(), /*first=*/true);
      append_position(out, p.y());
      append_position(out, p.z());
    }
    if (cloud_.has_normals()) {
      const Eigen::Vector3f& n = cloud_.normals[i];
      append_float(out, n.x());
      append_float(out, n.y());
      append_float(out, n.z());
    }
    if (cloud_.has_colors()) {
      const Rgb8 c = cloud_.colors[i];
      for (std::uint8_t channel : {c.r, c.g, c.b}) {
        out.push_back(separator_);
        append_number(out, static_cast<std::uint64_t>(channel));
      }
    }
    if (cloud_.has_intensity()) append_float(out, cloud_.intensity[i]);
    for (const auto& entry : cloud_.extra) {
      const Attribute& a = entry.attribute;
      for (std::size_t c = 0; c < a.count; ++c) {
        out.push_back(separator_);
        io::detail::append_scalar(out, a.type, a.bytes.data() + (i * a.count + c) * a.value_size());
      }
    }
    out.push_back('\n');
  }

  const PointCloud& cloud_;
  char separator_;
};

bool has_csv_extension(const std::string& path) {
  return io::detail::lowercase(std::filesystem::path(path).extension().string()) == ".csv";
}

}  // namespace

void write_xyz(const std::string& path, const PointCloud& cloud, const XyzWriteOptions& options) {
  cloud.validate();
  const Progress& progress = options.progress;
  const XyzFormatter formatter(cloud, has_csv_extension(path) ? ',' : ' ');
  io::detail::AtomicFile file(path, {.force = options.force});
  file.write(formatter.header());

  const std::size_t n = cloud.size();
  const std::size_t blocks = (n + kBlockPoints - 1) / kBlockPoints;
  // A batch of blocks is formatted at once, bounding memory to a few megabytes per thread.
  const std::size_t batch = std::max<std::size_t>(4, 2 * thread_limit());
  std::vector<std::string> texts(batch);
  for (std::size_t first = 0; first < blocks; first += batch) {
    progress.check_cancelled();
    const std::size_t count = std::min(batch, blocks - first);
    parallel_for(count, 1, [&](std::size_t begin, std::size_t end) {
      for (std::size_t b = begin; b < end; ++b) {
        const std::size_t lo = (first + b) * kBlockPoints;
        texts[b].clear();
        formatter.append_points(texts[b], lo, std::min(n, lo + kBlockPoints));
      }
    });
    for (std::size_t b = 0; b < count; ++b) file.write(texts[b]);
    progress.update(static_cast<double>(first + count) / static_cast<double>(blocks),
                    "writing XYZ");
  }
  file.commit();
  progress.update(1.0, "writing XYZ");
}

}  // namespace cloudforge
