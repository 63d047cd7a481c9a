#include "io/gltf/gltf_scene.hpp"

#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Geometry>

#include "io/gltf/gltf_model.hpp"

namespace cloudforge::io::detail {
namespace {

bool all_finite(const std::vector<double>& values) {
  for (double v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// matrix, or translation * rotation * scale, as the glTF specification composes them.
Eigen::Matrix4d local_transform(const tinygltf::Node& node, std::size_t index,
                                std::string_view file) {
  const std::string name = "node " + std::to_string(index);
  const bool bad_sizes = (!node.matrix.empty() && node.matrix.size() != 16) ||
                         (!node.translation.empty() && node.translation.size() != 3) ||
                         (!node.rotation.empty() && node.rotation.size() != 4) ||
                         (!node.scale.empty() && node.scale.size() != 3);
  if (bad_sizes)
    gltf_fail(file, name + ": matrix needs 16 values, translation 3, rotation 4, scale 3");
  if (!all_finite(node.matrix) || !all_finite(node.translation) || !all_finite(node.rotation) ||
      !all_finite(node.scale)) {
    gltf_fail(file, name + ": its transform has a non-finite value");
  }
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (!node.matrix.empty()) {
    for (int k = 0; k < 16; ++k) m(k % 4, k / 4) = node.matrix[static_cast<std::size_t>(k)];
    return m;
  }
  if (!node.rotation.empty()) {
    Eigen::Quaterniond q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    if (!(q.norm() > 0.0)) gltf_fail(file, name + ": its rotation is a zero quaternion");
    m.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
  }
  if (!node.scale.empty()) {
    for (int r = 0; r < 3; ++r) m.col(r).head<3>() *= node.scale[static_cast<std::size_t>(r)];
  }
  if (!node.translation.empty()) {
    m.col(3).head<3>() =
        Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]);
  }
  return m;
}

}  // namespace

std::vector<MeshInstance> scene_instances(const tinygltf::Model& model, std::string_view file) {
  std::vector<MeshInstance> out;
  const std::size_t nodes = model.nodes.size();
  if (model.scenes.empty()) {
    for (std::size_t m = 0; m < model.meshes.size(); ++m) out.push_back({static_cast<int>(m)});
    return out;
  }
  const int scene = model.defaultScene < 0 ? 0 : model.defaultScene;
  if (static_cast<std::size_t>(scene) >= model.scenes.size()) {
    gltf_fail(file, "scene " + std::to_string(scene) + " does not exist (the file has " +
                        std::to_string(model.scenes.size()) + ")");
  }
  std::vector<bool> seen(nodes, false);
  // Depth first with an explicit stack: a deep chain of nodes cannot overflow the call stack.
  std::vector<std::pair<int, Eigen::Matrix4d>> stack;
  const std::vector<int>& roots = model.scenes[static_cast<std::size_t>(scene)].nodes;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it)
    stack.emplace_back(*it, Eigen::Matrix4d::Identity());
  while (!stack.empty()) {
    auto [index, parent] = std::move(stack.back());
    stack.pop_back();
    if (index < 0 || static_cast<std::size_t>(index) >= nodes) {
      gltf_fail(file, "node " + std::to_string(index) + " does not exist (the file has " +
                          std::to_string(nodes) + ")");
    }
    const auto i = static_cast<std::size_t>(index);
    if (seen[i])
      gltf_fail(file,
                "node " + std::to_string(index) + " is reached twice (a cycle or a shared child)");
    seen[i] = true;
    const tinygltf::Node& node = model.nodes[i];
    const Eigen::Matrix4d world = parent * local_transform(node, i, file);
    if (node.mesh >= 0) {
      if (static_cast<std::size_t>(node.mesh) >= model.meshes.size()) {
        gltf_fail(file, "node " + std::to_string(index) + " names mesh " +
                            std::to_string(node.mesh) + ", which does not exist");
      }
      out.push_back({node.mesh, world});
    }
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
      stack.emplace_back(*it, world);
  }
  return out;
}

}  // namespace cloudforge::io::detail
