# Runs `EXE [SUBCOMMAND] CASE --out OUT --quiet [EXTRA]` and passes only if it exits non-zero and
# prints exactly one line on stderr that names the offending key (the expected key is on the
# case's first line as "# expect: <text>"). SUBCOMMAND defaults to `pack` (sscm-rve); pass
# -DSUBCOMMAND= for a program without one (sscm-column), and -DEXTRA=... for more arguments.
if(NOT DEFINED SUBCOMMAND)
  set(SUBCOMMAND pack)
endif()
file(STRINGS ${CASE} first LIMIT_COUNT 1)
string(REGEX REPLACE "^# expect: " "" expected "${first}")
execute_process(COMMAND ${EXE} ${SUBCOMMAND} ${CASE} --out ${OUT} --quiet ${EXTRA}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "expected a non-zero exit for ${CASE}; got 0")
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
