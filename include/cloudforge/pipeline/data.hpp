#pragma once
// What flows between pipeline stages: immutable, shared clouds and meshes.
#include <cstdint>
#include <memory>
#include <string>

#include "cloudforge/core/image.hpp"
#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"

namespace cloudforge::pipeline {

// Port types as a bit set, so a port can accept several (a writer takes a cloud or a mesh).
enum PortType : std::uint32_t {
  kPointCloud = 1u << 0,
  kMesh = 1u << 1,
};
using PortTypes = std::uint32_t;

// "point_cloud", "mesh", or "point_cloud|mesh".
std::string port_types_name(PortTypes types);

// One stage output. Exactly one of cloud and mesh is set.
struct Data {
  std::shared_ptr<const PointCloud> cloud;
  std::shared_ptr<const TriangleMesh> mesh;
  // A mesh's texture image (its triangle_uvs index it), written by the OBJ and glTF writers.
  // Stages that change the mesh drop it.
  std::shared_ptr<const Image> texture;

  static Data of(PointCloud c) {
    return {std::make_shared<const PointCloud>(std::move(c)), nullptr, nullptr};
  }
  static Data of(TriangleMesh m) {
    return {nullptr, std::make_shared<const TriangleMesh>(std::move(m)), nullptr};
  }
  static Data of(TriangleMesh m, Image texture) {
    return {nullptr, std::make_shared<const TriangleMesh>(std::move(m)),
            std::make_shared<const Image>(std::move(texture))};
  }
  PortType type() const { return mesh ? kMesh : kPointCloud; }
};

}  // namespace cloudforge::pipeline
