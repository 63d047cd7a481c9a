// Google Benchmark of the I/O paths: binary/compressed PCD and binary PLY reads and writes of an
// xyz cloud (CLOUDFORGE_BENCH_POINTS points, default 2M), next to a plain page-cache copy.
#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "cloudforge/io/pcd/pcd.hpp"
#include "cloudforge/io/ply/ply.hpp"

namespace {

using namespace cloudforge;

std::size_t bench_points() {
  const char* env = std::getenv("CLOUDFORGE_BENCH_POINTS");
  return env ? std::strtoull(env, nullptr, 10) : 2'000'000;
}

const PointCloud& sample_cloud() {
  static const PointCloud cloud = [] {
    PointCloud c;
    c.points.resize(bench_points());
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-50.0f, 50.0f);
    for (auto& p : c.points) p = {u(rng), u(rng), u(rng)};
    c.set_unorganized();
    return c;
  }();
  return cloud;
}

std::string bench_file(const std::string& name) {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / "cloudforge-bench";
    std::filesystem::create_directories(d);
    return d;
  }();
  return (dir / name).string();
}

const std::string& file_for(Encoding e, bool ply) {
  static std::string paths[2][4];
  std::string& p = paths[ply][static_cast<int>(e)];
  if (p.empty()) {
    p = bench_file(std::string("bench_") + std::string(encoding_name(e)) + (ply ? ".ply" : ".pcd"));
    if (ply)
      write_ply(p, sample_cloud(), {.encoding = e});
    else
      write_pcd(p, sample_cloud(), {.encoding = e});
  }
  return p;
}

void report(benchmark::State& state, const std::string& path) {
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(std::filesystem::file_size(path)));
}

void BM_ReadPcdBinary(benchmark::State& state) {
  const std::string& path = file_for(Encoding::Binary, false);
  for (auto _ : state) benchmark::DoNotOptimize(read_pcd(path).points.data());
  report(state, path);
}

void BM_ReadPcdCompressed(benchmark::State& state) {
  const std::string& path = file_for(Encoding::Compressed, false);
  for (auto _ : state) benchmark::DoNotOptimize(read_pcd(path).points.data());
  report(state, path);
}

void BM_ReadPlyBinary(benchmark::State& state) {
  const std::string& path = file_for(Encoding::Binary, true);
  for (auto _ : state) benchmark::DoNotOptimize(read_ply_cloud(path).points.data());
  report(state, path);
}

void BM_ReadPcdAscii(benchmark::State& state) {
  const std::string& path = file_for(Encoding::Ascii, false);
  for (auto _ : state) benchmark::DoNotOptimize(read_pcd(path).points.data());
  report(state, path);
}

// The floor: the same bytes copied from the page cache into a fresh buffer.
void BM_CopyFromPageCache(benchmark::State& state) {
  const std::string& path = file_for(Encoding::Binary, false);
  const std::size_t size = std::filesystem::file_size(path);
  for (auto _ : state) {
    std::vector<char> buffer(size);
    const int fd = ::open(path.c_str(), O_RDONLY);
    std::size_t done = 0;
    while (done < size) {
      const ssize_t got = ::read(fd, buffer.data() + done, size - done);
      if (got <= 0) break;
      done += static_cast<std::size_t>(got);
    }
    ::close(fd);
    benchmark::DoNotOptimize(buffer.data());
  }
  report(state, path);
}

void BM_WritePcdBinary(benchmark::State& state) {
  const std::string path = bench_file("write.pcd");
  for (auto _ : state) write_pcd(path, sample_cloud(), {.encoding = Encoding::Binary});
  report(state, path);
}

void BM_WritePcdCompressed(benchmark::State& state) {
  const std::string path = bench_file("write_c.pcd");
  for (auto _ : state) write_pcd(path, sample_cloud(), {.encoding = Encoding::Compressed});
  report(state, path);
}

BENCHMARK(BM_CopyFromPageCache)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadPcdBinary)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadPlyBinary)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadPcdCompressed)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ReadPcdAscii)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WritePcdBinary)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_WritePcdCompressed)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
