file(GLOB CLOUDFORGE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(cloudforge_cli ${CLOUDFORGE_CLI_SOURCES})
set_target_properties(cloudforge_cli PROPERTIES OUTPUT_NAME cloudforge
                                                RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(cloudforge_cli PRIVATE cloudforge::cloudforge cloudforge::viewer CLI11::CLI11
                                             nlohmann_json::nlohmann_json)
target_compile_options(cloudforge_cli PRIVATE ${CLOUDFORGE_WARNINGS})
