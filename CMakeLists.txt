cmake_minimum_required(VERSION 3.25)
project(cloudforge VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CLOUDFORGE_WERROR "Treat warnings as errors (CI)" OFF)
option(CLOUDFORGE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CLOUDFORGE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CLOUDFORGE_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

include(GNUInstallDirs)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nanoflann REQUIRED)
find_package(liblzf REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Pose graphs (registration/) now, bundle adjustment later (docs/DECISIONS.md); Debian's 2.1.
find_package(Ceres 2.1 REQUIRED)
# Convex and alpha hulls, Delaunay (surface/), through the reentrant C library; Debian's 2020.2.
find_package(Qhull CONFIG REQUIRED)
# glTF/GLB meshes (io/gltf/): Debian's shared build of tinygltf 2.7 (libtinygltf-dev).
find_package(TinyGLTF REQUIRED)
# Depth and colour images (io/image/): Debian's libpng 1.6, libtiff 4.5, libjpeg-turbo 2.1
# through CMake's own find modules (PNG::PNG, TIFF::TIFF, JPEG::JPEG).
find_package(PNG REQUIRED)
find_package(TIFF 4.5 REQUIRED)
find_package(JPEG REQUIRED)
# Float depth from depth cameras and renderers (io/image/exr_codec.cpp): Debian's OpenEXR 3.1
# (libopenexr-dev) through its own CMake package (OpenEXR::OpenEXR).
find_package(OpenEXR 3.1 CONFIG REQUIRED)
# Photogrammetry (sfm/): OpenCV 4.6's SIFT and seeded USAC estimators, from Debian's per-module
# packages (cmake/FindOpenCVModules.cmake), exiv2 0.27 for the EXIF focal length, and METIS.
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(OpenCVModules REQUIRED)
find_package(exiv2 CONFIG REQUIRED)
find_package(METIS REQUIRED)  # image grouping: cmake/FindMETIS.cmake

# Option structs are filled with designated initializers that leave defaulted members out.
set(CLOUDFORGE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                        -Wno-missing-field-initializers)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports std::string concatenation as overlapping memcpy (GCC bug 105329).
  list(APPEND CLOUDFORGE_WARNINGS -Wno-restrict)
endif()
if(CLOUDFORGE_WERROR)
  list(APPEND CLOUDFORGE_WARNINGS -Werror)
endif()

file(GLOB_RECURSE CLOUDFORGE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
# The HTTP server is its own library above pipeline/ (src/viewer/CMakeLists.txt): only the CLI
# and the tests link cpp-httplib.
list(FILTER CLOUDFORGE_SOURCES EXCLUDE REGEX "/src/viewer/")
add_library(cloudforge ${CLOUDFORGE_SOURCES})
add_library(cloudforge::cloudforge ALIAS cloudforge)
target_include_directories(cloudforge
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cloudforge PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE TBB::tbb nanoflann::nanoflann liblzf::liblzf Ceres::ceres Qhull::qhull_r TinyGLTF::TinyGLTF
                                 PNG::PNG TIFF::TIFF JPEG::JPEG OpenEXR::OpenEXR
                                 $<LINK_ONLY:OpenCVModules::OpenCVModules> $<LINK_ONLY:exiv2lib>
                                 $<LINK_ONLY:METIS::METIS>)
# Only sfm/ sees OpenCV's headers (and nothing above the library does): the other sources keep
# their compile lines, and OpenCV's types never reach a public header.
file(GLOB_RECURSE CLOUDFORGE_SFM_SOURCES CONFIGURE_DEPENDS src/sfm/*.cpp)
set_property(SOURCE ${CLOUDFORGE_SFM_SOURCES} APPEND PROPERTY INCLUDE_DIRECTORIES
             ${OpenCVModules_INCLUDE_DIR})
target_compile_options(cloudforge PRIVATE ${CLOUDFORGE_WARNINGS})
# Part of every pipeline stage's cache key (src/pipeline/build_id.cpp).
target_compile_definitions(cloudforge PRIVATE CLOUDFORGE_VERSION="${PROJECT_VERSION}")
# No FMA contraction, here or in the code that includes our inline distance functions: results
# must not depend on which instruction set a kernel (or a consumer) was built for.
target_compile_options(cloudforge PUBLIC -ffp-contract=off)
set_target_properties(cloudforge PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(CLOUDFORGE_WEB_DIST ${PROJECT_BINARY_DIR}/web/dist)  # the bundled front end the server serves
add_subdirectory(src/viewer)
add_subdirectory(apps/cloudforge)

if(CLOUDFORGE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(web)  # after enable_testing(): it registers the browser tests
if(CLOUDFORGE_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
if(CLOUDFORGE_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# `cmake --install build [--prefix P]`: the libraries, every public header, the CLI (bin/), the
# web bundle (share/cloudforge/web, web/CMakeLists.txt) and a CMake package, so that
# find_package(cloudforge) gives cloudforge::cloudforge (and cloudforge::viewer). See
# cmake/cloudforgeConfig.cmake.in for the dependencies a consumer finds.
include(CMakePackageConfigHelpers)
set(CLOUDFORGE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cloudforge)
install(DIRECTORY include/cloudforge DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS cloudforge cloudforge_viewer EXPORT cloudforgeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})  # includes: cloudforge's INSTALL_INTERFACE
install(TARGETS cloudforge_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT cloudforgeTargets NAMESPACE cloudforge:: DESTINATION ${CLOUDFORGE_CMAKE_DIR})
get_target_property(library_type cloudforge TYPE)
get_target_property(viewer_type cloudforge_viewer TYPE)
if(library_type STREQUAL "STATIC_LIBRARY" OR viewer_type STREQUAL "STATIC_LIBRARY")
  set(CLOUDFORGE_STATIC TRUE)
else()
  set(CLOUDFORGE_STATIC FALSE)
endif()
configure_package_config_file(cmake/cloudforgeConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cloudforgeConfig.cmake INSTALL_DESTINATION ${CLOUDFORGE_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cloudforgeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cloudforgeConfig.cmake
              ${PROJECT_BINARY_DIR}/cloudforgeConfigVersion.cmake
              cmake/FindOpenCVModules.cmake cmake/FindMETIS.cmake
        DESTINATION ${CLOUDFORGE_CMAKE_DIR})
