#include "cloudforge/mesh/simplify_quadric.hpp"

#include <algorithm>
#include <cmath>

#include "cloudforge/core/error.hpp"
#include "mesh/decimator.hpp"
#include "mesh/mesh_common.hpp"

namespace cloudforge {
namespace {

void check_options(const QuadricSimplifyOptions& o) {
  if (!(o.target_ratio > 0 && o.target_ratio <= 1)) {
    throw InvalidArgument("target_ratio", "must be in (0, 1]");
  }
  if (!(o.boundary_weight >= 0 && std::isfinite(o.boundary_weight))) {
    throw InvalidArgument("boundary_weight", "must be finite and >= 0");
  }
  if (!(o.max_normal_change_deg > 0 && o.max_normal_change_deg <= 180)) {
    throw InvalidArgument("max_normal_change_deg", "must be in (0, 180]");
  }
  if (!(o.min_triangle_quality >= 0 && o.min_triangle_quality < 1)) {
    throw InvalidArgument("min_triangle_quality", "must be in [0, 1)");
  }
}

}  // namespace

QuadricSimplifyResult simplify_quadric(const TriangleMesh& mesh,
                                       const QuadricSimplifyOptions& options) {
  check_options(options);
  mesh::detail::check_mesh(mesh, "mesh", true);
  const bool any_face =
      std::any_of(mesh.triangles.begin(), mesh.triangles.end(),
                  [](const Triangle& t) { return t[0] != t[1] && t[1] != t[2] && t[0] != t[2]; });
  if (!any_face) {
    throw InvalidArgument("mesh",
                          "has no face with three different corners: nothing to simplify "
                          "(mesh.clean removes degenerate faces)");
  }
  const std::size_t faces = mesh.triangles.size();
  const std::size_t target =
      options.target_faces > 0
          ? options.target_faces
          : std::max<std::size_t>(
                1, static_cast<std::size_t>(std::llround(options.target_ratio * double(faces))));
  QuadricSimplifyResult result;
  mesh::detail::Decimator decimator(mesh, options);
  decimator.run(target, result);
  result.mesh = decimator.output();
  return result;
}

}  // namespace cloudforge
