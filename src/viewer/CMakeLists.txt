# The viewer's HTTP server (cpp-httplib from Debian, found through pkg-config).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_package(Threads REQUIRED)

file(GLOB CLOUDFORGE_VIEWER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(cloudforge_viewer ${CLOUDFORGE_VIEWER_SOURCES})
add_library(cloudforge::viewer ALIAS cloudforge_viewer)
set_target_properties(cloudforge_viewer PROPERTIES EXPORT_NAME viewer)
target_link_libraries(cloudforge_viewer PUBLIC cloudforge::cloudforge
                                        PRIVATE PkgConfig::HTTPLIB Threads::Threads)
target_compile_options(cloudforge_viewer PRIVATE ${CLOUDFORGE_WARNINGS})
# Where the bundle is: an installed binary finds it relative to itself (bin/ ->
# share/cloudforge/web, what web/CMakeLists.txt installs), a build-tree binary in the build folder.
file(RELATIVE_PATH web_install_rel ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/cloudforge/web)
target_compile_definitions(cloudforge_viewer PRIVATE
  CLOUDFORGE_WEB_BUILD_DIR="${CLOUDFORGE_WEB_DIST}" CLOUDFORGE_WEB_INSTALL_DIR="${web_install_rel}")
