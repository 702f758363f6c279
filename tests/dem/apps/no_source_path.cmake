# Passes only if none of the binaries FILES (a ;-list) holds the source folder SOURCE_DIR or the
# build folder BUILD_DIR as a string: an app or FMU finds its data beside itself
# (dem/io/plot_script.hpp) and __FILE__ is relative (-fmacro-prefix-map), so a build runs the
# same when it is installed or moved. (Test programs may name the source tree: their data.)
set(found "")
foreach(folder ${SOURCE_DIR} ${BUILD_DIR})
  string(REGEX REPLACE "([][+.*()^$?|\\\\])" "\\\\\\1" pattern "${folder}")
  foreach(binary ${FILES})
    file(STRINGS ${binary} hits REGEX "${pattern}")
    if(hits)
      string(APPEND found "\n${binary}: ${hits}")
    endif()
  endforeach()
endforeach()
if(found)
  message(FATAL_ERROR "source or build folder compiled into a binary:${found}")
endif()
message(STATUS "ok: no source or build path in ${FILES}")
