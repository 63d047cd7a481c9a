#include "cloudforge/core/concatenate.hpp"

#include <cstring>

namespace cloudforge {
namespace {

template <typename T, typename Member>
void append_if_all(std::span<const PointCloud* const> clouds, Member member, std::vector<T>& out) {
  for (const PointCloud* c : clouds) {
    if ((c->*member).empty() && !c->empty()) return;
  }
  for (const PointCloud* c : clouds) {
    const auto& v = c->*member;
    out.insert(out.end(), v.begin(), v.end());
  }
}

bool all_have(std::span<const PointCloud* const> clouds, const std::string& name, const Attribute& a) {
  for (const PointCloud* c : clouds) {
    const Attribute* other = c->extra.find(name);
    if (other == nullptr || other->type != a.type || other->count != a.count) return false;
  }
  return true;
}

// Re-expresses, in double, the points of every cloud whose origin differs from the first's.
void rebase_points(std::span<const PointCloud* const> clouds,
                   std::vector<Eigen::Vector3f>& points) {
  std::size_t at = 0;
  for (const PointCloud* c : clouds) {
    const Eigen::Vector3d offset = c->origin - clouds.front()->origin;
    if (offset != Eigen::Vector3d::Zero()) {
      for (std::size_t i = 0; i < c->size(); ++i) {
        points[at + i] = (offset + c->points[i].cast<double>()).cast<float>();
      }
    }
    at += c->size();
  }
}

}  // namespace

PointCloud concatenate(std::span<const PointCloud* const> clouds) {
  PointCloud out;
  if (clouds.empty()) return out;
  append_if_all(clouds, &PointCloud::points, out.points);
  rebase_points(clouds, out.points);
  out.origin = clouds.front()->origin;
  append_if_all(clouds, &PointCloud::normals, out.normals);
  append_if_all(clouds, &PointCloud::colors, out.colors);
  append_if_all(clouds, &PointCloud::intensity, out.intensity);
  if (out.normals.size() != out.points.size()) out.normals.clear();
  if (out.colors.size() != out.points.size()) out.colors.clear();
  if (out.intensity.size() != out.points.size()) out.intensity.clear();
  for (const auto& entry : clouds.front()->extra) {
    if (!all_have(clouds, entry.name, entry.attribute)) continue;
    Attribute& a = out.extra.add(entry.name, entry.attribute.type, entry.attribute.count, 0);
    for (const PointCloud* c : clouds) {
      const auto& bytes = c->extra.find(entry.name)->bytes;
      a.bytes.insert(a.bytes.end(), bytes.begin(), bytes.end());
    }
  }
  out.sensor_pose = clouds.front()->sensor_pose;
  out.set_unorganized();
  return out;
}

}  // namespace cloudforge
