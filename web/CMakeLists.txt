# The browser front end: `npm ci` into the build folder (never into the source tree, so several
# build folders do not race), esbuild bundles web/src into ${CLOUDFORGE_WEB_DIST}; the browser tests
# (playwright-core driving Debian's chromium) are registered with CTest.
find_program(NPM_PROGRAM npm)
find_program(NODE_PROGRAM node)
if(NOT NPM_PROGRAM OR NOT NODE_PROGRAM)
  message(WARNING "node/npm not found: the browser front end is not built (run scripts/setup.sh)")
  return()
endif()

set(web_deps ${PROJECT_BINARY_DIR}/web/deps)
set(npm_stamp ${web_deps}/npm-ci.stamp)
add_custom_command(
  OUTPUT ${npm_stamp}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${web_deps}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json
          ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json ${web_deps}
  COMMAND ${NPM_PROGRAM} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${npm_stamp}
  WORKING_DIRECTORY ${web_deps}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "npm ci: three.js, esbuild, playwright-core, eslint, prettier")

file(GLOB web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
add_custom_command(
  OUTPUT ${CLOUDFORGE_WEB_DIST}/app.js ${CLOUDFORGE_WEB_DIST}/index.html
         ${CLOUDFORGE_WEB_DIST}/schema/run_events.schema.json
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${web_deps}/node_modules
          ${NODE_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/build.cjs ${CLOUDFORGE_WEB_DIST}
  DEPENDS ${npm_stamp} ${web_sources} ${CMAKE_CURRENT_SOURCE_DIR}/build.cjs
          ${CMAKE_CURRENT_SOURCE_DIR}/schema/run_events.schema.json
  COMMENT "esbuild: bundling the front end")
add_custom_target(cloudforge_web ALL DEPENDS ${CLOUDFORGE_WEB_DIST}/app.js)
add_dependencies(cloudforge_cli cloudforge_web)
# The whole bundle (app.js, its source map, index.html, style.css), where the installed CLI looks
# (src/viewer/CMakeLists.txt passes the path relative to bin/).
install(DIRECTORY ${CLOUDFORGE_WEB_DIST}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cloudforge/web)

if(CLOUDFORGE_BUILD_TESTS)
  # Exit code 77: chromium is not installed (the only reason these tests skip).
  set(browser_artifacts ${PROJECT_BINARY_DIR}/browser-artifacts)
  foreach(name viewer labels monitor editor scan_to_model mesh_stream)
    add_test(NAME browser.${name}
             COMMAND ${NODE_PROGRAM} ${CMAKE_CURRENT_SOURCE_DIR}/tests/${name}.test.cjs
                     --cli $<TARGET_FILE:cloudforge_cli> --artifacts ${browser_artifacts}/${name})
    set_tests_properties(browser.${name} PROPERTIES
      ENVIRONMENT "NODE_PATH=${web_deps}/node_modules;CLOUDFORGE_WEB_DIR=${CLOUDFORGE_WEB_DIST}"
      SKIP_RETURN_CODE 77 TIMEOUT 400 RESOURCE_LOCK browser)
  endforeach()
endif()
