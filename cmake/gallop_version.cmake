# Run at build time (cmake -P): writes OUT with the gallop version, `git describe
# --always --dirty` of SOURCE_DIR, or PROJECT_VERSION when git or .git is absent (a
# tarball). configure_file rewrites OUT only when the text changes, so an unchanged
# version recompiles nothing.
set(version "${PROJECT_VERSION}")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" describe --always --dirty
                  OUTPUT_VARIABLE described OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE status ERROR_QUIET)
  if(status EQUAL 0 AND NOT described STREQUAL "")
    set(version "${described}")
  endif()
endif()
set(GALLOP_VERSION_TEXT "${version}")
if(NOT TEMPLATE)
  set(TEMPLATE "${SOURCE_DIR}/src/cli/version.cpp.in")
endif()
configure_file("${TEMPLATE}" "${OUT}" @ONLY)
