# The viewer's HTTP server (cpp-httplib from Debian, found through pkg-config).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(Threads REQUIRED)

file(GLOB CLOUDFORGE_VIEWER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(cloudforge_viewer ${CLOUDFORGE_VIEWER_SOURCES})
add_library(cloudforge::viewer ALIAS cloudforge_viewer)
target_link_libraries(cloudforge_viewer PUBLIC cloudforge::cloudforge
                                        PRIVATE PkgConfig::HTTPLIB Threads::Threads)
target_compile_options(cloudforge_viewer PRIVATE ${CLOUDFORGE_WARNINGS})
target_compile_definitions(cloudforge_viewer PRIVATE
  CLOUDFORGE_WEB_BUILD_DIR="${CLOUDFORGE_WEB_DIST}")
