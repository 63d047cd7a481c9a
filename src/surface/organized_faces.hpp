#pragma once
// The per-quad part of organized_fast_mesh: which faces a quad of the pixel grid offers and
// whether the edge-length and shadow limits keep them.
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/core/triangle_mesh.hpp"
#include "cloudforge/surface/organized_mesh.hpp"

namespace cloudforge::surface::detail {

// One quad row's output.
struct FaceRow {
  std::vector<Triangle> faces;     // kept, in PCL's order, pixel indices
  std::vector<Triangle> shadowed;  // rejected (only when store_shadowed)
  std::size_t quads = 0, too_long = 0, at_grazing_angle = 0;
};

class FaceTests {
 public:
  FaceTests(const PointCloud& cloud, const OrganizedMeshOptions& options);
  // The faces of the quads whose top-left corner is on pixel row y.
  void triangulate_row(std::size_t y, FaceRow& out) const;

 private:
  static constexpr unsigned kTooLong = 1, kGrazing = 2;
  // kTooLong / kGrazing for the edge a -> b (the viewing ray through a, as PCL).
  template <bool kLength, bool kAngle>
  unsigned edge_flags(std::size_t a, std::size_t b) const;
  template <bool kLength, bool kAngle>
  void offer(std::size_t a, std::size_t b, std::size_t c, FaceRow& out) const;
  template <bool kLength, bool kAngle>
  void offer_quad(std::size_t i, std::size_t r, std::size_t d, std::size_t dr, FaceRow& out) const;
  template <bool kLength, bool kAngle>
  void row(std::size_t y, FaceRow& out) const;
  bool valid(std::size_t i) const { return !std::isnan(depth_[i]); }

  const Eigen::Vector3f* points_;
  std::vector<float> depth_;  // z in the sensor frame, NaN for invalid pixels
  std::vector<float> ray2_;   // with the shadow test: cos^2(angle) |sensor - point|^2
  std::size_t width_, step_, quad_columns_;
  OrganizedTriangulation triangulation_;
  Eigen::Vector3f origin_;  // the sensor's position in the cloud's frame
  bool length_limit_, angle_limit_, store_shadowed_;
  float a_, b_, c_;   // edge length limit a + b d + c d^2
  float cos_, cos2_;  // cosine of the shadow angle (rounded as PCL does) and its square
};

}  // namespace cloudforge::surface::detail
