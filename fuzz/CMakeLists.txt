# libFuzzer targets for the file parsers and the pipeline front end; configure with clang and
# CLOUDFORGE_BUILD_FUZZ=ON (scripts/fuzz.sh does this with ASan + UBSan). Only what a target
# needs is compiled, which keeps the sanitizer build short in CI.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CLOUDFORGE_BUILD_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
endif()
file(GLOB CLOUDFORGE_FUZZ_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/*.cpp
     ${PROJECT_SOURCE_DIR}/src/io/*.cpp)
add_library(cloudforge_fuzz_io STATIC ${CLOUDFORGE_FUZZ_SOURCES})
target_include_directories(cloudforge_fuzz_io PUBLIC ${PROJECT_SOURCE_DIR}/include
                                              PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cloudforge_fuzz_io PUBLIC Eigen3::Eigen PRIVATE TBB::tbb liblzf::liblzf)
foreach(name pcd ply obj xyz)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE cloudforge_fuzz_io)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# The pipeline front end: JSON, overrides and validation against the real stage registry.
add_executable(fuzz_pipeline fuzz_pipeline.cpp)
target_link_libraries(fuzz_pipeline PRIVATE cloudforge::cloudforge)
target_link_options(fuzz_pipeline PRIVATE -fsanitize=fuzzer)

# The HTTP server: raw request bytes into a live loopback server (the whole library, sanitized).
add_executable(fuzz_http fuzz_http.cpp)
target_link_libraries(fuzz_http PRIVATE cloudforge::viewer)
target_link_options(fuzz_http PRIVATE -fsanitize=fuzzer)
