// knn_query CLOUD K [X Y Z]: builds a kd-tree over the cloud's points and prints the K nearest
// neighbours of the query point (default: the cloud's first finite point), nearest first, one
// "index distance x y z" line each.
#include <cmath>
#include <cstddef>
#include <iostream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cloudforge/core/point_cloud.hpp"
#include "cloudforge/io/io.hpp"
#include "cloudforge/search/kdtree.hpp"

int main(int argc, char** argv) {
  if (argc != 3 && argc != 6) {
    std::cerr << "usage: knn_query CLOUD K [X Y Z]\n";
    return 2;
  }
  try {
    const cloudforge::PointCloud cloud = cloudforge::read_point_cloud(argv[1]);
    const std::size_t k = std::stoul(argv[2]);
    Eigen::Vector3f query;
    if (argc == 6) {
      query = {std::stof(argv[3]), std::stof(argv[4]), std::stof(argv[5])};
    } else {
      bool found = false;
      for (const Eigen::Vector3f& p : cloud.points) {
        if (p.allFinite()) {
          query = p;
          found = true;
          break;
        }
      }
      if (!found) {
        std::cerr << "knn_query: " << argv[1] << " has no finite point\n";
        return 1;
      }
    }
    const cloudforge::KdTree tree(cloud.points);
    std::vector<cloudforge::Neighbor> neighbors;
    tree.knn(query, k, neighbors);
    std::cout.precision(9);
    for (const cloudforge::Neighbor& n : neighbors) {
      const Eigen::Vector3f& p = cloud.points[n.index];
      std::cout << n.index << ' ' << std::sqrt(n.squared_distance) << ' ' << p.x() << ' ' << p.y()
                << ' ' << p.z() << '\n';
    }
  } catch (const std::exception& e) {
    std::cerr << "knn_query: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
