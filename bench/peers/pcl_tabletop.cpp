// PCL 1.13 side of bench/compare_tabletop.sh: the tabletop walk-through on one scene, in memory
// (the file is read before timing), the same steps and values as pipelines/tabletop.json:
//   pass-through z [0, 1.3], voxel grid 0.005, RANSAC plane 0.01 (1000 iterations, refined),
//   convex hull of the projected table inliers, ExtractPolygonalPrismData [0.01, 0.5],
//   EuclideanClusterExtraction 0.02, 100 .. 25000 points.
//   pcl_tabletop IN RUNS: prints "MEDIAN_SECONDS TABLE_POINTS OBJECT_POINTS SIZE SIZE ..." (the
//   clusters' sizes, largest first)
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <pcl/ModelCoefficients.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/passthrough.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>

#include "../median_time.hpp"

using Point = pcl::PointXYZ;
using Cloud = pcl::PointCloud<Point>;

struct Objects {
  std::size_t table = 0, above = 0;
  std::vector<std::size_t> sizes;
};

static Objects tabletop(const Cloud::ConstPtr& scene) {
  Cloud::Ptr near(new Cloud), down(new Cloud), table(new Cloud), hull(new Cloud);
  pcl::PassThrough<Point> pass;
  pass.setInputCloud(scene);
  pass.setFilterFieldName("z");
  pass.setFilterLimits(0, 1.3);
  pass.filter(*near);
  pcl::VoxelGrid<Point> voxel;
  voxel.setInputCloud(near);
  voxel.setLeafSize(0.005f, 0.005f, 0.005f);
  voxel.filter(*down);
  pcl::SACSegmentation<Point> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setMaxIterations(1000);
  seg.setDistanceThreshold(0.01);
  seg.setInputCloud(down);
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  pcl::ModelCoefficients::Ptr plane(new pcl::ModelCoefficients);
  seg.segment(*inliers, *plane);
  pcl::ProjectInliers<Point> project;
  project.setModelType(pcl::SACMODEL_PLANE);
  project.setInputCloud(down);
  project.setIndices(inliers);
  project.setModelCoefficients(plane);
  project.filter(*table);
  pcl::ConvexHull<Point> chull;
  chull.setInputCloud(table);
  chull.setDimension(2);
  chull.reconstruct(*hull);
  pcl::ExtractPolygonalPrismData<Point> prism;
  prism.setInputCloud(down);
  prism.setInputPlanarHull(hull);
  prism.setHeightLimits(0.01, 0.5);
  pcl::PointIndices::Ptr above(new pcl::PointIndices);
  prism.segment(*above);
  Cloud::Ptr objects(new Cloud);
  pcl::ExtractIndices<Point> extract;
  extract.setInputCloud(down);
  extract.setIndices(above);
  extract.filter(*objects);
  pcl::search::KdTree<Point>::Ptr tree(new pcl::search::KdTree<Point>);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<Point> ec;
  ec.setClusterTolerance(0.02);
  ec.setMinClusterSize(100);
  ec.setMaxClusterSize(25000);
  ec.setSearchMethod(tree);
  ec.setInputCloud(objects);
  ec.extract(clusters);
  Objects out{inliers->indices.size(), above->indices.size(), {}};
  for (const auto& c : clusters) out.sizes.push_back(c.indices.size());
  return out;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: pcl_tabletop IN RUNS\n");
    return 2;
  }
  Cloud::Ptr scene(new Cloud);
  if (pcl::io::loadPCDFile(argv[1], *scene) < 0) return 1;
  Objects o;
  const double seconds = median_seconds(std::atoi(argv[2]), [&] { o = tabletop(scene); });
  std::printf("%.6f %zu %zu", seconds, o.table, o.above);
  for (std::size_t s : o.sizes) std::printf(" %zu", s);
  std::printf("\n");
  return 0;
}
