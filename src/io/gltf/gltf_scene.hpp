#pragma once
// The node tree of a glTF scene as a flat list of mesh instances with world transforms
// (internal to io/gltf).
#include <string_view>
#include <vector>

#include <tiny_gltf.h>
#include <Eigen/Core>

namespace cloudforge::io::detail {

struct MeshInstance {
  int mesh = -1;
  Eigen::Matrix4d world = Eigen::Matrix4d::Identity();
};

// The meshes of the default scene (scene 0 when none is named; every mesh once when the file
// has no scene), depth first. Throws IoError for a node index out of range, a node reached
// twice (a cycle or a shared child), or a malformed or non-finite transform.
std::vector<MeshInstance> scene_instances(const tinygltf::Model& model, std::string_view file);

// The attribute names our writer uses beside the standard ones.
inline constexpr const char* kSplitVertexAttribute = "_CLOUDFORGE_VERTEX";
inline constexpr const char* kFieldOrderKey = "cloudforge_field_order";

}  // namespace cloudforge::io::detail
