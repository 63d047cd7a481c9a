find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE CLOUDFORGE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
add_executable(cloudforge_tests ${CLOUDFORGE_TEST_SOURCES})
target_include_directories(cloudforge_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                   ${PROJECT_SOURCE_DIR}/src
                                                   ${PROJECT_SOURCE_DIR}/fuzz)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(cloudforge_tests PRIVATE cloudforge::cloudforge cloudforge::viewer
                                               GTest::gtest_main nlohmann_json::nlohmann_json
                                               PkgConfig::HTTPLIB)
target_compile_options(cloudforge_tests PRIVATE ${CLOUDFORGE_WARNINGS})
target_compile_definitions(cloudforge_tests PRIVATE
  CLOUDFORGE_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  CLOUDFORGE_CLI_PATH="$<TARGET_FILE:cloudforge_cli>")
add_dependencies(cloudforge_tests cloudforge_cli)
gtest_discover_tests(cloudforge_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
