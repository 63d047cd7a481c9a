#include "cloudforge/io/format.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <unistd.h>

#include "cloudforge/core/error.hpp"
#include "io/mapped_file.hpp"
#include "io/text_scan.hpp"

namespace cloudforge {

std::string_view format_name(FileFormat format) {
  switch (format) {
    case FileFormat::Pcd:
      return "pcd";
    case FileFormat::Ply:
      return "ply";
    case FileFormat::Obj:
      return "obj";
    case FileFormat::Xyz:
      return "xyz";
    case FileFormat::Gltf:
      return "gltf";
  }
  return "?";
}

std::string_view encoding_name(Encoding encoding) {
  const std::string_view name = name_of<Encoding>(kEncodingNames, encoding);
  return name.empty() ? "?" : name;
}

FileFormat format_from_extension(const std::string& path) {
  const std::string ext = io::detail::lowercase(std::filesystem::path(path).extension().string());
  if (ext == ".pcd") return FileFormat::Pcd;
  if (ext == ".ply") return FileFormat::Ply;
  if (ext == ".obj") return FileFormat::Obj;
  if (ext == ".gltf" || ext == ".glb") return FileFormat::Gltf;
  if (ext == ".xyz" || ext == ".xyzn" || ext == ".xyzrgb" || ext == ".txt" || ext == ".csv" ||
      ext == ".pts") {
    return FileFormat::Xyz;
  }
  throw IoError(
      path,
      "unknown file extension '" + ext +
          "' (expected .pcd, .ply, .obj, .gltf, .glb, .xyz, .xyzn, .xyzrgb, .txt, .csv or .pts)");
}

void check_regular_file(const std::string& path) {
  ::close(io::detail::open_regular_file(path));
}

FileFormat detect_format(const std::string& path) {
  const FileFormat by_extension = format_from_extension(path);
  const int fd = io::detail::open_regular_file(path);  // a FIFO or a folder fails here, unread
  char head[64] = {};
  ssize_t got = 0;
  do {
    got = ::pread(fd, head, sizeof(head) - 1, 0);
  } while (got < 0 && errno == EINTR);
  ::close(fd);
  const std::string_view text(head, got > 0 ? static_cast<std::size_t>(got) : 0);
  const bool looks_ply = text.starts_with("ply\n") || text.starts_with("ply\r\n");
  if (by_extension == FileFormat::Ply && !text.empty() && !looks_ply) {
    throw IoError(path, PositionKind::Line, 1, "not a PLY file: expected 'ply' as the first line");
  }
  if (by_extension != FileFormat::Ply && looks_ply) {
    throw IoError(
        path, PositionKind::Line, 1,
        "the file is PLY but its extension says " + std::string(format_name(by_extension)));
  }
  const bool looks_glb = text.starts_with("glTF");
  const bool glb =
      io::detail::lowercase(std::filesystem::path(path).extension().string()) == ".glb";
  if (glb && !text.empty() && !looks_glb) {
    throw IoError(path, PositionKind::Byte, 0, "not a GLB file: expected the magic 'glTF'");
  }
  if (by_extension != FileFormat::Gltf && looks_glb) {
    throw IoError(path, PositionKind::Byte, 0,
                  "the file is GLB (binary glTF) but its extension says " +
                      std::string(format_name(by_extension)));
  }
  return by_extension;
}

}  // namespace cloudforge
