#pragma once
// Shared helpers for the test suite: real-data lookup, temporary folders, seeded random clouds.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "cloudforge/core/error.hpp"
#include "cloudforge/core/point_cloud.hpp"

namespace cloudforge::test {

// Path of `relative` under $CLOUDFORGE_DATA, or nullopt when the variable or file is absent.
std::optional<std::string> data_file(const std::string& relative);

// Skips the current test with a clear message when the real-data file is not available.
#define CLOUDFORGE_REQUIRE_DATA(var, relative)                                               \
  const auto var##_opt = ::cloudforge::test::data_file(relative);                            \
  if (!var##_opt) GTEST_SKIP() << "CLOUDFORGE_DATA not set or " << (relative) << " missing"; \
  const std::string var = *var##_opt

// A fresh empty directory, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A seeded random cloud with every optional array (normals, colours, intensity, extras) filled.
PointCloud random_cloud(std::size_t n, std::uint32_t seed, bool with_attributes = true);

// Writes `bytes` to `path` verbatim.
void write_bytes(const std::string& path, const std::string& bytes);
std::string read_bytes(const std::string& path);

// The option an InvalidArgument from `call()` names, or "(no error)" when it throws none.
template <class Call>
std::string invalid_option_of(Call&& call) {
  try {
    call();
  } catch (const InvalidArgument& e) {
    return e.option();
  }
  return "(no error)";
}

}  // namespace cloudforge::test
