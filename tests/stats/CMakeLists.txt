# Tests of stats: kernels (exact counts, fits on drawn samples, mirroring,
# pile-up) and the program end to end (plots, files, ensembles, errors).
add_executable(test_stats
  test_distribution.cpp
  test_fits.cpp
  test_reference.cpp
  test_program.cpp
)
target_link_libraries(test_stats PRIVATE stats_lib GSL::gsl GTest::gtest_main)
target_compile_definitions(test_stats PRIVATE STATS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  STATS_EXE="$<TARGET_FILE:stats>")
add_dependencies(test_stats stats)
gtest_discover_tests(test_stats PROPERTIES LABELS "unit")
