# Runs `EXE CASE --out OUT --quiet --no-plot`; passes only if it exits 1 with exactly one line on
# stderr naming the text on the case's first line ("# expect: <text>").
file(STRINGS ${CASE} first LIMIT_COUNT 1)
string(REGEX REPLACE "^# expect: " "" expected "${first}")
execute_process(COMMAND ${EXE} ${CASE} --out ${OUT} --quiet --no-plot
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "expected exit status 1 for ${CASE}; got ${rc}\n${err}")
endif()
string(STRIP "${err}" err)
string(FIND "${err}" "\n" newline)
if(NOT newline EQUAL -1)
  message(FATAL_ERROR "expected one line on stderr; got:\n${err}")
endif()
string(FIND "${err}" "${expected}" found)
if(found EQUAL -1)
  message(FATAL_ERROR "stderr does not name '${expected}':\n${err}")
endif()
message(STATUS "ok: ${err}")
