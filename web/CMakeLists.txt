# The dashboard: TypeScript bundled by Vite from the npm lockfile (no CDN at
# run time), built into <build>/web where the server looks by default.
find_program(WE_NPM npm)
we_require(WE_NPM npm "npm (dashboard build)")
if(NOT EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/node_modules/.bin/vite")
  message(FATAL_ERROR "web/node_modules is missing: run scripts/install-deps.sh (npm ci from the lockfile), "
                      "or configure with -DWE_BUILD_WEB=OFF")
endif()

file(GLOB_RECURSE WE_WEB_SOURCES CONFIGURE_DEPENDS
  "${CMAKE_CURRENT_SOURCE_DIR}/src/*" "${CMAKE_CURRENT_SOURCE_DIR}/public/*")
set(WE_WEB_OUT "${CMAKE_BINARY_DIR}/web")
add_custom_command(
  OUTPUT "${WE_WEB_OUT}/index.html"
  COMMAND "${WE_NPM}" run --silent build -- --outDir "${WE_WEB_OUT}" --emptyOutDir
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  DEPENDS ${WE_WEB_SOURCES} index.html package.json package-lock.json vite.config.ts tsconfig.json
  COMMENT "Building the dashboard (vite)"
  VERBATIM)
add_custom_target(web ALL DEPENDS "${WE_WEB_OUT}/index.html")
