// read_filter_write INPUT OUTPUT VOXEL_SIZE: reads a cloud (PCD, PLY, OBJ, XYZ: by extension),
// keeps one point per occupied voxel (the centroid of its points) and writes the result in the
// format OUTPUT's extension names.
#include <cstdlib>
#include <iostream>
#include <string>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/filters/voxel_grid.hpp"
#include "cloudforge/io/io.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: read_filter_write INPUT OUTPUT VOXEL_SIZE\n";
    return 2;
  }
  try {
    const cloudforge::PointCloud cloud = cloudforge::read_point_cloud(argv[1]);
    cloudforge::VoxelGridOptions options;
    options.voxel_size = std::stof(argv[3]);
    const cloudforge::PointCloud reduced = cloudforge::voxel_downsample(cloud, options);
    cloudforge::write_point_cloud(argv[2], reduced);
    std::cout << "read " << cloud.size() << " points, wrote " << reduced.size() << " points to "
              << argv[2] << " (voxel " << options.voxel_size << " m)\n";
  } catch (const std::exception& e) {
    std::cerr << "read_filter_write: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
