#pragma once
// EXR files written with OpenEXR's own API, for the layouts our encoder never writes (HALF and
// UINT channels, tiles, mipmaps, every compression, offset windows, several channels).
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfTiledOutputFile.h>
#include <half.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace cloudforge::test {

struct ExrChannelSpec {
  std::string name;
  Imf::PixelType type = Imf::FLOAT;
  std::vector<float> values;  // data window pixels, row by row (stored converted to `type`)
};

struct ExrSpec {
  int width = 8, height = 6;         // the data window's size
  int data_x = 0, data_y = 0;        // the data window's min corner
  int display_w = 0, display_h = 0;  // 0: the data window's size, display window at 0, 0
  Imf::Compression compression = Imf::ZIP_COMPRESSION;
  int tile_w = 0, tile_h = 0;  // 0: scanlines
  Imf::LevelMode levels = Imf::ONE_LEVEL;
  std::vector<ExrChannelSpec> channels;
};

// Writes `spec` to `path` with Imf::OutputFile or Imf::TiledOutputFile (every mipmap level gets
// the full-resolution level's top-left pixels: only level 0 is read back).
inline void write_exr(const std::string& path, const ExrSpec& spec) {
  const Imath::Box2i data({spec.data_x, spec.data_y},
                          {spec.data_x + spec.width - 1, spec.data_y + spec.height - 1});
  const Imath::Box2i display = spec.display_w == 0
                                   ? Imath::Box2i({0, 0}, {spec.width - 1, spec.height - 1})
                                   : Imath::Box2i({0, 0}, {spec.display_w - 1, spec.display_h - 1});
  Imf::Header header(display, data);
  header.compression() = spec.compression;
  // Every channel's samples as its own type: 4 bytes for UINT and FLOAT, 2 for HALF.
  std::vector<std::vector<char>> buffers;
  for (const ExrChannelSpec& c : spec.channels) {
    header.channels().insert(c.name, Imf::Channel(c.type));
    std::vector<char> buffer(c.values.size() * 4);
    for (std::size_t i = 0; i < c.values.size(); ++i) {
      if (c.type == Imf::HALF) {
        const half h(c.values[i]);
        std::memcpy(buffer.data() + i * 2, &h, 2);
      } else if (c.type == Imf::UINT) {
        const auto u = static_cast<std::uint32_t>(c.values[i]);
        std::memcpy(buffer.data() + i * 4, &u, 4);
      } else {
        std::memcpy(buffer.data() + i * 4, &c.values[i], 4);
      }
    }
    buffers.push_back(std::move(buffer));
  }
  Imf::FrameBuffer frame;
  for (std::size_t k = 0; k < spec.channels.size(); ++k) {
    const std::size_t size = spec.channels[k].type == Imf::HALF ? 2 : 4;
    frame.insert(spec.channels[k].name,
                 Imf::Slice::Make(spec.channels[k].type, buffers[k].data(), data, size));
  }
  if (spec.tile_w == 0) {
    Imf::OutputFile file(path.c_str(), header);
    file.setFrameBuffer(frame);
    file.writePixels(spec.height);
    return;
  }
  header.setTileDescription(Imf::TileDescription(static_cast<unsigned>(spec.tile_w),
                                                 static_cast<unsigned>(spec.tile_h), spec.levels));
  Imf::TiledOutputFile file(path.c_str(), header);
  file.setFrameBuffer(frame);
  for (int ly = 0; ly < file.numYLevels(); ++ly) {
    for (int lx = 0; lx < file.numXLevels(); ++lx) {
      if (spec.levels != Imf::RIPMAP_LEVELS && lx != ly) continue;  // mipmaps: the diagonal
      file.writeTiles(0, file.numXTiles(lx) - 1, 0, file.numYTiles(ly) - 1, lx, ly);
    }
  }
}

}  // namespace cloudforge::test
