// cloudforge's side of bench/compare_simplify.sh, and the scorer both sides share.
//   simplify_timer run IN RATIO OUT RUNS   simplify_quadric to RATIO of IN's faces, median time of
//                                          RUNS calls (reading excluded); writes OUT; prints
//                                          "SECONDS FACES"
//   simplify_timer score ORIGINAL SIMPLIFIED [SAMPLES]
//                                          two-sided distance: the used vertices of each mesh
//                                          plus SAMPLES (default 100000) area-uniform samples on
//                                          it, measured to the other mesh; prints "HAUSDORFF MEAN
//                                          MAX_THERE MEAN_THERE MAX_BACK MEAN_BACK" in the mesh's
//                                          units (there = simplified -> original)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cloudforge/io/io.hpp"
#include "cloudforge/mesh/simplify_quadric.hpp"
#include "cloudforge/stats/mesh_distance.hpp"
#include "cloudforge/synth/mesh_sampling.hpp"
#include "median_time.hpp"

namespace {

using cloudforge::TriangleMesh;

// Distances from `from` (vertices some face uses, plus surface samples) to `to`.
cloudforge::DistanceSummary one_way(const TriangleMesh& from, const TriangleMesh& to,
                                    std::size_t samples) {
  cloudforge::PointCloud points = cloudforge::sample_mesh_surface(from, samples, 3);
  std::vector<bool> used(from.vertices.size(), false);
  for (const auto& t : from.triangles) {
    for (auto v : t) used[v] = true;
  }
  for (std::size_t v = 0; v < used.size(); ++v) {
    if (used[v]) points.points.push_back(from.vertices[v]);
  }
  points.normals.clear();
  points.extra.clear();
  points.set_unorganized();
  const std::vector<double> d = cloudforge::point_to_mesh_distances(points, to);
  return cloudforge::summarize_distances(d);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "run" && argc == 6) {
    const TriangleMesh mesh = cloudforge::read_mesh(argv[2]);
    const double ratio = std::atof(argv[3]);
    cloudforge::QuadricSimplifyResult result;
    const double seconds = median_seconds(std::atoi(argv[5]), [&] {
      result = cloudforge::simplify_quadric(mesh, {.target_ratio = ratio});
    });
    cloudforge::write_mesh(argv[4], result.mesh);
    std::printf("%.6f %zu\n", seconds, result.mesh.triangles.size());
    return 0;
  }
  if (mode == "score" && (argc == 4 || argc == 5)) {
    const TriangleMesh original = cloudforge::read_mesh(argv[2]);
    const TriangleMesh simplified = cloudforge::read_mesh(argv[3]);
    const std::size_t samples = argc == 5 ? std::strtoull(argv[4], nullptr, 10) : 100000;
    const auto there = one_way(simplified, original, samples);
    const auto back = one_way(original, simplified, samples);
    std::printf("%.6e %.6e %.6e %.6e %.6e %.6e\n", std::max(there.max, back.max),
                (there.mean + back.mean) / 2, there.max, there.mean, back.max, back.mean);
    return 0;
  }
  std::fprintf(stderr,
               "usage: simplify_timer run IN RATIO OUT RUNS | simplify_timer score ORIGINAL "
               "SIMPLIFIED [SAMPLES]\n");
  return 2;
}
