# libFuzzer targets for the file parsers and the pipeline front end; configure with clang and
# CLOUDFORGE_BUILD_FUZZ=ON (scripts/fuzz.sh does this with ASan + UBSan). Only what a target
# needs is compiled, which keeps the sanitizer build short in CI.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CLOUDFORGE_BUILD_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
endif()
file(GLOB CLOUDFORGE_FUZZ_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/*.cpp
     ${PROJECT_SOURCE_DIR}/src/io/*.cpp ${PROJECT_SOURCE_DIR}/src/io/*/*.cpp
     ${PROJECT_SOURCE_DIR}/src/rgbd/*.cpp)
# tinygltf is compiled in, instrumented, instead of linking Debian's shared build.
add_library(cloudforge_fuzz_io STATIC ${CLOUDFORGE_FUZZ_SOURCES} tinygltf_implementation.cpp)
target_include_directories(cloudforge_fuzz_io PUBLIC ${PROJECT_SOURCE_DIR}/include
                                              PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cloudforge_fuzz_io PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                                         PRIVATE TBB::tbb liblzf::liblzf PNG::PNG TIFF::TIFF JPEG::JPEG
                                                 OpenEXR::OpenEXR)
# Every translation unit sees the same TinyGLTF class (its members depend on these).
target_compile_definitions(cloudforge_fuzz_io PUBLIC TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)
foreach(name pcd ply obj xyz poses gltf image calibration)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE cloudforge_fuzz_io)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
# COLMAP's text model (sfm/): the reader alone, on the io library.
add_executable(fuzz_colmap_text fuzz_colmap_text.cpp ${PROJECT_SOURCE_DIR}/src/sfm/colmap_text_read.cpp)
target_include_directories(fuzz_colmap_text PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fuzz_colmap_text PRIVATE cloudforge_fuzz_io)
target_link_options(fuzz_colmap_text PRIVATE -fsanitize=fuzzer)
# The image fuzzer's seeds come from our own encoders (scripts/fuzz.sh runs it).
add_executable(make_image_seeds make_image_seeds.cpp)
# It also writes the EXR layouts our encoder does not (HALF, tiled, other compressions).
target_link_libraries(make_image_seeds PRIVATE cloudforge_fuzz_io OpenEXR::OpenEXR)

# The algorithm modules the pipeline's run functions and the server's LOD tree reference: linked
# but barely run while fuzzing, so built unoptimised and uninstrumented (a quick compile; the
# coverage that matters is in the front ends).
file(GLOB CLOUDFORGE_FUZZ_ALGORITHM_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/search/*.cpp ${PROJECT_SOURCE_DIR}/src/filters/*.cpp
     ${PROJECT_SOURCE_DIR}/src/features/*.cpp ${PROJECT_SOURCE_DIR}/src/synth/*.cpp
     ${PROJECT_SOURCE_DIR}/src/stats/*.cpp ${PROJECT_SOURCE_DIR}/src/registration/*.cpp
     ${PROJECT_SOURCE_DIR}/src/surface/*.cpp ${PROJECT_SOURCE_DIR}/src/mesh/*.cpp
     ${PROJECT_SOURCE_DIR}/src/segmentation/*.cpp)
add_library(cloudforge_fuzz_algorithms STATIC ${CLOUDFORGE_FUZZ_ALGORITHM_SOURCES})
target_include_directories(cloudforge_fuzz_algorithms PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cloudforge_fuzz_algorithms PUBLIC cloudforge_fuzz_io
                      PRIVATE TBB::tbb nanoflann::nanoflann Ceres::ceres Qhull::qhull_r)
target_compile_options(cloudforge_fuzz_algorithms PRIVATE -O0 -g0 -fno-sanitize=all)

# The pipeline front end: JSON, overrides and validation against the real stage registry.
file(GLOB CLOUDFORGE_FUZZ_PIPELINE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/pipeline/*.cpp)
add_library(cloudforge_fuzz_pipeline STATIC ${CLOUDFORGE_FUZZ_PIPELINE_SOURCES})
target_include_directories(cloudforge_fuzz_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cloudforge_fuzz_pipeline PUBLIC cloudforge_fuzz_algorithms
                      nlohmann_json::nlohmann_json PRIVATE TBB::tbb)
add_executable(fuzz_pipeline fuzz_pipeline.cpp)
target_link_libraries(fuzz_pipeline PRIVATE cloudforge_fuzz_pipeline)
target_link_options(fuzz_pipeline PRIVATE -fsanitize=fuzzer)

find_package(Threads REQUIRED)
# The HTTP server: raw request bytes into a live loopback server (its sources instrumented).
file(GLOB CLOUDFORGE_FUZZ_VIEWER_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/viewer/*.cpp)
add_executable(fuzz_http fuzz_http.cpp ${CLOUDFORGE_FUZZ_VIEWER_SOURCES})
target_include_directories(fuzz_http PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fuzz_http PRIVATE cloudforge_fuzz_pipeline PkgConfig::HTTPLIB Threads::Threads)
target_link_options(fuzz_http PRIVATE -fsanitize=fuzzer)

# The viewer's LOD cache file: any bytes are contents that pass their checks or a miss.
add_executable(fuzz_lod_cache fuzz_lod_cache.cpp ${PROJECT_SOURCE_DIR}/src/viewer/lod_cache_format.cpp
                              ${PROJECT_SOURCE_DIR}/src/viewer/lod_cache_info.cpp
                              ${PROJECT_SOURCE_DIR}/src/core/content_hash.cpp)
target_link_libraries(fuzz_lod_cache PRIVATE cloudforge_fuzz_io)
target_link_options(fuzz_lod_cache PRIVATE -fsanitize=fuzzer)
# Its seeds: small caches from the library's own writer.
add_executable(make_lod_cache_seeds make_lod_cache_seeds.cpp
               ${PROJECT_SOURCE_DIR}/src/viewer/lod_octree.cpp
               ${PROJECT_SOURCE_DIR}/src/viewer/lod_cache_format.cpp
               ${PROJECT_SOURCE_DIR}/src/viewer/lod_cache_info.cpp
               ${PROJECT_SOURCE_DIR}/src/viewer/geometry_encoding.cpp
               ${PROJECT_SOURCE_DIR}/src/core/content_hash.cpp)
target_link_libraries(make_lod_cache_seeds PRIVATE cloudforge_fuzz_algorithms)
