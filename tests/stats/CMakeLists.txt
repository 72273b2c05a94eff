# Tests of stats: kernels (exact counts, fits on drawn samples, mirroring,
# pile-up) and the program (plots, files, errors).
add_executable(test_stats
  test_distribution.cpp
  test_fits.cpp
)
target_link_libraries(test_stats PRIVATE stats_lib GSL::gsl GTest::gtest_main)
target_compile_definitions(test_stats PRIVATE STATS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(test_stats PROPERTIES LABELS "unit")
