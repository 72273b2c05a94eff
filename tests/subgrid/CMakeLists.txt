# Tests of subgrid: kernels (Grady size, power-law fit and sampler, split,
# velocities, aspect fit, pile-up) and the whole computation and file.
file(GLOB _subgrid_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_subgrid ${_subgrid_test_sources})
target_link_libraries(test_subgrid PRIVATE subgrid_lib GTest::gtest_main)
target_compile_definitions(test_subgrid PRIVATE SUBGRID_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(test_subgrid PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
if(TARGET subgrid)
  add_dependencies(test_subgrid subgrid)
  target_compile_definitions(test_subgrid PRIVATE SUBGRID_EXE="$<TARGET_FILE:subgrid>")
endif()
