// OpenEXR through the C++ API of OpenEXR 3.1 (Imf::InputFile reads scanline and tiled parts,
// every compression), over bytes in memory. OpenEXR reports errors by exception: each becomes one
// IoError naming the file; its sizes are bounded by our header scan (exr_layout.hpp) first.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfThreading.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <exception>
#include <new>

#include "cloudforge/core/error.hpp"
#include "io/image/exr_layout.hpp"
#include "io/image/image_codec.hpp"

namespace cloudforge::io::detail {
namespace {

// Reading from the bytes in place (memory-mapped in OpenEXR's terms: no copy per chunk).
class MemoryInput final : public Imf::IStream {
 public:
  MemoryInput(std::span<const std::byte> bytes, const char* name)
      : Imf::IStream(name), bytes_(bytes) {}
  bool isMemoryMapped() const override { return true; }
  char* readMemoryMapped(int n) override {
    const char* at = take(n);
    return const_cast<char*>(at);  // OpenEXR only reads through it
  }
  bool read(char c[], int n) override {
    std::memcpy(c, take(n), static_cast<std::size_t>(n));
    return position_ < bytes_.size();
  }
  std::uint64_t tellg() override { return position_; }
  void seekg(std::uint64_t position) override { position_ = position; }

 private:
  const char* take(int n) {
    if (n < 0 || position_ > bytes_.size() ||
        static_cast<std::size_t>(n) > bytes_.size() - position_)
      throw std::runtime_error("unexpected end of file");
    const auto* at = reinterpret_cast<const char*>(bytes_.data()) + position_;
    position_ += static_cast<std::size_t>(n);
    return at;
  }
  std::span<const std::byte> bytes_;
  std::uint64_t position_ = 0;
};

class MemoryOutput final : public Imf::OStream {
 public:
  explicit MemoryOutput(std::vector<std::byte>& out) : Imf::OStream("memory.exr"), out_(out) {}
  void write(const char c[], int n) override {
    const auto size = static_cast<std::size_t>(n);
    if (position_ + size > out_.size()) out_.resize(position_ + size);
    std::memcpy(out_.data() + position_, c, size);
    position_ += size;
  }
  std::uint64_t tellp() override { return position_; }
  void seekp(std::uint64_t position) override { position_ = position; }

 private:
  std::vector<std::byte>& out_;
  std::uint64_t position_ = 0;
};

// The channels read, in the image's order: a depth channel (Z, depth, or the one layer.Z) first,
// then R,G,B(,A), then luminance Y, then R alone, then a file's only channel.
std::vector<std::string> chosen_channels(const Imf::ChannelList& list, std::string_view name) {
  std::vector<std::string> all, layer_depth;
  for (auto it = list.begin(); it != list.end(); ++it) {
    all.emplace_back(it.name());
    const std::string& n = all.back();
    if (n.size() > 2 && (n.ends_with(".Z") || n.ends_with(".depth"))) layer_depth.push_back(n);
  }
  auto has = [&](const char* n) { return list.findChannel(n) != nullptr; };
  for (const char* depth : {"Z", "depth", "Depth"}) {
    if (has(depth)) return {depth};
  }
  if (layer_depth.size() == 1) return layer_depth;
  if (has("R") && has("G") && has("B")) {
    if (has("A")) return {"R", "G", "B", "A"};
    return {"R", "G", "B"};
  }
  if (has("Y") && !has("RY") && !has("BY")) return {"Y"};
  if (has("R") && !has("G") && !has("B")) return {"R"};
  if (all.size() == 1) return all;
  std::string names;
  for (std::size_t i = 0; i < all.size() && i < 8; ++i) names += (i ? ", " : "") + all[i];
  if (all.size() > 8) names += ", ...";
  throw IoError(std::string(name),
                "EXR: no depth (Z), RGB, Y or single channel among the channels " + names);
}

// Reads the chosen channels of `file`'s data window into `target` (origin at `window`'s min).
void read_channels(Imf::InputFile& file, const std::vector<std::string>& channels,
                   const ExrWindow& window, std::byte* target, std::string_view name) {
  const std::size_t pixel = channels.size() * sizeof(float);
  Imf::FrameBuffer frame;
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const Imf::Channel* channel = file.header().channels().findChannel(channels[c]);
    if (channel->xSampling != 1 || channel->ySampling != 1) {
      throw IoError(std::string(name), "EXR: channel " + channels[c] + " is subsampled");
    }
    const Imath::V2i origin(static_cast<int>(window.min_x), static_cast<int>(window.min_y));
    frame.insert(channels[c], Imf::Slice::Make(Imf::FLOAT, target + c * sizeof(float), origin,
                                               static_cast<std::int64_t>(window.width()),
                                               static_cast<std::int64_t>(window.height()), pixel,
                                               pixel * window.width()));
  }
  file.setFrameBuffer(frame);
  const Imath::Box2i data = file.header().dataWindow();
  file.readPixels(data.min.y, data.max.y);
}

bool inside(const ExrWindow& a, const ExrWindow& b) {
  return a.min_x >= b.min_x && a.min_y >= b.min_y && a.max_x <= b.max_x && a.max_y <= b.max_y;
}

Image decode(std::span<const std::byte> bytes, std::string_view name, std::uint64_t max_pixels) {
  const ExrLayout layout = scan_exr_headers(bytes, name, max_pixels);
  const std::string file_name(name);
  MemoryInput stream(bytes, file_name.c_str());
  Imf::InputFile file(stream, Imf::globalThreadCount());
  const std::vector<std::string> channels = chosen_channels(file.header().channels(), name);
  const ExrWindow& shown = layout.display_window;
  const ExrWindow& data = layout.data_window;
  Image image = make_checked_image(name, shown.width(), shown.height(), channels.size(),
                                   PixelType::Float32, max_pixels);
  if (inside(data, shown)) {  // the usual case, data window == display window, read in place
    read_channels(file, channels, shown, image.data.data(), name);
    return image;
  }
  // Overscan: read the data window, keep what lies in the display window.
  const std::size_t pixel = channels.size() * sizeof(float);
  std::vector<std::byte> window(data.width() * data.height() * pixel);
  read_channels(file, channels, data, window.data(), name);
  const std::int64_t x0 = std::max(data.min_x, shown.min_x), x1 = std::min(data.max_x, shown.max_x);
  for (std::int64_t y = std::max(data.min_y, shown.min_y); y <= std::min(data.max_y, shown.max_y);
       ++y) {
    if (x1 < x0) break;
    std::memcpy(
        image.data.data() + ((y - shown.min_y) * shown.width() + (x0 - shown.min_x)) * pixel,
        window.data() + ((y - data.min_y) * data.width() + (x0 - data.min_x)) * pixel,
        static_cast<std::size_t>(x1 - x0 + 1) * pixel);
  }
  return image;
}

}  // namespace

Image decode_exr(std::span<const std::byte> bytes, std::string_view name,
                 std::uint64_t max_pixels) {
  try {
    return decode(bytes, name, max_pixels);
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw IoError(std::string(name), "EXR: out of memory");
  } catch (const std::exception& e) {  // Iex::BaseExc and the standard library's
    throw IoError(std::string(name), std::string("EXR: ") + e.what());
  }
}

}  // namespace cloudforge::io::detail

namespace cloudforge {

using namespace io::detail;

std::vector<std::byte> encode_exr(const Image& image) {
  check_image_consistent(image);
  if (image.type != PixelType::Float32 || image.channels == 2) {
    throw InvalidArgument("image",
                          "EXR holds Float32 images of 1 (Z), 3 (RGB) or 4 (RGBA) "
                          "channels, got " +
                              std::to_string(image.channels) + " channels of " +
                              std::to_string(8 * pixel_type_size(image.type)) + "-bit " +
                              (image.type == PixelType::Float32 ? "float" : "integers"));
  }
  if (image.width > INT32_MAX || image.height > INT32_MAX) {
    throw InvalidArgument("image", "EXR sizes are 32-bit signed: " + std::to_string(image.width) +
                                       " x " + std::to_string(image.height) + " is too large");
  }
  static constexpr std::array<const char*, 4> kRgba = {"R", "G", "B", "A"};
  Imf::Header header(static_cast<int>(image.width), static_cast<int>(image.height));
  header.compression() = Imf::ZIP_COMPRESSION;
  Imf::FrameBuffer frame;
  const std::size_t pixel = image.channels * sizeof(float);
  for (std::uint32_t c = 0; c < image.channels; ++c) {
    const char* channel = image.channels == 1 ? "Z" : kRgba[c];
    header.channels().insert(channel, Imf::Channel(Imf::FLOAT));
    auto* base = const_cast<std::byte*>(image.data.data()) + c * sizeof(float);  // only read
    frame.insert(channel,
                 Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(base), pixel, image.row_bytes()));
  }
  std::vector<std::byte> out;
  try {
    MemoryOutput stream(out);
    Imf::OutputFile file(stream, header, Imf::globalThreadCount());
    file.setFrameBuffer(frame);
    file.writePixels(static_cast<int>(image.height));
  } catch (const std::exception& e) {  // the offset table is written when `file` closes
    throw Error(std::string("EXR: cannot encode (") + e.what() + ")");
  }
  return out;
}

}  // namespace cloudforge
