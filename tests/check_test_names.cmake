# Fails when a Catch2 test name holds a semicolon: catch_discover_tests would cut it into two ctest
# entries whose filters match no test, and both would pass without running anything.
execute_process(COMMAND ${TESTS} --list-test-names-only OUTPUT_VARIABLE names RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 AND "${names}" STREQUAL "")
  message(FATAL_ERROR "${TESTS} --list-test-names-only failed (${rc})")
endif()
string(FIND "${names}" ";" at)
if(NOT at EQUAL -1)
  string(SUBSTRING "${names}" 0 ${at} before)
  string(REGEX REPLACE ".*\n" "" line_start "${before}")
  message(FATAL_ERROR "a test name contains ';' (ctest splits it and runs nothing): ${line_start};...")
endif()
