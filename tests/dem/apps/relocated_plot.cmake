# sscm-rve from a relocated copy of the build's bin/ and share/sscm/ (as `cmake --install` lays
# them out, in a folder the build never knew) runs a case and makes its figure: the plot script
# is found beside the executable, not in the source tree. Without the script it still writes
# every output and says in one line why there is no figure. Where python3 cannot import
# matplotlib, that one line is the expected outcome of the first run too.
#   -DEXE=<sscm-rve> -DSHARE=<build>/share/sscm -DCASE=<case.toml> -DWORK=<scratch folder>
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/prefix/bin ${WORK}/prefix/share)
file(COPY ${EXE} DESTINATION ${WORK}/prefix/bin)
file(COPY ${SHARE} DESTINATION ${WORK}/prefix/share)
get_filename_component(name ${EXE} NAME)
set(relocated ${WORK}/prefix/bin/${name})

function(run_case out)
  execute_process(COMMAND ${relocated} run ${CASE} --out ${out} --threads 1 --quiet
    RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${relocated} run ${CASE} exited with ${rc}:\n${err}")
  endif()
  foreach(f curves.csv results.h5 final_particles.h5 summary.json)
    if(NOT EXISTS ${out}/${f})
      message(FATAL_ERROR "${out}/${f} missing")
    endif()
  endforeach()
  string(STRIP "${err}" err)
  set(err "${err}" PARENT_SCOPE)
endfunction()

function(expect_one_line err text)
  string(FIND "${err}" "\n" newline)
  string(FIND "${err}" "${text}" found)
  if(NOT newline EQUAL -1 OR found EQUAL -1)
    message(FATAL_ERROR "expected one line on stderr naming '${text}'; got:\n${err}")
  endif()
endfunction()

run_case(${WORK}/with_script)
if(err MATCHES "cannot import matplotlib")
  expect_one_line("${err}" "cannot import matplotlib")
  message(STATUS "no matplotlib here: ${err}")
elseif(NOT EXISTS ${WORK}/with_script/curves.png)
  message(FATAL_ERROR "no curves.png from the relocated build; stderr:\n${err}")
endif()

file(REMOVE ${WORK}/prefix/share/sscm/plot_run.py)
run_case(${WORK}/without_script)
expect_one_line("${err}" "${WORK}/prefix/share/sscm/plot_run.py not found")
message(STATUS "ok: ${err}")
file(REMOVE_RECURSE ${WORK})
