// libFuzzer entry: any text must give a calibration or an IoError (PCL's intrinsics XML, Open3D's
// camera JSON), never a crash, a leak or a print.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cloudforge/core/error.hpp"
#include "cloudforge/rgbd/intrinsics.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)cloudforge::parse_rgbd_calibration(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.calibration",
        {.width = 640, .height = 480});
  } catch (const cloudforge::Error&) {
  }
  return 0;
}
