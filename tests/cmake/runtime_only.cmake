# A surrogate FMU's binary needs nothing but the C and C++ runtime (the FMI glue and the
# surrogates do not depend on the DEM): every NEEDED entry of SO is one of them.
#   cmake -DREADELF=<readelf> -DSO=<shared object> -P runtime_only.cmake
execute_process(COMMAND ${READELF} -d ${SO} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "readelf -d ${SO} failed: ${err}")
endif()
string(REGEX MATCHALL "Shared library: \\[[^]]+\\]" needed "${out}")
if(NOT needed)
  message(FATAL_ERROR "${SO}: no NEEDED entries read (readelf output:\n${out})")
endif()
foreach(entry IN LISTS needed)
  string(REGEX REPLACE "Shared library: \\[([^]]+)\\]" "\\1" lib "${entry}")
  if(NOT lib MATCHES "^(libstdc\\+\\+|libm|libgcc_s|libc)\\.so\\.[0-9]+$")
    message(FATAL_ERROR "${SO} needs ${lib}; a surrogate FMU may need only libstdc++, libm, libgcc_s and libc")
  endif()
endforeach()
