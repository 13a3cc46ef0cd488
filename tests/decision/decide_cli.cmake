# Runs `hlad-sim decide` with ARGS (|-separated) and checks the exit code (EXPECT_RC) and that stdout
# (EXPECT_OUT) or stderr (EXPECT_ERR) matches a regular expression.
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${SIM} decide ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL EXPECT_RC)
  message(FATAL_ERROR "exit ${rc}, expected ${EXPECT_RC}\nstdout: ${out}\nstderr: ${err}")
endif()
if(DEFINED EXPECT_OUT AND NOT out MATCHES "${EXPECT_OUT}")
  message(FATAL_ERROR "stdout '${out}' does not match '${EXPECT_OUT}'")
endif()
if(DEFINED EXPECT_ERR AND NOT err MATCHES "${EXPECT_ERR}")
  message(FATAL_ERROR "stderr '${err}' does not match '${EXPECT_ERR}'")
endif()
message(STATUS "ok: ${out}${err}")
