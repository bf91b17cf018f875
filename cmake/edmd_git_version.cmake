# Script mode (cmake -P), run at every build: writes OUT from IN with EDMD_GIT_VERSION set to
# `git describe --always --dirty --tags` of SOURCE_DIR, touching OUT only when the text changes.
# At build time, not configure time: a commit or an edit followed by `cmake --build` alone must
# not leave the previous version in the output files (and a build without a change recompiles
# nothing).
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${SOURCE_DIR}
  OUTPUT_VARIABLE EDMD_GIT_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT EDMD_GIT_VERSION)
  set(EDMD_GIT_VERSION "unknown")
endif()
configure_file(${IN} ${OUT}.tmp @ONLY)
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUT}.tmp)
