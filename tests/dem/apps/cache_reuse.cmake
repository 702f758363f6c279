# sscm-rve run with the consolidated-state cache (dem/rve/consolidation_cache.hpp): the first run
# saves one state, the second starts from it, and both give the curves of a run with --no-cache,
# line for line. The second run's summary says it was restored, and counts as computed only the
# particle-steps after the consolidation, so its speed is not inflated by steps it did not take.
# A saved file whose key matches but whose content is spoiled (the RVE state's tag overwritten
# here: the file's checksum no longer matches, so it is refused as damaged) is a cache miss: the
# run says so, consolidates again and gives the same curves.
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
# The spoiled state: the RVE state's tag "SCSMRVE4" (little-endian bytes "4EVRMSCS") inside the
# payload overwritten, the file's own tag and key left intact.
execute_process(COMMAND /usr/bin/python3 -c
  "import sys; p=sys.argv[1]; b=bytearray(open(p,'rb').read()); k=b.find(b'4EVRMSCS'); assert k>0; b[k:k+8]=b'XXXXXXXX'; open(p,'wb').write(b)"
  ${saved} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "could not spoil the saved state ${saved}")
endif()
execute_process(COMMAND ${EXE} run ${CASE} --out ${WORK}/spoiled --threads 1 --no-plot
                RESULT_VARIABLE rc ERROR_VARIABLE err_spoiled OUTPUT_QUIET)
if(NOT rc EQUAL 0 OR NOT err_spoiled MATCHES "unreadable" OR NOT err_spoiled MATCHES "damaged \\(checksum mismatch\\)"
   OR err_spoiled MATCHES "consolidated state from")
  message(FATAL_ERROR "a spoiled cached state should be consolidated again (${rc}):\n${err_spoiled}")
endif()
file(STRINGS ${WORK}/spoiled/curves.csv lines_spoiled REGEX "^[^#]")
if(NOT lines_spoiled STREQUAL lines_first)
  message(FATAL_ERROR "the run after a spoiled cache gives other curves than the first run")
endif()
