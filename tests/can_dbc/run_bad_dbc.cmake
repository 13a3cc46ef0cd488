# ctest driver: hlad-dbcgen on a malformed DBC must exit non-zero and print "<file>:<line>: ..."
# containing the expected text. -DTOOL= -DDBC= -DLINE= -DEXPECT= -DOUT=
execute_process(
  COMMAND ${TOOL} ${DBC} --header ${OUT}/bad.hpp --source ${OUT}/bad.cpp
  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(rc EQUAL 0)
  message(FATAL_ERROR "hlad-dbcgen accepted ${DBC} (exit 0); expected: ${EXPECT}")
endif()
if(EXISTS ${OUT}/bad.hpp)
  message(FATAL_ERROR "hlad-dbcgen wrote ${OUT}/bad.hpp for a malformed DBC")
endif()
string(FIND "${err}" "${DBC}:${LINE}: " at_line)
string(FIND "${err}" "${EXPECT}" at_text)
if(at_line EQUAL -1 OR at_text EQUAL -1)
  message(FATAL_ERROR "wrong diagnostic for ${DBC}\n  got:  ${err}\n  want: ${DBC}:${LINE}: ...${EXPECT}...")
endif()
message(STATUS "ok (exit ${rc}): ${err}")
