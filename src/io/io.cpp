#include "cloudforge/io/io.hpp"

#include <cmath>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/gltf/gltf.hpp"
#include "cloudforge/io/image/image_io.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "cloudforge/io/text/xyz.hpp"

namespace cloudforge {
namespace {

void note(const WriteOptions& options, const std::string& text) {
  if (options.notes) options.notes(text);
}

// What a cloud loses in a format that has no place for its layout or pose (PCD keeps both).
std::string upper_name(FileFormat format) {
  std::string name(format_name(format));
  for (char& c : name) c = static_cast<char>(c - 'a' + 'A');
  return name;
}

void note_layout(const std::string& path, FileFormat format, const PointCloud& cloud,
                 const WriteOptions& options) {
  const std::string name = upper_name(format);
  if (cloud.is_organized()) {
    note(options, path + ": " + name + " has no organized layout; the " +
                      std::to_string(cloud.width) + " x " + std::to_string(cloud.height) +
                      " grid is written as a list of points");
  }
  if (!cloud.sensor_pose.isApprox(Eigen::Isometry3f::Identity())) {
    note(options, path + ": " + name + " has no sensor pose (PCD VIEWPOINT); it is not written");
  }
}

// The cloud as an OBJ point mesh: OBJ has no intensity, extra fields or NaN vertices.
TriangleMesh obj_points(const std::string& path, const PointCloud& cloud,
                        const WriteOptions& options) {
  if (cloud.has_intensity()) note(options, path + ": OBJ cannot store intensity; not written");
  if (!cloud.extra.empty()) {
    std::string names;
    for (const auto& e : cloud.extra) names += (names.empty() ? "" : ", ") + e.name;
    note(options, path + ": OBJ cannot store the fields " + names + "; not written");
  }
  TriangleMesh mesh;
  std::size_t skipped = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.points[i].hasNaN()) {
      ++skipped;
      continue;
    }
    mesh.vertices.push_back(cloud.points[i]);
    if (cloud.has_normals()) mesh.vertex_normals.push_back(cloud.normals[i]);
    if (cloud.has_colors()) mesh.vertex_colors.push_back(cloud.colors[i]);
  }
  if (skipped > 0) {
    note(options, path + ": " + std::to_string(skipped) +
                      " points with NaN coordinates are not written (OBJ has no NaN)");
  }
  return mesh;
}

// The extension picks .gltf (JSON) or .glb (binary) unless an encoding is given.
GltfWriteOptions gltf_options(const WriteOptions& options) {
  return {.encoding = options.encoding,
          .progress = options.progress,
          .force = options.force,
          .notes = options.notes};
}

}  // namespace

PointCloud read_point_cloud(const std::string& path, FileDescription* description,
                            const ReadOptions& options) {
  switch (detect_format(path)) {
    case FileFormat::Pcd:
      return read_pcd(path, description, {.progress = options.progress});
    case FileFormat::Ply:
      return read_ply_cloud(path, description, options);
    case FileFormat::Obj:
      return read_obj(path, description, options).to_point_cloud();
    case FileFormat::Xyz:
      return read_xyz(path, description, options);
    case FileFormat::Gltf:
      return read_gltf_cloud(path, description, options);
  }
  throw IoError(path, "unsupported format");
}

TriangleMesh read_mesh(const std::string& path, FileDescription* description,
                       const ReadOptions& options) {
  switch (detect_format(path)) {
    case FileFormat::Ply:
      return read_ply_mesh(path, description, options);
    case FileFormat::Obj:
      return read_obj(path, description, options);
    case FileFormat::Gltf:
      return read_gltf(path, description, options).mesh;
    case FileFormat::Pcd:
    case FileFormat::Xyz:
      break;
  }
  throw IoError(path, "this format holds points only; a mesh needs .ply, .obj, .gltf or .glb");
}

bool holds_mesh(const std::string& path) {
  try {
    const FileFormat format = format_from_extension(path);
    return format == FileFormat::Obj || format == FileFormat::Gltf ||
           (format == FileFormat::Ply && ply_declares_faces(path));
  } catch (const Error&) {
    return false;  // not a format of ours: nothing to read as a mesh
  }
}

Encoding check_encoding(FileFormat format, std::optional<Encoding> encoding) {
  const std::string name = upper_name(format);
  switch (format) {
    case FileFormat::Pcd:
      if (encoding == Encoding::BinaryBigEndian) {
        throw InvalidArgument("encoding",
                              "binary_big_endian is not available for PCD "
                              "(ascii, binary or binary_compressed)");
      }
      return encoding.value_or(Encoding::Binary);
    case FileFormat::Ply:
      if (encoding == Encoding::Compressed) {
        throw InvalidArgument("encoding",
                              "binary_compressed is not available for PLY "
                              "(ascii, binary or binary_big_endian)");
      }
      return encoding.value_or(Encoding::Binary);
    case FileFormat::Gltf:
      if (encoding && *encoding != Encoding::Ascii && *encoding != Encoding::Binary) {
        throw InvalidArgument("encoding",
                              std::string(encoding_name(*encoding)) +
                                  " is not available for glTF (ascii: JSON, binary: GLB)");
      }
      return encoding.value_or(Encoding::Binary);
    case FileFormat::Obj:
    case FileFormat::Xyz:
      if (encoding && *encoding != Encoding::Ascii) {
        throw InvalidArgument("encoding", std::string(encoding_name(*encoding)) +
                                              " is not available for " + name +
                                              ", a text-only format");
      }
      return Encoding::Ascii;
  }
  return Encoding::Binary;
}

void write_point_cloud(const std::string& path, const PointCloud& cloud,
                       const WriteOptions& options) {
  cloud.validate();
  const FileFormat format = format_from_extension(path);
  const Encoding encoding = check_encoding(format, options.encoding);
  if (format != FileFormat::Pcd) note_layout(path, format, cloud, options);
  switch (format) {
    case FileFormat::Pcd:
      return write_pcd(
          path, cloud,
          {.encoding = encoding, .progress = options.progress, .force = options.force});
    case FileFormat::Ply:
      return write_ply(path, cloud,
                       {.encoding = encoding,
                        .progress = options.progress,
                        .force = options.force,
                        .notes = options.notes});
    case FileFormat::Xyz:
      return write_xyz(path, cloud, {.progress = options.progress, .force = options.force});
    case FileFormat::Obj:
      return write_obj(
          path, obj_points(path, cloud, options),
          {.progress = options.progress, .force = options.force, .origin = cloud.origin});
    case FileFormat::Gltf:
      return write_gltf(path, cloud, gltf_options(options));
  }
}

void write_mesh(const std::string& path, const TriangleMesh& mesh, const WriteOptions& options) {
  mesh.validate();
  const FileFormat format = format_from_extension(path);
  const Encoding encoding = check_encoding(format, options.encoding);
  const Image* texture = options.texture;
  if (texture != nullptr && format != FileFormat::Obj && format != FileFormat::Gltf) {
    note(options, path + ": " + upper_name(format) + " cannot hold a texture image; it is not " +
                      "written (write .obj or .glb to keep it)");
  }
  switch (format) {
    case FileFormat::Ply:
      return write_ply(path, mesh,
                       {.encoding = encoding,
                        .progress = options.progress,
                        .force = options.force,
                        .notes = options.notes});
    case FileFormat::Obj:
      return write_obj(path, mesh,
                       {.progress = options.progress,
                        .force = options.force,
                        .notes = options.notes,
                        .texture = texture});
    case FileFormat::Gltf: {
      GltfWriteOptions g = gltf_options(options);
      if (texture != nullptr) g.texture = GltfTexture{"image/png", encode_png(*texture)};
      return write_gltf(path, mesh, g);
    }
    case FileFormat::Pcd:
    case FileFormat::Xyz:
      if (!mesh.triangles.empty()) {
        note(options, path + ": " + upper_name(format) + " holds points only; " +
                          std::to_string(mesh.triangles.size()) + " triangles are not written");
      }
      return write_point_cloud(path, mesh.to_point_cloud(), options);
  }
}

}  // namespace cloudforge
