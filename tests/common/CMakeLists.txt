add_executable(test_common test_common.cpp)
target_link_libraries(test_common PRIVATE common GTest::gtest_main)
target_compile_definitions(test_common PRIVATE FRAG_DOCS_DIR="${CMAKE_SOURCE_DIR}/docs")
gtest_discover_tests(test_common PROPERTIES LABELS "unit")
# Exact sums (issue #18): linked against common_core alone (no HDF5).
add_executable(test_exact_sum test_exact_sum.cpp)
target_link_libraries(test_exact_sum PRIVATE common_core GTest::gtest_main)
gtest_discover_tests(test_exact_sum PROPERTIES LABELS "unit")
add_executable(test_outputs test_outputs.cpp)
target_link_libraries(test_outputs PRIVATE common GTest::gtest_main)
gtest_add_tests(TARGET test_outputs SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_outputs.cpp TEST_LIST _output_tests)
set_tests_properties(${_output_tests} PROPERTIES LABELS "unit;reliability")
# Hostile inputs (issue #16): non-finite and out-of-range scene keys, options and
# dataset values, scene paths that are not regular files, oversized datasets;
# each refused with exit 3 (or 2 for an option) and a message naming it.
add_test(NAME common.hostile_inputs_refused
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_hostile_inputs.py ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/hostile)
set_tests_properties(common.hostile_inputs_refused PROPERTIES LABELS "unit;reliability" TIMEOUT 600)
# Outputs under concurrency and faults (issue #16): the lock of an output
# against a second run, write errors under a file-size limit and to a full
# stdout, stats' folder committed as a whole when plotting fails.
add_test(NAME common.outputs_under_faults
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_outputs_under_faults.py ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/faults)
set_tests_properties(common.outputs_under_faults PROPERTIES LABELS "unit;reliability" TIMEOUT 600)
# Data integrity (issue #16): single bytes flipped in files the tools wrote
# are refused (Fletcher32 and the v1.10 format's checksums) or change nothing.
add_test(NAME common.byte_flips_detected
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_byte_flips.py ${CMAKE_BINARY_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/flips)
set_tests_properties(common.byte_flips_detected PROPERTIES LABELS "unit;reliability" TIMEOUT 600)
