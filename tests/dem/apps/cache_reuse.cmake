# sscm-rve run with the consolidated-state cache (dem/rve/consolidation_cache.hpp): the first run
# saves one state, the second starts from it, and both give the curves of a run with --no-cache,
# line for line. The second run's summary says it was restored, and counts as computed only the
# particle-steps after the consolidation, so its speed is not inflated by steps it did not take.
#   cmake -DEXE=<sscm-rve> -DCASE=<case.toml> -DWORK=<scratch folder> -P cache_reuse.cmake
file(REMOVE_RECURSE ${WORK})
set(ENV{SSCM_RVE_CACHE_DIR} ${WORK}/cache)
foreach(run first second)
  execute_process(COMMAND ${EXE} run ${CASE} --out ${WORK}/${run} --threads 1 --no-plot
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${run} run failed (${rc}): ${err}")
  endif()
  set(err_${run} "${err}")
endforeach()
execute_process(COMMAND ${EXE} run ${CASE} --out ${WORK}/uncached --threads 1 --no-plot --no-cache --quiet
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "--no-cache run failed (${rc})")
endif()
file(GLOB saved ${WORK}/cache/consolidated_run_*.bin)
list(LENGTH saved n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "expected one saved state in ${WORK}/cache; got ${n}")
endif()
if(err_first MATCHES "consolidated state from" OR NOT err_second MATCHES "consolidated state from")
  message(FATAL_ERROR "the first run should consolidate and the second start from the cache:\n${err_first}\n${err_second}")
endif()
foreach(run first second uncached)
  file(STRINGS ${WORK}/${run}/curves.csv lines_${run} REGEX "^[^#]")
endforeach()
foreach(run second uncached)
  if(NOT lines_${run} STREQUAL lines_first)
    message(FATAL_ERROR "the ${run} run's curves differ from the first run's")
  endif()
endforeach()
# summary.json: the restored run's path is the same length, but it computed only the part after
# the consolidation.
foreach(run first second uncached)
  file(READ ${WORK}/${run}/summary.json summary_${run})
  string(JSON cached_${run} GET "${summary_${run}}" consolidation_from_cache)
  string(JSON total_${run} GET "${summary_${run}}" particle_steps)
  string(JSON computed_${run} GET "${summary_${run}}" particle_steps_computed)
endforeach()
if(cached_first OR NOT cached_second OR cached_uncached)
  message(FATAL_ERROR "consolidation_from_cache: first ${cached_first}, second ${cached_second}, uncached ${cached_uncached}")
endif()
if(NOT computed_first EQUAL total_first OR NOT total_second EQUAL total_first OR NOT computed_second LESS total_second
   OR NOT computed_second GREATER 0)
  message(FATAL_ERROR "particle-steps (total / computed): first ${total_first} / ${computed_first}, "
                      "second ${total_second} / ${computed_second}")
endif()
