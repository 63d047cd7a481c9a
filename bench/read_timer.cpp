// Times whole-file reads for bench/compare_io.sh: `read_timer ours|copy|warmcopy FILE N` prints
// the median seconds of N runs; `read_timer make POINTS DIR` writes the test files.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "cloudforge/io/io.hpp"
#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/io/ply/ply.hpp"
#include "median_time.hpp"

namespace {

// The floors a reader is measured against: the file's bytes copied from the page cache into a
// freshly allocated buffer (what any reader must at least do), or into one already touched
// (memory bandwidth alone).
void copy_file(const char* path, std::vector<char>& buffer) {
  const int fd = ::open(path, O_RDONLY);
  const off_t size = ::lseek(fd, 0, SEEK_END);
  ::lseek(fd, 0, SEEK_SET);
  buffer.resize(static_cast<std::size_t>(size));
  std::size_t done = 0;
  while (done < buffer.size()) {
    const ssize_t got = ::read(fd, buffer.data() + done, buffer.size() - done);
    if (got <= 0) break;
    done += static_cast<std::size_t>(got);
  }
  ::close(fd);
  if (done != buffer.size()) std::abort();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(
        stderr,
        "usage: read_timer ours|mesh|copy|warmcopy FILE RUNS | read_timer make POINTS DIR\n");
    return 2;
  }
  const std::string mode = argv[1];
  if (mode == "make") {
    const std::size_t n = std::strtoull(argv[2], nullptr, 10);
    const std::string dir = argv[3];
    cloudforge::PointCloud cloud;
    cloud.points.resize(n);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-50.0f, 50.0f);
    for (auto& p : cloud.points) p = {u(rng), u(rng), u(rng)};
    cloud.set_unorganized();
    cloudforge::write_pcd(dir + "/xyz_binary.pcd", cloud,
                          {.encoding = cloudforge::Encoding::Binary});
    cloudforge::write_pcd(dir + "/xyz_compressed.pcd", cloud,
                          {.encoding = cloudforge::Encoding::Compressed});
    cloudforge::write_ply(dir + "/xyz_binary.ply", cloud);
    return 0;
  }
  const char* file = argv[2];
  const int runs = std::atoi(argv[3]);
  std::size_t points = 0;
  const double seconds = median_seconds(runs, [&] {
    if (mode == "copy") {
      std::vector<char> fresh;
      copy_file(file, fresh);
    } else if (mode == "warmcopy") {
      static std::vector<char> warm;
      copy_file(file, warm);
    } else if (mode == "mesh") {
      points = cloudforge::read_mesh(file).triangles.size();
    } else {
      points = cloudforge::read_point_cloud(file).size();
    }
  });
  std::printf("%.6f %zu\n", seconds, points);
  return 0;
}
