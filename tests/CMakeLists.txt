find_package(GTest REQUIRED)
include(GoogleTest)

find_package(nlohmann_json 3 REQUIRED)

# What the tests share (tests/support): real-data lookup, temporary folders, seeded synthetic
# shapes, the JSON Schema checker. Included as "support/NAME.hpp".
file(GLOB CLOUDFORGE_TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(cloudforge_test_support STATIC ${CLOUDFORGE_TEST_SUPPORT_SOURCES})
target_include_directories(cloudforge_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cloudforge_test_support PUBLIC cloudforge::cloudforge GTest::gtest
                                                     nlohmann_json::nlohmann_json)
target_compile_options(cloudforge_test_support PRIVATE ${CLOUDFORGE_WARNINGS})

file(GLOB_RECURSE CLOUDFORGE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
list(FILTER CLOUDFORGE_TEST_SOURCES EXCLUDE REGEX "/tests/support/")
add_executable(cloudforge_tests ${CLOUDFORGE_TEST_SOURCES})
target_include_directories(cloudforge_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                   ${PROJECT_SOURCE_DIR}/src
                                                   ${PROJECT_SOURCE_DIR}/fuzz)
target_link_libraries(cloudforge_tests PRIVATE cloudforge_test_support cloudforge::cloudforge
                                               cloudforge::viewer
                                               GTest::gtest_main nlohmann_json::nlohmann_json
                                               PkgConfig::HTTPLIB
                                               OpenEXR::OpenEXR)  # EXR layouts we never write
target_compile_options(cloudforge_tests PRIVATE ${CLOUDFORGE_WARNINGS})
target_compile_definitions(cloudforge_tests PRIVATE
  CLOUDFORGE_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  CLOUDFORGE_CLI_PATH="$<TARGET_FILE:cloudforge_cli>"
  CLOUDFORGE_RUN_EVENTS_SCHEMA="${PROJECT_SOURCE_DIR}/web/schema/run_events.schema.json"
  CLOUDFORGE_WEB_SOURCE_DIR="${PROJECT_SOURCE_DIR}/web/src")
add_dependencies(cloudforge_tests cloudforge_cli)
gtest_discover_tests(cloudforge_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
