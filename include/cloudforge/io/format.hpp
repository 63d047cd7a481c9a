#pragma once
// File formats, encodings and the description of a file's layout that every reader can return.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "cloudforge/core/named_values.hpp"
#include "cloudforge/core/progress.hpp"
#include "cloudforge/core/scalar_type.hpp"

namespace cloudforge {

enum class FileFormat : std::uint8_t { Pcd, Ply, Obj, Xyz, Gltf };

// How the data section is stored. Not every format has every encoding: PCD has Ascii, Binary,
// Compressed; PLY has Ascii, Binary (little endian), BinaryBigEndian; OBJ and XYZ are Ascii;
// glTF has Ascii (.gltf, JSON) and Binary (.glb).
enum class Encoding : std::uint8_t { Ascii, Binary, BinaryBigEndian, Compressed };
inline constexpr NamedValue<Encoding> kEncodingNames[] = {
    {Encoding::Ascii, "ascii"},
    {Encoding::Binary, "binary"},
    {Encoding::BinaryBigEndian, "binary_big_endian"},
    {Encoding::Compressed, "binary_compressed"}};

std::string_view format_name(FileFormat format);    // "pcd", "ply", "obj", "xyz", "gltf"
std::string_view encoding_name(Encoding encoding);  // "ascii", "binary", ...

// One field (PCD) or property (PLY) as stored in the file.
struct FieldInfo {
  std::string name;
  ScalarType type = ScalarType::Float32;
  std::size_t count = 1;  // values per point (PCD COUNT; 1 for PLY scalars)
  bool is_list = false;   // PLY list property
};

// What a reader saw in a file's header, for `cloudforge info`.
struct FileDescription {
  FileFormat format = FileFormat::Pcd;
  Encoding encoding = Encoding::Ascii;
  std::string version;            // e.g. "0.7", "1.0"
  std::vector<FieldInfo> fields;  // per-point fields in file order
  std::size_t points = 0;         // point / vertex count
  std::size_t faces = 0;          // polygons in the file (before triangulation)
  std::uint32_t width = 0, height = 0;
  std::vector<std::string> comments;  // PLY comment / obj_info lines, PCD # lines
};

// The per-call knobs of every reader (read_point_cloud, read_mesh, each format's read_* and
// parse_*), as WriteOptions is for the writers; PCD's readers take PcdReadOptions.
struct ReadOptions {
  Progress progress;
};

// Receives one line for each attribute or layout a writer cannot store and leaves out (never
// silently); may be empty.
using WriteNotes = std::function<void(const std::string&)>;

// Throws IoError naming `path` unless it is an existing regular file: "no such file",
// "permission denied", "is a directory", "is a FIFO, not a regular file"... Every reader calls it
// first (without blocking on a FIFO); callers that check paths themselves should too.
void check_regular_file(const std::string& path);

// The format implied by a path's extension (case-insensitive: .pcd .ply .obj .xyz .xyzn .xyzrgb
// .txt .csv .pts .gltf .glb); throws IoError naming the file for an unknown extension.
FileFormat format_from_extension(const std::string& path);

// The format from the file's first bytes, or from the extension for formats without magic
// (OBJ, XYZ, glTF JSON); throws IoError when the bytes contradict the extension (a .glb must
// start with "glTF", a GLB or PLY file must not have another format's extension).
FileFormat detect_format(const std::string& path);

}  // namespace cloudforge
