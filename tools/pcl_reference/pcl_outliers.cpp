// Prints PCL 1.13's StatisticalOutlierRemoval and RadiusOutlierRemoval on one PCD file: the
// reference tests/filters/test_outliers.cpp checks against
// (tests/fixtures/pcl_outlier_reference.txt, whose first line gives the command). A throwaway tool,
// not part of the cloudforge build:
//   g++ -O2 -std=c++17 tools/pcl_reference/pcl_outliers.cpp -o pcl_outliers \
//     $(pkg-config --cflags --libs pcl_io pcl_common pcl_filters pcl_search pcl_kdtree)
//   pcl_outliers FILE sor K STD_MUL [sor K STD_MUL ...] [ror RADIUS MIN ...]
//
// PCL runs on the file's finite points only, as one unorganized dense cloud, and indices are mapped
// back to the file's: on an organized cloud PCL searches with OrganizedNeighbor instead of the
// exact KdTreeFLANN, and Debian's PCL aborts in RadiusOutlierRemoval on a cloud holding NaN points
// (an assertion in KdTreeFLANN::radiusSearch). A dense cloud takes PCL's k-nearest path in
// RadiusOutlierRemoval (a neighbour at exactly the radius counts); `strict_kept_*` gives the
// radius-search path (is_dense false: only neighbours nearer than the radius count).
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// Count, sum and sum of squares (mod 2^64) of an index list, then its first and last 50 entries.
void print_set(const char* name, const pcl::Indices& ids) {
  std::uint64_t sum = 0, sumsq = 0;
  for (int i : ids) {
    sum += static_cast<std::uint64_t>(i);
    sumsq += static_cast<std::uint64_t>(i) * static_cast<std::uint64_t>(i);
  }
  std::printf("%s_count %zu\n%s_sum %llu\n%s_sumsq %llu\n", name, ids.size(), name,
              static_cast<unsigned long long>(sum), name, static_cast<unsigned long long>(sumsq));
  std::printf("%s_first", name);
  for (std::size_t i = 0; i < ids.size() && i < 50; ++i) std::printf(" %d", ids[i]);
  std::printf("\n%s_last", name);
  for (std::size_t i = ids.size() > 50 ? ids.size() - 50 : 0; i < ids.size(); ++i) {
    std::printf(" %d", ids[i]);
  }
  std::printf("\n");
}

bool finite(const pcl::PointXYZ& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

// Indices into the finite cloud mapped back to the file's point numbers.
pcl::Indices to_file(const std::vector<int>& file_index, const pcl::Indices& ids) {
  pcl::Indices out;
  out.reserve(ids.size());
  for (int i : ids) out.push_back(file_index[static_cast<std::size_t>(i)]);
  return out;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: pcl_outliers FILE (sor K STD_MUL | ror RADIUS MIN)...\n");
    return 2;
  }
  Cloud file;
  if (pcl::io::loadPCDFile(argv[1], file) < 0) return 1;
  Cloud::Ptr cloud(new Cloud);
  std::vector<int> file_index;
  for (std::size_t i = 0; i < file.size(); ++i) {
    if (!finite(file[i])) continue;
    cloud->push_back(file[i]);
    file_index.push_back(static_cast<int>(i));
  }
  cloud->width = static_cast<std::uint32_t>(cloud->size());
  cloud->height = 1;
  cloud->is_dense = true;
  std::printf("points %zu\nfinite %zu\n", file.size(), cloud->size());

  for (int a = 2; a + 2 < argc; a += 3) {
    const std::string what = argv[a];
    pcl::Indices kept;
    if (what == "sor") {
      const int k = std::atoi(argv[a + 1]);
      const double std_mul = std::atof(argv[a + 2]);
      std::printf("case sor %d %.17g\n", k, std_mul);
      pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor(true);
      sor.setInputCloud(cloud);
      sor.setMeanK(k);
      sor.setStddevMulThresh(std_mul);
      const auto start = std::chrono::steady_clock::now();
      sor.filter(kept);
      std::fprintf(stderr, "pcl sor %d %g: %.3f s\n", k, std_mul, seconds_since(start));
      print_set("kept", to_file(file_index, kept));
      print_set("removed", to_file(file_index, *sor.getRemovedIndices()));
    } else if (what == "ror") {
      const double radius = std::atof(argv[a + 1]);
      const int min = std::atoi(argv[a + 2]);
      std::printf("case ror %.17g %d\n", radius, min);
      pcl::RadiusOutlierRemoval<pcl::PointXYZ> ror(true);
      ror.setInputCloud(cloud);
      ror.setRadiusSearch(radius);
      ror.setMinNeighborsInRadius(min);
      const auto start = std::chrono::steady_clock::now();
      ror.filter(kept);
      std::fprintf(stderr, "pcl ror %g %d: %.3f s\n", radius, min, seconds_since(start));
      print_set("kept", to_file(file_index, kept));
      print_set("removed", to_file(file_index, *ror.getRemovedIndices()));
      Cloud::Ptr sparse(new Cloud(*cloud));
      sparse->is_dense = false;
      ror.setInputCloud(sparse);
      ror.filter(kept);
      print_set("strict_kept", to_file(file_index, kept));
    } else {
      std::fprintf(stderr, "unknown filter %s\n", what.c_str());
      return 2;
    }
  }
  return 0;
}
