#pragma once
// The state of one quadric edge-collapse run (simplify_quadric): positions, quadrics, faces
// around each vertex, the queue. decimator_setup.cpp builds it, decimator_collapse.cpp runs it.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/mesh/simplify_quadric.hpp"
#include "mesh/collapse_queue.hpp"
#include "mesh/quadric.hpp"

namespace cloudforge::mesh::detail {

enum class Placement : std::uint8_t { First, Second, Computed };

// One possible collapse of edge (a, b) into a, valid while neither vertex has changed since.
struct Candidate {
  double cost = 0;
  std::uint32_t a = 0, b = 0;  // a < b; a is kept
  Eigen::Vector3d p;           // where a goes (normalised coordinates)
  Placement placement = Placement::First;
};

inline bool contains(const Triangle& t, std::uint32_t v) {
  return t[0] == v || t[1] == v || t[2] == v;
}

// Greedy quadric edge collapse over a working copy of the mesh (simplify_quadric).
class Decimator {
 public:
  Decimator(const TriangleMesh& mesh, const QuadricSimplifyOptions& options);
  void run(std::size_t target, QuadricSimplifyResult& result);
  TriangleMesh output() const;

 private:
  void build_quadrics();
  void find_edges();
  Candidate evaluate(std::uint32_t u, std::uint32_t v) const;
  void push(std::uint32_t u, std::uint32_t v) {
    if (pushes_ == 0xffffffffu) requeue();
    queue_.push(queued(u, v));
  }
  QueuedCollapse queued(std::uint32_t u, std::uint32_t v) {
    return {QueuedCollapse::make_key(evaluate(u, v).cost, pushes_++), std::min(u, v),
            std::max(u, v)};
  }
  void requeue();
  bool acceptable(const Candidate& c);
  bool keeps_faces_sound(const Candidate& c, std::uint32_t moved, std::uint32_t other) const;
  void collapse(const Candidate& c);
  std::uint32_t next_tag() { return tag_ += 3; }

  const QuadricSimplifyOptions& options_;
  TriangleMesh attributes_;  // output positions (float) and attributes, blended per collapse
  Eigen::Vector3d center_;
  double scale_ = 1;
  std::vector<Eigen::Vector3d> pos_;  // (vertex - center) / scale: tolerances are scale-free
  std::vector<Quadric> quadric_;
  std::vector<Triangle> faces_;
  std::vector<std::uint8_t> face_alive_;
  std::vector<std::vector<std::uint32_t>> vertex_faces_;  // may list dead faces until compacted
  std::vector<std::uint8_t> boundary_, locked_, dead_;
  std::vector<std::uint32_t> mark_;  // scratch flags per vertex, compared with tag_
  std::uint32_t tag_ = 0;
  CollapseQueue queue_;
  std::uint32_t pushes_ = 0;            // pushes so far (the keys' low half)
  std::vector<std::uint32_t> changed_;  // per vertex: pushes_ when it last changed
  std::size_t alive_faces_ = 0;
  double cos_max_change_ = 0;
};

}  // namespace cloudforge::mesh::detail
