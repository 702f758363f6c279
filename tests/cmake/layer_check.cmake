# The layer check (cmake/layers.cmake) on the repository, and on a small tree with planted
# back-edges: the repository passes; each planted include is named, and the check fails.
#   cmake -DSOURCE_DIR=<repository root> -DWORK=<scratch folder> -P layer_check.cmake
execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${SOURCE_DIR} -P ${SOURCE_DIR}/cmake/layers.cmake
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the repository fails its own layer check:\n${err}")
endif()

file(REMOVE_RECURSE ${WORK})
file(WRITE ${WORK}/dem/core/engine_like.hpp "#include \"dem/rve/rve.hpp\"\n#include <vector>\n#include \"dem/common/binary.hpp\"\n")
file(WRITE ${WORK}/coupling/fmi2/glue_like.cpp "#include \"dem/core/engine.hpp\"\n#include \"coupling/schema/point_variables.hpp\"\n")
file(WRITE ${WORK}/dem/packing/spec_like.hpp "#include \"dem/config/sample.hpp\"\n")
file(WRITE ${WORK}/dem/contact/climb.hpp "#include \"../rve/rve.hpp\"\n")
file(WRITE ${WORK}/dem/newlayer/x.cpp "int x;\n")
file(WRITE ${WORK}/reservoir/fine.cpp "#include \"coupling/points/factory.hpp\"\n#include \"dem/io/csv.hpp\"\n")
execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${WORK} -P ${SOURCE_DIR}/cmake/layers.cmake
                RESULT_VARIABLE rc ERROR_VARIABLE err)
string(REGEX REPLACE "[ \n]+" " " err "${err}")  # CMake wraps long messages
if(rc EQUAL 0)
  message(FATAL_ERROR "the layer check passed a tree with back-edges")
endif()
foreach(expected
    "5 include(s) break"
    "dem/core/engine_like.hpp: include \"dem/rve/rve.hpp\" of layer dem/rve, which layer dem/core may not use"
    "coupling/fmi2/glue_like.cpp: include \"dem/core/engine.hpp\" of layer dem/core, which layer coupling/fmi2 may not use"
    "dem/packing/spec_like.hpp: include \"dem/config/sample.hpp\" of layer dem/config, which layer dem/packing may not use"
    "dem/contact/climb.hpp: include \"../rve/rve.hpp\" climbs with '..'"
    "dem/newlayer/x.cpp: in no layer")
  string(FIND "${err}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the layer check does not say: ${expected}\nit said: ${err}")
  endif()
endforeach()
