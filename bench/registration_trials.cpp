// Registration trials for bench/compare_registration.sh, and our side of it.
//   registration_trials make DIR MESH.obj TRIALS   pairs of simulated scans of MESH, and guesses
//   registration_trials run DIR METHOD [--max-corr F] [--iterations N] [--rel-eps E]
//                      [--normal-k K] [--voxel F] [--ransac-iterations N]
// make: per trial two 320x240 scans (scan_mesh, noise 0.5 mm) from viewpoints 60-120 degrees apart
// around the mesh's up axis (y for the bunny), elevations -10..30 degrees, redrawn until 40-70% of
// the source lies within 2 mm of the target; the source moved by a random rotation and a
// translation up to half the diagonal; the guess is the truth followed by a rotation of the
// group's angle (10/20/30/45/60/90 degrees) about a random axis through the source's centroid.
// Writes DIR/trials.txt (`id source target group init[16] truth[16]`) and x y z PCDs with the
// sensor as VIEWPOINT. run: prints `id seconds m[16]` per trial; distances (--max-corr, --voxel)
// are fractions of the source's bounding-box diagonal, as for the peers.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/SVD>

#include "cloudforge/core/error.hpp"
#include "cloudforge/features/normals.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/io/obj/obj.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/registration/global.hpp"
#include "cloudforge/registration/register_pair.hpp"
#include "cloudforge/search/kdtree.hpp"
#include "cloudforge/search/triangle_bvh.hpp"
#include "cloudforge/synth/mesh_scanner.hpp"

namespace {

using namespace cloudforge;

constexpr double kAngles[] = {10, 20, 30, 45, 60, 90};

Eigen::AlignedBox3d box_of(const PointCloud& c) {
  Eigen::AlignedBox3d b;
  for (const auto& p : c.points) {
    if (is_finite(p)) b.extend(p.cast<double>());
  }
  return b;
}

PointCloud finite_only(const PointCloud& c) {
  PointCloud out;
  for (const auto& p : c.points) {
    if (is_finite(p)) out.points.push_back(p);
  }
  out.set_unorganized();
  out.sensor_pose = c.sensor_pose;
  return out;
}

double overlap(const PointCloud& a, const PointCloud& b, double within) {
  const KdTree tree(b.points);
  std::size_t near = 0;
  std::vector<Neighbor> hood;
  for (const auto& p : a.points) {
    tree.knn(p, 1, hood);
    if (!hood.empty() && hood[0].squared_distance <= within * within) ++near;
  }
  return static_cast<double>(near) / static_cast<double>(a.points.size());
}

Eigen::Isometry3d about(const Eigen::Vector3d& centre, const Eigen::Matrix3d& r) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = r;
  t.translation() = centre - r * centre;
  return t;
}

Eigen::Vector3d random_axis(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

void print_matrix(std::ostream& out, const Eigen::Matrix4d& m) {
  char buf[40];
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 4; ++k) {
      std::snprintf(buf, sizeof buf, " %.17g", m(i, k));
      out << buf;
    }
  }
}

int make(const std::string& dir, const std::string& mesh_path, int per_group) {
  const TriangleMesh mesh = read_obj(mesh_path);
  const TriangleBvh bvh(mesh);
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v.cast<double>());
  const double diagonal = box.diagonal().norm();
  std::ofstream list(dir + "/trials.txt");
  int id = 0;
  for (double angle : kAngles) {
    for (int k = 0; k < per_group; ++k, ++id) {
      std::mt19937_64 rng(1000 + static_cast<std::uint64_t>(id));
      std::uniform_real_distribution<double> u(0, 1);
      PointCloud a, b;
      for (int attempt = 0;; ++attempt) {
        const double azimuth = 360 * u(rng), apart = 60 + 60 * u(rng);
        RangeScanOptions scan{.noise_sigma = 0.0005, .seed = 2 * static_cast<std::uint64_t>(id)};
        scan.sensor_to_world =
            orbit_viewpoints(box, 1, 1.6, -10 + 40 * u(rng), azimuth, Eigen::Vector3d::UnitY())[0];
        a = finite_only(scan_mesh(mesh, bvh, scan));
        scan.seed += 1;
        scan.sensor_to_world = orbit_viewpoints(box, 1, 1.6, -10 + 40 * u(rng), azimuth + apart,
                                                Eigen::Vector3d::UnitY())[0];
        b = finite_only(scan_mesh(mesh, bvh, scan));
        const double o = overlap(a, b, 0.002);
        if ((o >= 0.4 && o <= 0.7) || attempt == 50) break;
      }
      // The source in a frame of its own: truth (source -> target) undoes the move.
      std::normal_distribution<double> g;
      Eigen::Isometry3d move = Eigen::Isometry3d::Identity();
      move.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().matrix();
      move.translation() = random_axis(rng) * (0.5 * diagonal * u(rng));
      transform_in_place(a, SimilarityTransform::from_rigid(move));
      const Eigen::Isometry3d truth = move.inverse();
      const Eigen::Vector3d centre = box_of(a).center();
      const Eigen::Isometry3d guess =
          truth * about(centre, Eigen::AngleAxisd(angle * M_PI / 180, random_axis(rng)).matrix());
      const std::string src = "s" + std::to_string(id) + ".pcd",
                        tgt = "t" + std::to_string(id) + ".pcd";
      write_pcd(dir + "/" + src, a, {.encoding = Encoding::Binary});
      write_pcd(dir + "/" + tgt, b, {.encoding = Encoding::Binary});
      list << id << ' ' << src << ' ' << tgt << " rot" << angle;
      print_matrix(list, guess.matrix());
      print_matrix(list, truth.matrix());
      list << '\n';
    }
  }
  return 0;
}

struct Params {
  double max_corr = 0.02, rel_eps = 1e-6, voxel = 0.02;
  std::size_t iterations = 100, normal_k = 20, ransac_iterations = 100000;
};

PointCloud with_normals(PointCloud c, std::size_t k) {
  add_normals(c, {.neighborhood = Neighborhood::knn(k)});
  return c;
}

SimilarityTransform from_row_major(std::istringstream& in) {
  Eigen::Matrix4d m;
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 4; ++k) in >> m(i, k);
  }
  // The nearest rotation: guesses typed with 3 decimals (the script's bun0 -> bun4 one) are
  // off by more than the 1e-4 estimate_icp accepts; the peers take them as they are.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.topLeftCorner<3, 3>(),
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  SimilarityTransform t;
  t.rotation = svd.matrixU() * svd.matrixV().transpose();
  t.translation = m.topRightCorner<3, 1>();
  return t;
}

SimilarityTransform register_one(const std::string& method, const PointCloud& s,
                                 const PointCloud& t, const SimilarityTransform& guess,
                                 const Params& p) {
  const double diagonal = box_of(s).diagonal().norm();
  IcpOptions icp{.initial = guess,
                 .max_correspondence_distance = p.max_corr * diagonal,
                 .max_iterations = p.iterations,
                 .min_step = p.rel_eps * diagonal,
                 .relative_rmse_change = p.rel_eps};  // the peers' test, same threshold
  if (method == "icp") return estimate_icp(s, t, icp).transform;
  if (method == "icp_plane") {
    icp.metric = IcpMetric::PointToPlane;
    return estimate_icp(s, with_normals(t, p.normal_k), icp).transform;
  }
  if (method == "gicp") {
    icp.metric = IcpMetric::Generalized;
    icp.covariance_neighbors = p.normal_k;
    return estimate_icp(s, t, icp).transform;
  }
  if (method == "symmetric") {
    icp.metric = IcpMetric::Symmetric;
    return estimate_icp(with_normals(s, p.normal_k), with_normals(t, p.normal_k), icp).transform;
  }
  PairRegistrationOptions pair;
  if (method == "icp_multiscale") {
    pair.initial = guess;  // the command's defaults from a guess
  } else if (method == "fgr") {
    pair.global_method = GlobalMethod::Fgr;
  } else if (method != "ransac") {
    throw InvalidArgument("method", "unknown: " + method);
  }
  return register_pair(s, t, pair).transform;
}

int run(const std::string& dir, const std::string& method, const Params& p) {
  std::ifstream list(dir + "/trials.txt");
  std::string line;
  while (std::getline(list, line)) {
    std::istringstream in(line);
    std::string id, src, tgt, group;
    in >> id >> src >> tgt >> group;
    const SimilarityTransform guess = from_row_major(in);
    const PointCloud s = read_point_cloud(dir + "/" + src), t = read_point_cloud(dir + "/" + tgt);
    const auto start = std::chrono::steady_clock::now();
    const SimilarityTransform r = register_one(method, s, t, guess, p);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::ostringstream out;
    out << id << ' ' << seconds;
    print_matrix(out, r.matrix());
    std::printf("%s\n", out.str().c_str());
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "make" && argc == 5) return make(argv[2], argv[3], std::atoi(argv[4]));
    if (mode == "run" && argc >= 4) {
      Params p;
      for (int i = 4; i + 1 < argc; i += 2) {
        const std::string flag = argv[i];
        const double v = std::atof(argv[i + 1]);
        if (flag == "--max-corr") p.max_corr = v;
        if (flag == "--iterations") p.iterations = static_cast<std::size_t>(v);
        if (flag == "--rel-eps") p.rel_eps = v;
        if (flag == "--normal-k") p.normal_k = static_cast<std::size_t>(v);
        if (flag == "--voxel") p.voxel = v;
        if (flag == "--ransac-iterations") p.ransac_iterations = static_cast<std::size_t>(v);
      }
      return run(argv[2], argv[3], p);
    }
    std::fprintf(stderr,
                 "usage: registration_trials make DIR MESH TRIALS | run DIR METHOD [...]\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "registration_trials: %s\n", e.what());
    return 1;
  }
}
