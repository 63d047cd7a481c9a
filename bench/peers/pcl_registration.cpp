// PCL 1.13's side of bench/compare_registration.sh:
//   pcl_registration DIR METHOD [--max-corr F] [--iterations N] [--rel-eps E] [--normal-k K]
//                    [--voxel F] [--ransac-iterations N] [--ransac-k K]
// runs METHOD on every trial of DIR/trials.txt and prints `id seconds m[16]` (source -> target,
// row-major). Distances are fractions of each trial's source bbox diagonal D. Methods:
//   icp        IterativeClosestPoint (point-to-point SVD) from the trial's initial guess
//   icp_plane  IterativeClosestPointWithNormals (TransformationEstimationPointToPlaneLLS), target
//              normals by NormalEstimationOMP, kNN normal-k
//   gicp       GeneralizedIterativeClosestPoint, covariances from normal-k neighbours; it stops on
//              its own step test (translation step < 1e-4 D, rotation step < 1e-4 rad; BFGS
//              gradient tolerances 1e-8, as PCL's absolute 1e-2 stops it at once at bunny scale)
//   ransac     guess ignored: VoxelGrid voxel, normals radius 2 voxel, FPFHEstimationOMP radius
//              5 voxel, SampleConsensusPrerejective (3 samples, ransac-k nearest features, edge
//              similarity 0.9, inlier distance 1.5 voxel, inlier fraction 0.25), then icp_plane
// ICP stops after `iterations` or when the mean squared error changes by less than rel-eps
// relative (setEuclideanFitnessEpsilon). Seconds cover normals, features, trees and registration,
// not reading. Normals are flipped to agree with the file's normals where it has them, else
// toward the origin (PCL's default viewpoint).
#include <pcl/common/common.h>
#include <pcl/features/fpfh_omp.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/sample_consensus_prerejective.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

using Cloud = pcl::PointCloud<pcl::PointNormal>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;

struct Params {
  double max_corr = 0.02;  // fine ICP correspondence distance, x D
  int iterations = 100;    // fine ICP iteration cap
  double rel_eps = 1e-6;   // relative change of the MSE that ends ICP
  int normal_k = 20;       // neighbours for normals and GICP covariances
  double voxel = 0.02;     // global registration's voxel, x D
  int ransac_iterations = 100000;
  int ransac_k = 1;  // nearest features a RANSAC sample draws from
};

const unsigned threads = std::thread::hardware_concurrency();

// x y z, and the file's normals (zero where it has none) to orient estimated ones by.
Cloud::Ptr load(const std::string& path) {
  pcl::PCLPointCloud2 blob;
  if (pcl::io::loadPCDFile(path, blob) != 0) std::exit(1);
  Cloud::Ptr raw(new Cloud), cloud(new Cloud);
  pcl::fromPCLPointCloud2(blob, *raw);
  const bool has_normals = pcl::getFieldIndex(blob, "normal_x") >= 0;
  for (auto p : *raw) {
    if (!pcl::isFinite(p)) continue;
    if (!has_normals) p.normal_x = p.normal_y = p.normal_z = 0.0f;
    cloud->push_back(p);
  }
  return cloud;
}

double diagonal(const Cloud& c) {
  Eigen::Vector4f lo, hi;
  pcl::getMinMax3D(c, lo, hi);
  return (hi - lo).head<3>().norm();
}

// Replaces the normals of `cloud` by estimated ones (kNN k, or radius r when k == 0), each
// flipped to agree with the normal it replaces when that was non-zero.
void estimate_normals(Cloud& cloud, int k, double r) {
  pcl::NormalEstimationOMP<pcl::PointNormal, pcl::Normal> ne(threads);
  Cloud::Ptr in(new Cloud(cloud));
  ne.setInputCloud(in);
  ne.setSearchMethod(
      pcl::search::KdTree<pcl::PointNormal>::Ptr(new pcl::search::KdTree<pcl::PointNormal>));
  if (k > 0)
    ne.setKSearch(k);
  else
    ne.setRadiusSearch(r);
  pcl::PointCloud<pcl::Normal> n;
  ne.compute(n);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    Eigen::Vector3f e = n[i].getNormalVector3fMap();
    if (e.dot(cloud[i].getNormalVector3fMap()) < 0) e = -e;
    cloud[i].getNormalVector3fMap() = e;
    cloud[i].curvature = n[i].curvature;
  }
}

template <typename Icp>
void set_criteria(Icp& icp, const Params& p, double d) {
  icp.setMaxCorrespondenceDistance(p.max_corr * d);
  icp.setMaximumIterations(p.iterations);
  icp.setEuclideanFitnessEpsilon(p.rel_eps);
  icp.setTransformationEpsilon(1e-20);  // leave stopping to the MSE test and the cap
}

Eigen::Matrix4f icp_plane(const Cloud::Ptr& src, Cloud::Ptr tgt, const Eigen::Matrix4f& guess,
                          const Params& p, double d) {
  estimate_normals(*tgt, p.normal_k, 0);
  pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
  set_criteria(icp, p, d);
  icp.setInputSource(src);
  icp.setInputTarget(tgt);
  Cloud out;
  icp.align(out, guess);
  return icp.getFinalTransformation();
}

Eigen::Matrix4f ransac(const Cloud::Ptr& src, Cloud::Ptr tgt, const Params& p, double d) {
  const float v = static_cast<float>(p.voxel * d);
  Cloud::Ptr down[2] = {Cloud::Ptr(new Cloud), Cloud::Ptr(new Cloud)};
  Features::Ptr feat[2] = {Features::Ptr(new Features), Features::Ptr(new Features)};
  const Cloud::Ptr full[2] = {src, tgt};
  for (int i = 0; i < 2; ++i) {
    pcl::VoxelGrid<pcl::PointNormal> grid;  // averages the file normals too: the orientation prior
    grid.setLeafSize(v, v, v);
    grid.setInputCloud(full[i]);
    grid.filter(*down[i]);
    estimate_normals(*down[i], 0, 2 * v);
    pcl::FPFHEstimationOMP<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> fpfh(threads);
    fpfh.setInputCloud(down[i]);
    fpfh.setInputNormals(down[i]);
    fpfh.setSearchMethod(
        pcl::search::KdTree<pcl::PointNormal>::Ptr(new pcl::search::KdTree<pcl::PointNormal>));
    fpfh.setRadiusSearch(5 * v);
    fpfh.compute(*feat[i]);
  }
  pcl::SampleConsensusPrerejective<pcl::PointNormal, pcl::PointNormal, pcl::FPFHSignature33> sac;
  sac.setInputSource(down[0]);
  sac.setSourceFeatures(feat[0]);
  sac.setInputTarget(down[1]);
  sac.setTargetFeatures(feat[1]);
  sac.setMaximumIterations(p.ransac_iterations);
  sac.setNumberOfSamples(3);
  sac.setCorrespondenceRandomness(p.ransac_k);
  sac.setSimilarityThreshold(0.9f);
  sac.setMaxCorrespondenceDistance(1.5 * v);
  sac.setInlierFraction(0.25f);
  Cloud out;
  sac.align(out);
  return icp_plane(src, tgt, sac.getFinalTransformation(), p, d);
}

Eigen::Matrix4f run(const std::string& method, const Cloud::Ptr& src, const Cloud::Ptr& tgt,
                    const Eigen::Matrix4f& guess, const Params& p) {
  const double d = diagonal(*src);
  if (method == "icp_plane") return icp_plane(src, tgt, guess, p, d);
  if (method == "ransac") return ransac(src, tgt, p, d);
  Cloud out;
  if (method == "icp") {
    pcl::IterativeClosestPoint<pcl::PointNormal, pcl::PointNormal> icp;
    set_criteria(icp, p, d);
    icp.setInputSource(src);
    icp.setInputTarget(tgt);
    icp.align(out, guess);
    return icp.getFinalTransformation();
  }
  if (method == "gicp") {
    pcl::GeneralizedIterativeClosestPoint<pcl::PointNormal, pcl::PointNormal> gicp;
    gicp.setMaxCorrespondenceDistance(p.max_corr * d);
    gicp.setMaximumIterations(p.iterations);
    gicp.setCorrespondenceRandomness(p.normal_k);
    gicp.setTransformationEpsilon(1e-4 * d);
    gicp.setRotationEpsilon(1e-4);
    // Its BFGS stops on gradient tolerances in absolute units (1e-2 by default): on a 0.25 m
    // bunny that ends the optimisation at the first step, so make them tight for any scale.
    gicp.setTranslationGradientTolerance(1e-8);
    gicp.setRotationGradientTolerance(1e-8);
    gicp.setInputSource(src);
    gicp.setInputTarget(tgt);
    gicp.align(out, guess);
    return gicp.getFinalTransformation();
  }
  std::fprintf(stderr, "pcl_registration: unknown method %s\n", method.c_str());
  std::exit(2);
}

int main(int argc, char** argv) {
  if (argc < 3 || (argc - 3) % 2 != 0) {
    std::fprintf(stderr, "usage: pcl_registration DIR METHOD [--option value]...\n");
    return 2;
  }
  const std::string dir = argv[1], method = argv[2];
  Params p;
  std::map<std::string, double*> reals = {
      {"--max-corr", &p.max_corr}, {"--rel-eps", &p.rel_eps}, {"--voxel", &p.voxel}};
  std::map<std::string, int*> ints = {{"--iterations", &p.iterations},
                                      {"--normal-k", &p.normal_k},
                                      {"--ransac-iterations", &p.ransac_iterations},
                                      {"--ransac-k", &p.ransac_k}};
  for (int i = 3; i < argc; i += 2) {
    if (reals.count(argv[i]))
      *reals[argv[i]] = std::atof(argv[i + 1]);
    else if (ints.count(argv[i]))
      *ints[argv[i]] = std::atoi(argv[i + 1]);
    else
      return std::fprintf(stderr, "pcl_registration: unknown option %s\n", argv[i]), 2;
  }
  std::srand(1);  // SampleConsensusPrerejective draws with rand()
  std::ifstream trials(dir + "/trials.txt");
  for (std::string line; std::getline(trials, line);) {
    std::istringstream in(line);
    std::string id, src_file, tgt_file, group;
    if (!(in >> id >> src_file >> tgt_file >> group)) continue;
    Eigen::Matrix4f guess;
    for (int i = 0; i < 16; ++i) in >> guess(i / 4, i % 4);
    const Cloud::Ptr src = load(dir + "/" + src_file), tgt = load(dir + "/" + tgt_file);
    const auto start = std::chrono::steady_clock::now();
    const Eigen::Matrix4f m = run(method, src, tgt, guess, p);
    const std::chrono::duration<double> s = std::chrono::steady_clock::now() - start;
    std::printf("%s %.6f", id.c_str(), s.count());
    for (int i = 0; i < 16; ++i) std::printf(" %.9g", m(i / 4, i % 4));
    std::printf("\n");
    std::fflush(stdout);
  }
  return 0;
}
