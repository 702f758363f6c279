# Every tracked C++ file is formatted as the repository's .clang-format says (clang-format 14,
# Debian 12's, installed by .ci/install-deps). Run by CTest as a script:
#   cmake -DSOURCE_DIR=<repository root> -DCLANG_FORMAT=<clang-format> -P format_check.cmake
# It lists the files that clang-format would change and fails; `clang-format -i FILE` fixes one.
# Outside a git checkout (a source archive) it checks every C++ file under the source folders.
cmake_policy(VERSION 3.25)
if(NOT SOURCE_DIR OR NOT CLANG_FORMAT)
  message(FATAL_ERROR "format_check.cmake: pass -DSOURCE_DIR=<root> -DCLANG_FORMAT=<program>")
endif()
find_package(Git QUIET)
set(files "")
if(GIT_FOUND AND EXISTS ${SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} ls-files -- "*.cpp" "*.hpp" "*.h"
                  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE listed RESULT_VARIABLE rc)
  if(rc EQUAL 0)
    string(STRIP "${listed}" listed)
    string(REPLACE "\n" ";" files "${listed}")
  endif()
endif()
if(NOT files)
  file(GLOB_RECURSE files RELATIVE ${SOURCE_DIR}
       ${SOURCE_DIR}/dem/*.[ch]pp ${SOURCE_DIR}/dem/*.h ${SOURCE_DIR}/coupling/*.[ch]pp
       ${SOURCE_DIR}/coupling/*.h ${SOURCE_DIR}/reservoir/*.[ch]pp ${SOURCE_DIR}/tests/*.[ch]pp)
endif()
set(unformatted "")
foreach(f IN LISTS files)
  execute_process(COMMAND ${CLANG_FORMAT} --dry-run -Werror --style=file ${f}
                  WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT rc EQUAL 0)
    list(APPEND unformatted ${f})
  endif()
endforeach()
list(LENGTH files n)
if(unformatted)
  list(LENGTH unformatted bad)
  string(REPLACE ";" "\n  " text "${unformatted}")
  message(FATAL_ERROR "format check: ${bad} of ${n} C++ files differ from .clang-format "
                      "(fix with clang-format -i):\n  ${text}")
endif()
message(STATUS "format check: ${n} C++ files formatted")
