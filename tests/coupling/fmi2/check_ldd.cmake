# cmake -DSO=<shared object> -P check_ldd.cmake
# Passes when ldd resolves every dependency of the shared object (FMI_NOTES.md item 10).
cmake_minimum_required(VERSION 3.25)
execute_process(COMMAND ldd ${SO} OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
message(STATUS "${out}")
if(NOT rc EQUAL 0 OR out MATCHES "not found")
  message(FATAL_ERROR "unresolved dependencies of ${SO}: ${out} ${err}")
endif()
