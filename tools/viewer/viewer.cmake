# The script of the page `wavefit view` writes: tools/viewer/src with three.js, bundled by
# esbuild (npm packages pinned by tools/viewer/package-lock.json, installed by `npm ci` when the
# lock changes) into a C++ source compiled into the wavefit program. Without Node.js and npm the
# program is built without it and `wavefit view` says so.
find_program(WAVEFIT_NODE NAMES node nodejs)
find_program(WAVEFIT_NPM NAMES npm)
set(WAVEFIT_VIEWER_DIR ${CMAKE_CURRENT_LIST_DIR})
if(WAVEFIT_NODE AND WAVEFIT_NPM)
  set(WAVEFIT_VIEWER_MODULES ${WAVEFIT_VIEWER_DIR}/node_modules/.package-lock.json)
  add_custom_command(OUTPUT ${WAVEFIT_VIEWER_MODULES}
    COMMAND ${WAVEFIT_NPM} ci --no-audit --no-fund --loglevel=error
    WORKING_DIRECTORY ${WAVEFIT_VIEWER_DIR}
    DEPENDS ${WAVEFIT_VIEWER_DIR}/package.json ${WAVEFIT_VIEWER_DIR}/package-lock.json
    COMMENT "npm ci in tools/viewer (three.js and esbuild at the versions of package-lock.json)")
  file(GLOB WAVEFIT_VIEWER_SOURCES CONFIGURE_DEPENDS ${WAVEFIT_VIEWER_DIR}/src/*.js)
  set(WAVEFIT_VIEWER_SCRIPT_CC ${CMAKE_CURRENT_BINARY_DIR}/viewer_script.cc)
  set(WAVEFIT_VIEWER_SCRIPT_JS ${CMAKE_CURRENT_BINARY_DIR}/viewer_script.js)
  add_custom_command(OUTPUT ${WAVEFIT_VIEWER_SCRIPT_CC} ${WAVEFIT_VIEWER_SCRIPT_JS}
    COMMAND ${WAVEFIT_NODE} ${WAVEFIT_VIEWER_DIR}/build.mjs ${WAVEFIT_VIEWER_SCRIPT_CC} ${WAVEFIT_VIEWER_SCRIPT_JS}
    DEPENDS ${WAVEFIT_VIEWER_MODULES} ${WAVEFIT_VIEWER_DIR}/build.mjs ${WAVEFIT_VIEWER_SOURCES}
    COMMENT "Bundling the viewer's script (esbuild)")
  target_sources(wavefit_cli PRIVATE ${WAVEFIT_VIEWER_SCRIPT_CC})
  target_compile_definitions(wavefit_cli PRIVATE WAVEFIT_VIEWER_SCRIPT)
  set(WAVEFIT_HAVE_VIEWER ON CACHE INTERNAL "wavefit view has its script")
else()
  message(WARNING "Node.js and npm not found: wavefit is built without the viewer's script "
                  "(`wavefit view` will refuse to run); tools/setup.sh installs them")
  set(WAVEFIT_HAVE_VIEWER OFF CACHE INTERNAL "wavefit view has its script")
endif()
