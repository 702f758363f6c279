# Runs the column case with one rank and with `MPIEXEC -np 2`, then requires compaction_log.csv
# and time_series.csv to be identical apart from their comment lines (the points' answers do not
# depend on the rank count, and the default linear solve is a direct one on every rank). SET, when
# given, is one KEY=VALUE override for both runs (--set).
set(ENV{OMPI_ALLOW_RUN_AS_ROOT} 1)
set(ENV{OMPI_ALLOW_RUN_AS_ROOT_CONFIRM} 1)
set(extra)
if(SET)
  set(extra --set ${SET})
endif()
execute_process(COMMAND ${EXE} ${CASE} ${extra} --out ${OUT}/np1 --quiet --no-plot RESULT_VARIABLE rc1)
execute_process(COMMAND ${MPIEXEC} --oversubscribe -np 2 ${EXE} ${CASE} ${extra} --out ${OUT}/np2 --quiet --no-plot
                RESULT_VARIABLE rc2)
if(NOT rc1 EQUAL 0 OR NOT rc2 EQUAL 0)
  message(FATAL_ERROR "runs failed: one rank ${rc1}, two ranks ${rc2}")
endif()
foreach(f compaction_log.csv time_series.csv)
  file(STRINGS ${OUT}/np1/${f} a REGEX "^[^#]")
  file(STRINGS ${OUT}/np2/${f} b REGEX "^[^#]")
  if(NOT a STREQUAL b)
    message(FATAL_ERROR "${f} differs between one and two ranks")
  endif()
endforeach()
file(READ ${OUT}/np2/summary.json s)
string(JSON ranks ERROR_VARIABLE json_error GET "${s}" ranks)
if(json_error OR NOT ranks EQUAL 2)
  message(FATAL_ERROR "the two-rank run did not run on two ranks (${json_error}):\n${s}")
endif()
message(STATUS "one and two ranks give the same compaction log")
