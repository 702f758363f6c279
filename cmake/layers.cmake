# The layers of sscm and what each may include; the build enforces them.
#
# Every source file under dem/, coupling/ and reservoir/ belongs to the layer of the longest
# folder below that holds it; a quoted #include of a project header belongs to the header's layer.
# A file may include headers of its own layer and of the layers listed for it, nothing else, and
# no include may climb with "..". The libraries follow the same graph (dem/CMakeLists.txt,
# coupling/, reservoir/), so a back-edge also fails to link; this check catches the header-only
# ones (templates, inline functions) that linking cannot see.
#
# Run as a script by the build (target sscm_layer_check, part of ALL):
#   cmake -DSOURCE_DIR=<repository root> [-DSTAMP=<file>] -P cmake/layers.cmake
# It prints one line per offending include (file: include "x" of layer A, which layer B may
# not use) and fails; tests/CMakeLists.txt checks that it does on a planted back-edge.

# Layer, then the layers it may include (lower ones, direct and indirect, written out).
set(SSCM_LAYERS
  "dem/common|"
  "dem/io|dem/common"
  "dem/core|dem/common"
  "dem/contact|dem/core dem/common"
  "dem/packing|dem/contact dem/core dem/common"
  "dem/rve|dem/packing dem/contact dem/core dem/io dem/common"
  "dem/config|dem/rve dem/packing dem/contact dem/core dem/io dem/common"
  "dem/bench|dem/contact dem/core dem/common"
  "dem/apps|dem/bench dem/config dem/rve dem/packing dem/contact dem/core dem/io dem/common"
  # FMI: the schema and the glue know nothing of the DEM but its common library.
  "coupling/schema|"
  "coupling/fmi2|coupling/schema dem/common"
  "coupling/surrogates|coupling/fmi2 coupling/schema dem/common"
  "coupling/importer|coupling/fmi2 coupling/schema dem/common"
  "coupling|coupling/schema dem/common"
  "coupling/rve_fmu|coupling coupling/fmi2 coupling/schema dem/config dem/rve dem/packing dem/contact dem/core dem/io dem/common"
  "coupling/points|coupling coupling/importer coupling/surrogates coupling/rve_fmu coupling/fmi2 coupling/schema dem/io dem/common"
  "coupling/apps|coupling/points coupling coupling/importer coupling/surrogates coupling/schema dem/io dem/common"
  # The column knows material points only through the point factory and the MaterialPoint interface;
  # dem/io for its outputs (CSV, HDF5, JSON) and the case reader.
  "reservoir|coupling/points coupling coupling/schema dem/io dem/common"
  "reservoir/apps|reservoir coupling/points coupling coupling/schema dem/io dem/common"
)

if(NOT CMAKE_SCRIPT_MODE_FILE)
  return()  # included for the list only
endif()
cmake_policy(VERSION 3.25)
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "layers.cmake: pass -DSOURCE_DIR=<repository root>")
endif()

# The layer names, longest first, so that "coupling/points" wins over "coupling".
set(names "")
foreach(entry IN LISTS SSCM_LAYERS)
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 name)
  list(APPEND names ${name})
  list(LENGTH parts n)
  set(allowed_${name} "")
  if(n GREATER 1)
    list(GET parts 1 allowed)
    string(REPLACE " " ";" allowed "${allowed}")
    set(allowed_${name} ${allowed})
  endif()
endforeach()
set(by_length "")
foreach(name IN LISTS names)
  string(LENGTH "${name}" len)
  math(EXPR key "1000 - ${len}")
  list(APPEND by_length "${key}|${name}")
endforeach()
list(SORT by_length)
set(ordered "")
foreach(item IN LISTS by_length)
  string(REGEX REPLACE "^[0-9]+\\|" "" name "${item}")
  list(APPEND ordered ${name})
endforeach()

# layer_of(<path relative to the root> <out>): the longest layer folder holding the path, or "".
function(layer_of path out)
  foreach(name IN LISTS ordered)
    string(LENGTH "${name}/" len)
    string(SUBSTRING "${path}" 0 ${len} head)
    if(head STREQUAL "${name}/")
      set(${out} ${name} PARENT_SCOPE)
      return()
    endif()
  endforeach()
  set(${out} "" PARENT_SCOPE)
endfunction()

file(GLOB_RECURSE sources RELATIVE ${SOURCE_DIR}
  ${SOURCE_DIR}/dem/*.hpp ${SOURCE_DIR}/dem/*.cpp ${SOURCE_DIR}/dem/*.h
  ${SOURCE_DIR}/coupling/*.hpp ${SOURCE_DIR}/coupling/*.cpp ${SOURCE_DIR}/coupling/*.h
  ${SOURCE_DIR}/reservoir/*.hpp ${SOURCE_DIR}/reservoir/*.cpp ${SOURCE_DIR}/reservoir/*.h)
set(problems "")
foreach(src IN LISTS sources)
  layer_of("${src}" from)
  if(from STREQUAL "")
    list(APPEND problems "${src}: in no layer (add its folder to cmake/layers.cmake)")
    continue()
  endif()
  file(STRINGS ${SOURCE_DIR}/${src} lines REGEX "^[ \t]*#[ \t]*include[ \t]*\"")
  foreach(line IN LISTS lines)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*\"([^\"]*)\".*$" "\\1" inc "${line}")
    if(inc MATCHES "(^|/)\\.\\.(/|$)")
      list(APPEND problems "${src}: include \"${inc}\" climbs with '..' (name it from the repository root)")
      continue()
    endif()
    layer_of("${inc}" to)
    if(to STREQUAL "" OR to STREQUAL from)
      continue()  # system or generated header, a file beside this one, or its own layer
    endif()
    list(FIND allowed_${from} ${to} found)
    if(found EQUAL -1)
      list(APPEND problems "${src}: include \"${inc}\" of layer ${to}, which layer ${from} may not use")
    endif()
  endforeach()
endforeach()

if(problems)
  list(LENGTH problems n)
  string(REPLACE ";" "\n" text "${problems}")
  message(FATAL_ERROR "layer check: ${n} include(s) break the layers of cmake/layers.cmake:\n${text}")
endif()
if(STAMP)
  file(WRITE ${STAMP} "layers ok\n")
endif()
