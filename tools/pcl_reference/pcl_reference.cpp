// Prints what PCL 1.13 reads from PCD files, as the reference our reader is tested against.
// Build and run with make_fixture.sh (needs libpcl-dev); not part of the cloudforge build.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

namespace {

// Every field value of point i, as PCL stores it, printed exactly.
void print_point(const pcl::PCLPointCloud2& c, std::size_t i) {
  std::printf("point %zu", i);
  for (const auto& f : c.fields) {
    if (f.name == "_") continue;
    for (std::uint32_t k = 0; k < f.count; ++k) {
      const std::uint8_t* p =
          c.data.data() + i * c.point_step + f.offset + k * pcl::getFieldSize(f.datatype);
      std::printf(" %s", f.name.c_str());
      if (f.count > 1) std::printf("[%u]", k);
      // Packed colours are compared by their bits, whatever their declared type.
      if ((f.name == "rgb" || f.name == "rgba") && pcl::getFieldSize(f.datatype) == 4) {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        std::printf("=u%u", v);
        continue;
      }
      double v = 0;
      switch (f.datatype) {
        case pcl::PCLPointField::INT8:
          v = *reinterpret_cast<const std::int8_t*>(p);
          break;
        case pcl::PCLPointField::UINT8:
          v = *p;
          break;
        case pcl::PCLPointField::INT16: {
          std::int16_t t;
          std::memcpy(&t, p, 2);
          v = t;
          break;
        }
        case pcl::PCLPointField::UINT16: {
          std::uint16_t t;
          std::memcpy(&t, p, 2);
          v = t;
          break;
        }
        case pcl::PCLPointField::INT32: {
          std::int32_t t;
          std::memcpy(&t, p, 4);
          v = t;
          break;
        }
        case pcl::PCLPointField::UINT32: {
          std::uint32_t t;
          std::memcpy(&t, p, 4);
          v = t;
          break;
        }
        case pcl::PCLPointField::FLOAT32: {
          float t;
          std::memcpy(&t, p, 4);
          v = t;
          break;
        }
        case pcl::PCLPointField::FLOAT64: {
          std::memcpy(&v, p, 8);
          break;
        }
        default:
          break;
      }
      std::printf(std::isnan(v) ? "=nan" : "=%.17g", v);
    }
  }
  std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
  for (int a = 1; a < argc; ++a) {
    pcl::PCLPointCloud2 cloud;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    if (pcl::io::loadPCDFile(argv[a], cloud, origin, orientation) < 0) {
      std::printf("file %s error\n", argv[a]);
      continue;
    }
    const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
    std::size_t finite = 0;
    double sum[3] = {0, 0, 0};
    int ix = pcl::getFieldIndex(cloud, "x"), iy = pcl::getFieldIndex(cloud, "y"),
        iz = pcl::getFieldIndex(cloud, "z");
    for (std::size_t i = 0; i < n; ++i) {
      float xyz[3];
      const int idx[3] = {ix, iy, iz};
      for (int k = 0; k < 3; ++k) {
        std::memcpy(&xyz[k], cloud.data.data() + i * cloud.point_step + cloud.fields[idx[k]].offset,
                    4);
      }
      if (std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2])) {
        ++finite;
        for (int k = 0; k < 3; ++k) sum[k] += xyz[k];
      }
    }
    const char* base = std::strrchr(argv[a], '/');
    std::printf(
        "file %s width %u height %u points %zu finite %zu sum %.17g %.17g %.17g "
        "viewpoint %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n",
        base ? base + 1 : argv[a], cloud.width, cloud.height, n, finite, sum[0], sum[1], sum[2],
        origin[0], origin[1], origin[2], orientation.w(), orientation.x(), orientation.y(),
        orientation.z());
    // About 100 evenly spaced points, plus the last one.
    const std::size_t step = n > 100 ? n / 100 : 1;
    for (std::size_t i = 0; i < n; i += step) print_point(cloud, i);
    if (n > 0 && (n - 1) % step != 0) print_point(cloud, n - 1);
  }
  return 0;
}
