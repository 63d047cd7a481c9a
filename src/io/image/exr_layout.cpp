// Our own scan of OpenEXR headers (the attribute list of each part), bounding what OpenEXR will
// allocate before it is given the bytes. Only the attributes that size buffers are decoded.
#include "io/image/exr_layout.hpp"

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "cloudforge/core/error.hpp"
#include "io/image/image_codec.hpp"

namespace cloudforge::io::detail {
namespace {

constexpr std::uint32_t kTiledFlag = 0x200, kLongNamesFlag = 0x400, kDeepFlag = 0x800,
                        kMultipartFlag = 0x1000;
constexpr std::size_t kMaxChannels = 1024;  // far beyond any renderer's layers

struct PartHeader {
  bool has_channels = false, has_compression = false, has_data = false, has_display = false;
  bool has_tiles = false, tiled_type = false, deep_type = false;
  std::uint64_t bytes_per_pixel = 0;
  std::uint8_t compression = 0;
  std::uint32_t tile_w = 0, tile_h = 0;
  ExrWindow data, display;
  std::int64_t chunk_count = -1;  // multi-part files say it
};

class HeaderReader {
 public:
  HeaderReader(std::span<const std::byte> bytes, std::string_view name)
      : bytes_(bytes), name_(name) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw IoError(std::string(name_), "EXR: " + what);
  }
  std::string_view file() const { return name_; }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  void need(std::size_t n) const {
    if (n > remaining()) fail("truncated header");
  }
  std::uint32_t u32() {
    need(4);
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | std::to_integer<std::uint32_t>(bytes_[pos_ + i]);
    pos_ += 4;
    return v;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  std::uint8_t u8() {
    need(1);
    return std::to_integer<std::uint8_t>(bytes_[pos_++]);
  }
  // A null-terminated name of at most max_length characters (empty: the end of a list).
  std::string name(std::size_t max_length) {
    std::string out;
    for (;;) {
      const char c = static_cast<char>(u8());
      if (c == '\0') return out;
      if (out.size() == max_length) fail("name longer than " + std::to_string(max_length));
      out += c;
    }
  }
  void skip(std::size_t n) {
    need(n);
    pos_ += n;
  }

 private:
  std::span<const std::byte> bytes_;
  std::string_view name_;
  std::size_t pos_ = 0;
};

ExrWindow read_window(HeaderReader& in) {
  ExrWindow w;
  w.min_x = in.i32(), w.min_y = in.i32(), w.max_x = in.i32(), w.max_y = in.i32();
  return w;
}

// The channel list: per channel a name, pixel type, pLinear, 3 reserved bytes and sampling.
std::uint64_t read_channels(HeaderReader& in, std::size_t max_name) {
  std::uint64_t bytes = 0;
  for (std::size_t count = 0;; ++count) {
    if (in.name(max_name).empty()) return bytes;
    if (count == kMaxChannels) in.fail("more than " + std::to_string(kMaxChannels) + " channels");
    const std::int32_t type = in.i32();
    if (type < 0 || type > 2) in.fail("channel pixel type " + std::to_string(type));
    bytes += type == 1 ? 2 : 4;  // HALF, else UINT or FLOAT
    in.skip(4 + 8);              // pLinear, reserved, x and y sampling (OpenEXR checks these)
  }
}

void read_attribute(HeaderReader& in, PartHeader& part, const std::string& attribute,
                    std::size_t max_name) {
  const std::string type = in.name(max_name);
  const std::int32_t size = in.i32();
  if (size < 0 || static_cast<std::size_t>(size) > in.remaining()) {
    in.fail("attribute '" + attribute + "' of " + std::to_string(size) +
            " bytes does not fit the file");
  }
  const std::size_t end = in.position() + static_cast<std::size_t>(size);
  auto expect = [&](const char* wanted, std::size_t bytes) {
    if (type != wanted || static_cast<std::size_t>(size) < bytes) {
      in.fail("attribute '" + attribute + "' is not a " + wanted);
    }
  };
  if (attribute == "channels") {
    expect("chlist", 1);
    part.has_channels = true;
    part.bytes_per_pixel = read_channels(in, max_name);
    if (in.position() > end) in.fail("channel list overruns its attribute");
  } else if (attribute == "compression") {
    expect("compression", 1);
    part.has_compression = true;
    part.compression = in.u8();
    if (part.compression > 9) in.fail("compression " + std::to_string(part.compression));
  } else if (attribute == "dataWindow" || attribute == "displayWindow") {
    expect("box2i", 16);
    (attribute == "dataWindow" ? part.has_data : part.has_display) = true;
    (attribute == "dataWindow" ? part.data : part.display) = read_window(in);
  } else if (attribute == "tiles") {
    expect("tiledesc", 9);
    part.has_tiles = true;
    part.tile_w = in.u32(), part.tile_h = in.u32();
  } else if (attribute == "type") {
    std::string text;
    for (std::int32_t i = 0; i < size; ++i) text += static_cast<char>(in.u8());
    part.deep_type = text.rfind("deep", 0) == 0;
    part.tiled_type = text == "tiledimage" || text == "deeptile";
  } else if (attribute == "chunkCount") {
    expect("int", 4);
    part.chunk_count = in.i32();
  }
  if (in.position() > end) in.fail("attribute '" + attribute + "' overruns its size");
  in.skip(end - in.position());
}

// Lines per chunk of each compression (none, RLE, ZIPS, ZIP, PIZ, PXR24, B44, B44A, DWAA, DWAB).
constexpr std::uint64_t kLinesPerChunk[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};

// The chunks the first level holds: the least the offset table indexes (8 bytes each).
std::uint64_t check_part(const HeaderReader& in, const PartHeader& p, bool tiled,
                         std::uint64_t max_pixels, bool first) {
  if (!p.has_channels || !p.has_compression || !p.has_data || !p.has_display) {
    in.fail("header lacks channels, compression, dataWindow or displayWindow");
  }
  for (const ExrWindow* w : {&p.data, &p.display}) {
    if (w->max_x < w->min_x || w->max_y < w->min_y) {
      in.fail((w == &p.data ? "data" : "display") + std::string(" window is empty or inverted"));
    }
  }
  const std::uint64_t width = p.data.width(), height = p.data.height();
  // The same overflow-free size check as every decoder: every part's data window, and the
  // display window of the part read (the image is the display window).
  check_image_size(in.file(), width, height, max_pixels);
  if (first) check_image_size(in.file(), p.display.width(), p.display.height(), max_pixels);
  const std::string context = std::string(first ? "" : "a later part's ") + "data window";
  std::uint64_t chunk_pixels = width * std::min(height, kLinesPerChunk[p.compression]);
  std::uint64_t chunks = (height - 1) / kLinesPerChunk[p.compression] + 1;
  if (tiled) {
    if (!p.has_tiles || p.tile_w == 0 || p.tile_h == 0) in.fail("tiled part without tile size");
    chunk_pixels = std::uint64_t{p.tile_w} * p.tile_h;
    if (chunk_pixels > std::max<std::uint64_t>(width * height, 1 << 16)) {
      in.fail("tile size " + std::to_string(p.tile_w) + " x " + std::to_string(p.tile_h) +
              " does not fit the " + context);
    }
    chunks = ((width - 1) / p.tile_w + 1) * ((height - 1) / p.tile_h + 1);
  }
  const std::uint64_t budget = 16 * std::max<std::uint64_t>(max_pixels, 1 << 16);
  if (p.bytes_per_pixel > budget / std::max(chunk_pixels, width * height)) {
    in.fail(std::to_string(p.bytes_per_pixel) + " bytes per pixel over " +
            std::to_string(width * height) + " pixels exceed the limit of 16 bytes per pixel");
  }
  if (p.chunk_count >= 0) chunks = std::max(chunks, static_cast<std::uint64_t>(p.chunk_count));
  return chunks;
}

}  // namespace

ExrLayout scan_exr_headers(std::span<const std::byte> bytes, std::string_view name,
                           std::uint64_t max_pixels) {
  HeaderReader in(bytes, name);
  in.skip(4);  // the magic number, matched by the caller
  const std::uint32_t version = in.u32();
  if ((version & 0xff) != 2) in.fail("file version " + std::to_string(version & 0xff));
  if ((version & kDeepFlag) != 0) in.fail("deep images are not read (flat images only)");
  const bool multipart = (version & kMultipartFlag) != 0;
  const std::size_t max_name = (version & kLongNamesFlag) != 0 ? 255 : 31;
  ExrLayout layout;
  std::uint64_t chunks = 0;
  for (std::size_t index = 0;; ++index) {
    PartHeader part;
    std::string attribute = in.name(max_name);
    if (attribute.empty() && multipart && index > 0) break;  // the empty header ends the list
    if (attribute.empty()) in.fail("empty header");
    for (; !attribute.empty(); attribute = in.name(max_name)) {
      read_attribute(in, part, attribute, max_name);
    }
    if (part.deep_type) in.fail("deep images are not read (flat images only)");
    const bool tiled = multipart ? part.tiled_type : (version & kTiledFlag) != 0;
    chunks += check_part(in, part, tiled, max_pixels, index == 0);
    if (index == 0) layout = {part.data, part.display};
    // Each chunk has an 8-byte offset and a chunk header: a file that cannot hold them is cut.
    if (chunks > in.remaining() / 8) in.fail("more chunks than the file holds (truncated?)");
    if (!multipart) break;
  }
  return layout;
}

}  // namespace cloudforge::io::detail
