# Tests of the app module.

# `tetdrill drill` end to end (issue 3): a CMake script driving the built CLI; needs no display.
add_test(NAME cli_drill
  COMMAND ${CMAKE_COMMAND} -DTETDRILL=$<TARGET_FILE:tetdrill>
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_drill_out
          -P ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_drill.cmake)
set_tests_properties(cli_drill PROPERTIES LABELS app TIMEOUT 120)
