// PCL 1.13 side of bench/compare_region_growing.sh, same modes, arguments and output as
// bench/region_growing_timer.cpp ("MEDIAN_SECONDS SEGMENTS PREP_SECONDS", one line of sorted
// indices per segment in OUT). Built by the script against Debian's libpcl-dev; not part of the
// cloudforge build. Every PCL class used here is single-threaded.
//   smooth: NormalEstimation (k = K, kd-tree; PREP_SECONDS, not in the timing), then
//     RegionGrowing<PointXYZ, Normal> timed with its kd-tree build and K-nearest search (both
//     inside extract()). NORMALS: grow on our normals and curvature instead (the file
//     region_growing_timer wrote), so the growing alone is compared. Points whose normal or
//     curvature is not finite are left out through setIndices (PCL would sort NaN curvatures).
//   color: RegionGrowingRGB<PointXYZRGB> (no normal test, PCL's default), the thresholds given as
//     ours (PCL squares the colour and distance thresholds itself).
//   planes: IntegralImageNormalEstimation (COVARIANCE_MATRIX, normal smoothing size 2 * SMOOTHING
//     since ours is the window's half width and PCL's its width, max depth change factor
//     DEPTH_CHANGE, no depth-dependent smoothing) plus OrganizedMultiPlaneSegmentation::segment
//     and findLabeledRegionBoundary per plane (ours returns boundaries too), timed together;
//     PREP_SECONDS: the segmentation and boundaries alone. NORMALS: segment on our normals.
// Finite points in file order (removeNaNFromPointCloud) for smooth and color, the whole
// organized image for planes, as ours, so indices agree.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <pcl/features/integral_image_normal.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/filter.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>
#include <pcl/segmentation/organized_multi_plane_segmentation.h>
#include <pcl/segmentation/region_growing.h>
#include <pcl/segmentation/region_growing_rgb.h>

#include "../median_time.hpp"

using Normals = pcl::PointCloud<pcl::Normal>;

template <typename Point>
static typename pcl::PointCloud<Point>::Ptr read_finite(const char* path) {
  pcl::PointCloud<Point> file;
  if (pcl::io::loadPCDFile(path, file) < 0) std::exit(1);
  typename pcl::PointCloud<Point>::Ptr cloud(new pcl::PointCloud<Point>);
  pcl::Indices kept;
  pcl::removeNaNFromPointCloud(file, *cloud, kept);
  return cloud;
}

// Our normals file: float32 nx ny nz curvature per point.
static void read_normals(const char* path, Normals& normals) {
  FILE* f = std::fopen(path, "rb");
  if (!f) std::exit(1);
  for (auto& n : normals) {
    float v[4];
    if (std::fread(v, sizeof v, 1, f) != 1) std::exit(1);
    n.normal_x = v[0], n.normal_y = v[1], n.normal_z = v[2], n.curvature = v[3];
  }
  std::fclose(f);
}

static int report(double seconds, const std::vector<pcl::PointIndices>& segments, double prep,
                  const char* out) {
  FILE* f = std::fopen(out, "w");
  if (!f) return 1;
  for (const auto& s : segments) {
    std::vector<int> list(s.indices.begin(), s.indices.end());
    std::sort(list.begin(), list.end());
    for (std::size_t k = 0; k < list.size(); ++k) std::fprintf(f, k ? " %d" : "%d", list[k]);
    std::fprintf(f, "\n");
  }
  std::fclose(f);
  std::printf("%.6f %zu %.6f\n", seconds, segments.size(), prep);
  return 0;
}

static int smooth(int argc, char** argv) {
  const auto cloud = read_finite<pcl::PointXYZ>(argv[2]);
  const int runs = std::atoi(argv[3]);
  const int k = std::atoi(argv[4]);
  Normals::Ptr normals(new Normals);
  const double prep = median_seconds(runs, [&] {
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    ne.setKSearch(k);
    ne.setInputCloud(cloud);
    ne.compute(*normals);
  });
  if (argc > 10 && std::string(argv[10]) != "-") read_normals(argv[10], *normals);
  pcl::IndicesPtr usable(new pcl::Indices);
  for (std::size_t i = 0; i < normals->size(); ++i) {
    const auto& n = (*normals)[i];
    if (std::isfinite(n.normal_x) && std::isfinite(n.curvature)) usable->push_back(int(i));
  }
  std::vector<pcl::PointIndices> segments;
  const double seconds = median_seconds(runs, [&] {
    pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> rg;
    rg.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    rg.setNumberOfNeighbours(k);
    rg.setSmoothnessThreshold(static_cast<float>(std::atof(argv[5]) * M_PI / 180.0));
    rg.setCurvatureThreshold(static_cast<float>(std::atof(argv[6])));
    rg.setMinClusterSize(std::strtoul(argv[7], nullptr, 10));
    rg.setMaxClusterSize(std::strtoul(argv[8], nullptr, 10));
    rg.setInputCloud(cloud);
    if (usable->size() < cloud->size()) rg.setIndices(usable);
    rg.setInputNormals(normals);
    segments.clear();
    rg.extract(segments);
  });
  if (usable->size() < cloud->size()) {
    std::fprintf(stderr, "pcl smooth: %zu points without a finite normal left out\n",
                 cloud->size() - usable->size());
  }
  return report(seconds, segments, prep, argv[9]);
}

static int color(char** argv) {
  const auto cloud = read_finite<pcl::PointXYZRGB>(argv[2]);
  std::vector<pcl::PointIndices> segments;
  const double seconds = median_seconds(std::atoi(argv[3]), [&] {
    pcl::RegionGrowingRGB<pcl::PointXYZRGB> rg;
    rg.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZRGB>::Ptr(new pcl::search::KdTree<pcl::PointXYZRGB>));
    rg.setPointColorThreshold(static_cast<float>(std::atof(argv[4])));
    rg.setRegionColorThreshold(static_cast<float>(std::atof(argv[5])));
    rg.setDistanceThreshold(static_cast<float>(std::atof(argv[6])));
    rg.setNumberOfNeighbours(std::strtoul(argv[7], nullptr, 10));
    rg.setNumberOfRegionNeighbours(std::strtoul(argv[8], nullptr, 10));
    rg.setMinClusterSize(std::strtoul(argv[9], nullptr, 10));
    rg.setMaxClusterSize(std::strtoul(argv[10], nullptr, 10));
    rg.setInputCloud(cloud);
    segments.clear();
    rg.extract(segments);
  });
  return report(seconds, segments, 0, argv[11]);
}

static int planes(int argc, char** argv) {
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  Cloud::Ptr cloud(new Cloud);
  if (pcl::io::loadPCDFile(argv[2], *cloud) < 0) return 1;
  const int runs = std::atoi(argv[3]);
  Normals::Ptr normals(new Normals);
  std::vector<pcl::PointIndices> inliers;
  const auto estimate_normals = [&] {
    pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setNormalEstimationMethod(ne.COVARIANCE_MATRIX);
    ne.setNormalSmoothingSize(2 * static_cast<float>(std::atof(argv[8])));
    ne.setMaxDepthChangeFactor(static_cast<float>(std::atof(argv[9])));
    ne.setDepthDependentSmoothing(false);
    ne.setInputCloud(cloud);
    ne.compute(*normals);
  };
  const auto segment = [&] {
    pcl::OrganizedMultiPlaneSegmentation<pcl::PointXYZ, pcl::Normal, pcl::Label> mps;
    mps.setMinInliers(std::strtoul(argv[4], nullptr, 10));
    mps.setAngularThreshold(std::atof(argv[5]) * M_PI / 180.0);
    mps.setDistanceThreshold(std::atof(argv[6]));
    mps.setMaximumCurvature(std::atof(argv[7]));
    mps.setInputNormals(normals);
    mps.setInputCloud(cloud);
    std::vector<pcl::ModelCoefficients> coefficients;
    std::vector<Eigen::Vector4f, Eigen::aligned_allocator<Eigen::Vector4f>> centroids;
    std::vector<Eigen::Matrix3f, Eigen::aligned_allocator<Eigen::Matrix3f>> covariances;
    pcl::PointCloud<pcl::Label>::Ptr labels(new pcl::PointCloud<pcl::Label>);
    std::vector<pcl::PointIndices> label_indices;
    inliers.clear();
    mps.segment(coefficients, inliers, centroids, covariances, *labels, label_indices);
    for (const auto& plane : inliers) {
      pcl::PointIndices boundary;
      pcl::OrganizedConnectedComponentSegmentation<
          pcl::PointXYZ, pcl::Label>::findLabeledRegionBoundary(plane.indices[0], labels, boundary);
    }
  };
  const double seconds = median_seconds(runs, [&] {
    estimate_normals();
    segment();
  });
  if (argc > 11 && std::string(argv[11]) != "-") read_normals(argv[11], *normals);
  const double segment_only = median_seconds(runs, segment);
  return report(seconds, inliers, segment_only, argv[10]);
}

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "smooth" && argc >= 10) return smooth(argc, argv);
  if (mode == "color" && argc >= 12) return color(argv);
  if (mode == "planes" && argc >= 11) return planes(argc, argv);
  std::fprintf(stderr, "usage: see bench/region_growing_timer.cpp\n");
  return 2;
}
