// Screened Poisson reconstruction: the samples are mapped into the unit cube and sorted by
// Morton code, the octree levels are built, each depth is solved coarse to fine, then the
// surface at the samples' mean chi is extracted on the finest lattice and given densities.
#include "cloudforge/surface/poisson.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/parallel.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "surface/cloud_checks.hpp"
#include "surface/poisson_extract.hpp"
#include "surface/poisson_octree.hpp"
#include "surface/poisson_solver.hpp"

namespace cloudforge {
namespace {

using surface::detail::Level;
using surface::detail::Samples;

// Surface cells of the finest depth per 4^depth in the model of estimate_poisson_memory.
constexpr double kSurfaceCellsPerArea = 6.0;

void validate(const PoissonOptions& o) {
  if (o.depth < 1 || o.depth > 16) throw InvalidArgument("depth", "must be in [1, 16]");
  if (o.full_depth < 1 || o.full_depth > o.depth) {
    throw InvalidArgument("full_depth", "must be in [1, depth]");
  }
  // Above 1e6 the screening term swamps the gradient term in float arithmetic (empty result).
  if (!(o.screening >= 0 && o.screening <= 1e6)) {
    throw InvalidArgument("screening", "must be in [0, 1e6]");
  }
  if (!(o.scale >= 1 && o.scale <= 4)) throw InvalidArgument("scale", "must be in [1, 4]");
  if (o.band < 1 || o.band > 4) throw InvalidArgument("band", "must be in [1, 4]");
  if (o.max_iterations < 1) throw InvalidArgument("max_iterations", "must be >= 1");
  if (!(o.tolerance > 0 && o.tolerance < 1))
    throw InvalidArgument("tolerance", "must be in (0, 1)");
  if (!(o.min_samples_to_refine >= 0 && o.min_samples_to_refine <= 64)) {
    throw InvalidArgument("min_samples_to_refine", "must be in [0, 64]");
  }
  if (!(o.trim >= 0 && o.trim < 1)) throw InvalidArgument("trim", "must be in [0, 1)");
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Frame {
  Eigen::Vector3d center;
  double size = 1;  // metres per unit-cube side
};

// The usable samples in the unit cube, sorted by finest cell.
Samples prepare_samples(const PointCloud& cloud, const PoissonOptions& o, Frame& frame,
                        std::size_t& skipped) {
  std::vector<std::uint32_t> keep;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    const Eigen::Vector3f& n = cloud.normals[i];
    // In double: a float normal of length 1e20 would overflow its squared norm.
    if (!p.allFinite() || !n.allFinite() || !(n.cast<double>().squaredNorm() > 0)) continue;
    keep.push_back(static_cast<std::uint32_t>(i));
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  skipped = cloud.points.size() - keep.size();
  if (keep.size() < 3) {
    throw InvalidArgument("cloud", "has " + std::to_string(keep.size()) +
                                       " finite points with non-zero normals; Poisson needs 3");
  }
  const double extent = (hi - lo).maxCoeff();
  if (!(extent > 0)) throw InvalidArgument("cloud", "has all its points at one place");
  frame.center = (lo + hi) / 2;
  frame.size = extent * o.scale;
  const double cells = std::ldexp(1.0, o.depth);
  const auto last = static_cast<std::uint32_t>(cells) - 1;
  Samples s;
  const std::size_t n = keep.size();
  std::vector<std::uint64_t> codes(n);
  std::vector<Eigen::Vector3f> unit(n);
  parallel_for(n, 8192, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Eigen::Vector3d u = (cloud.points[keep[i]].cast<double>() - frame.center) / frame.size +
                                Eigen::Vector3d::Constant(0.5);
      std::array<std::uint32_t, 3> c{};
      for (int a = 0; a < 3; ++a) {
        c[a] = std::min(last, static_cast<std::uint32_t>(std::max(0.0, u[a] * cells)));
      }
      codes[i] = morton_encode(c[0], c[1], c[2]);
      unit[i] = u.cast<float>();
    }
  });
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  surface::detail::radix_sort(codes, 3 * o.depth, &order);
  s.code = std::move(codes);
  s.position.resize(n);
  s.normal.resize(n);
  parallel_for(n, 8192, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      s.position[i] = unit[order[i]];
      s.normal[i] = cloud.normals[keep[order[i]]].cast<double>().normalized().cast<float>();
    }
  });
  return s;
}

// flipped_share on a subsample of at most 100000 usable points (a kd-tree of every point would
// cost more than the check is worth).
double sampled_flipped_share(const PointCloud& cloud) {
  const std::size_t step = std::max<std::size_t>(1, cloud.size() / 100000);
  PointCloud sample;
  for (std::size_t i = 0; i < cloud.size(); i += step) {
    if (!cloud.points[i].allFinite() || !cloud.normals[i].allFinite()) continue;
    sample.points.push_back(cloud.points[i]);
    sample.normals.push_back(cloud.normals[i]);
  }
  sample.set_unorganized();
  if (sample.size() < 8) return 0;
  return surface::detail::flipped_share(sample, KdTree(sample.points));
}

// Mean chi at the samples, each from the deepest level holding it.
double mean_at_samples(const std::vector<Level>& levels, const Samples& samples) {
  const double sum = parallel_reduce(
      samples.position.size(), 4096, 0.0,
      [&](std::size_t lo, std::size_t hi) {
        double acc = 0;
        for (std::size_t i = lo; i < hi; ++i) {
          acc += surface::detail::evaluate_point(levels, samples.position[i]);
        }
        return acc;
      },
      [](double a, double b) { return a + b; });
  return sum / static_cast<double>(samples.position.size());
}

// Drops faces with a vertex below `threshold` density, then unused vertices.
std::size_t trim_and_compact(TriangleMesh& mesh, std::vector<float>& density, float threshold) {
  const std::size_t before = mesh.triangles.size();
  std::erase_if(mesh.triangles, [&](const Triangle& f) {
    return density[f[0]] < threshold || density[f[1]] < threshold || density[f[2]] < threshold;
  });
  const std::vector<std::uint32_t> index = drop_unused_vertices(mesh);
  for (std::size_t i = 0; i < index.size(); ++i) {
    if (index[i] != std::numeric_limits<std::uint32_t>::max()) density[index[i]] = density[i];
  }
  density.resize(mesh.vertices.size());
  return before - mesh.triangles.size();
}

}  // namespace

std::uint64_t estimate_poisson_memory(std::size_t cloud_size, const PoissonOptions& o) {
  validate(o);
  const double n = static_cast<double>(cloud_size);
  // The surface crosses about kSurfaceCellsPerArea 4^depth finest cells (the bunny: 4.5); the
  // finest depth keeps a band about (2 band + 1) / 2 times that (measured 2.6 for band 2) or,
  // for sparse samples, (2 band + 1)^3 cells per sample.
  const double surface = kSurfaceCellsPerArea * std::ldexp(1.0, 2 * o.depth);
  const double thick = 2.0 * o.band + 1;
  const double band = std::min(n * thick * thick * thick, surface * thick / 2);
  const double full = std::ldexp(1.0, 3 * o.full_depth);
  // Bytes (peak RSS measured on the bunny, 100k to 5M points, with a margin): per point
  // (samples, sort buffers), per kept finest cell (cells, corners, tables, solver vectors and
  // the coarser depths), per surface cell (followed cubes, vertices, faces, the output mesh).
  const double bytes = 80 * n + 350 * band + 300 * full + 200 * surface;
  return bytes >= 1.8e19 ? ~0ULL : static_cast<std::uint64_t>(bytes) + (16ULL << 20);
}

PoissonResult poisson_reconstruction(const PointCloud& cloud, const PoissonOptions& o,
                                     const Progress& progress) {
  validate(o);
  if (!cloud.has_normals()) {
    throw InvalidArgument("cloud",
                          "needs normals: run features.normals (cloudforge normals) first");
  }
  const std::uint64_t need = estimate_poisson_memory(cloud.points.size(), o);
  if (need > o.max_memory_bytes) {
    throw InvalidArgument("max_memory_bytes",
                          "depth " + std::to_string(o.depth) + " on " +
                              std::to_string(cloud.points.size()) + " points needs an estimated " +
                              std::to_string(need) + " bytes (" +
                              std::to_string(static_cast<double>(need) / double(1ULL << 30)) +
                              " GiB), above the limit of " + std::to_string(o.max_memory_bytes) +
                              " bytes: lower depth or raise max_memory_bytes (the stage's "
                              "max_memory_gib)");
  }
  PoissonResult out;
  out.flipped_normals = sampled_flipped_share(cloud);
  auto clock = std::chrono::steady_clock::now();
  Frame frame;
  const Samples samples = prepare_samples(cloud, o, frame, out.skipped);
  out.samples = samples.code.size();
  const int first = std::min(o.full_depth, o.depth);
  std::vector<Level> levels =
      surface::detail::build_levels(samples, first, o.depth, o.band, o.min_samples_to_refine);
  out.nodes_per_depth.assign(std::size_t(o.depth) + 1, 0);
  for (const Level& l : levels) out.nodes_per_depth[std::size_t(l.depth)] = l.cells.size();
  out.seconds.octree = seconds_since(clock);
  progress.update(0.2, "octree");
  progress.check_cancelled();

  clock = std::chrono::steady_clock::now();
  // Area per sample: sample cells two depths up (well filled), 1.5 cells per unit of area.
  const Level& area_level =
      levels[std::min(levels.size() - 1, std::size_t(std::max(first, o.depth - 2) - first))];
  const double h = std::ldexp(1.0, -area_level.depth);
  surface::detail::SolveSettings settings{o.screening,
                                          static_cast<double>(area_level.sample_cells.size()) * h *
                                              h / 1.5 / static_cast<double>(out.samples),
                                          o.max_iterations, o.tolerance};
  out.residuals.assign(std::size_t(o.depth) + 1, 0);
  out.iterations.assign(std::size_t(o.depth) + 1, 0);
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const auto r =
        surface::detail::solve_level(levels[i], i ? &levels[i - 1] : nullptr, samples, settings);
    out.residuals[std::size_t(levels[i].depth)] = r.residual;
    out.iterations[std::size_t(levels[i].depth)] = r.iterations;
    progress.update(0.2 + 0.6 * double(i + 1) / double(levels.size()), "solve");
    progress.check_cancelled();
  }
  out.seconds.solve = seconds_since(clock);

  clock = std::chrono::steady_clock::now();
  out.iso_value = mean_at_samples(levels, samples);
  std::vector<std::uint64_t> sample_cells;
  const int finest = levels.back().depth;
  for (std::uint64_t code : samples.code) {
    const std::uint64_t c = code >> (3 * (o.depth - finest));
    if (sample_cells.empty() || sample_cells.back() != c) sample_cells.push_back(c);
  }
  surface::detail::IsoSurface iso =
      surface::detail::extract_iso_surface(levels, sample_cells, static_cast<float>(out.iso_value));
  // Density: the samples' trilinear kernel two depths up, per square metre of that depth's cell.
  const std::vector<float> counts = surface::detail::splat_counts(area_level, samples);
  const double cell_metres = frame.size * h;
  std::vector<float> density(iso.vertices.size());
  TriangleMesh& mesh = out.mesh;
  mesh.vertices.resize(iso.vertices.size());
  parallel_for(iso.vertices.size(), 8192, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      density[i] =
          static_cast<float>(surface::detail::interpolate(area_level, counts, iso.vertices[i]) /
                             (cell_metres * cell_metres));
      mesh.vertices[i] =
          ((iso.vertices[i].cast<double>() - Eigen::Vector3d::Constant(0.5)) * frame.size +
           frame.center)
              .cast<float>();
    }
  });
  mesh.triangles = std::move(iso.triangles);
  float threshold = -1;
  if (o.trim > 0 && !density.empty()) {
    std::vector<float> sorted = density;
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sorted.size() / 2),
                     sorted.end());
    threshold = static_cast<float>(o.trim) * sorted[sorted.size() / 2];
  }
  out.trimmed_faces = trim_and_compact(mesh, density, threshold);
  auto& field = mesh.vertex_extra.add("density", ScalarType::Float32, 1, mesh.vertices.size());
  std::copy(density.begin(), density.end(), field.as<float>().begin());
  mesh.vertex_normals = estimate_vertex_normals(mesh);
  out.seconds.extract = seconds_since(clock);
  progress.update(1.0, "surface");
  return out;
}

}  // namespace cloudforge
