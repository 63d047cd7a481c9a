// libFuzzer entry: any bytes must give a result or an IoError, never a crash or a leak.
#include <cstddef>
#include <cstdint>
#include <span>

#include "cloudforge/core/error.hpp"
#include "cloudforge/io/pcd/pcd.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)cloudforge::parse_pcd(std::as_bytes(std::span(data, size)), "fuzz.pcd");
  } catch (const cloudforge::Error&) {
  }
  return 0;
}
