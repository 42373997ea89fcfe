# Writes OUT (a header defining QUADTRACK_VERSION) at build time: the project
# version (project(VERSION) in CMakeLists.txt, which the Debian package carries
# too) and, in a git checkout, what `git describe` says ("0.1.0 (git 1b61ca9)").
# Touches OUT only when the text changed.
set(version "${PROJECT_VERSION}")
set(described "")
if(EXISTS "${SRC}/.git")  # not a parent repository's history around an unpacked source
  execute_process(COMMAND git describe --always --dirty --tags
                  WORKING_DIRECTORY "${SRC}" OUTPUT_VARIABLE described
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(described)
  string(APPEND version " (git ${described})")
endif()
set(content "#pragma once\n#define QUADTRACK_VERSION \"${version}\"\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL content)
  file(WRITE "${OUT}" "${content}")
endif()
