#pragma once
// The bounds of an OpenEXR file read from its headers by our own scan, before OpenEXR sees the
// bytes: OpenEXR 3.1 sizes attribute buffers, offset tables and chunk buffers from header fields
// without comparing them to the file, so a few hostile bytes could make it allocate gigabytes
// (internal to io/image/).
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace cloudforge::io::detail {

struct ExrWindow {
  std::int64_t min_x = 0, min_y = 0, max_x = -1, max_y = -1;  // inclusive, as in the file
  std::uint64_t width() const { return static_cast<std::uint64_t>(max_x - min_x + 1); }
  std::uint64_t height() const { return static_cast<std::uint64_t>(max_y - min_y + 1); }
};

struct ExrLayout {  // of the first part, the one read
  ExrWindow data_window;
  ExrWindow display_window;
};

// Scans every header of `bytes` (magic and version already matched) and throws IoError naming
// `name` for a deep file, a malformed or truncated header, an attribute larger than the file, an
// empty or inverted window, a data or display window above max_pixels, more chunks than the file
// has room to index, tiles far larger than the image, or chunk buffers (pixels x bytes per pixel
// over every channel) above 16 bytes per max_pixels.
ExrLayout scan_exr_headers(std::span<const std::byte> bytes, std::string_view name,
                           std::uint64_t max_pixels);

}  // namespace cloudforge::io::detail
