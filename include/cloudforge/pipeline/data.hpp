#pragma once
// What flows between pipeline stages: immutable, shared clouds and meshes.
#include <cstdint>
#include <memory>
#include <string>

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

// One stage output. Exactly one member is set.
struct Data {
  std::shared_ptr<const PointCloud> cloud;
  std::shared_ptr<const TriangleMesh> mesh;

  static Data of(PointCloud c) {
    return {std::make_shared<const PointCloud>(std::move(c)), nullptr};
  }
  static Data of(TriangleMesh m) {
    return {nullptr, std::make_shared<const TriangleMesh>(std::move(m))};
  }
  PortType type() const { return mesh ? kMesh : kPointCloud; }
};

}  // namespace cloudforge::pipeline
