# Tests of the solver: element math, patch tests, wave and shock speeds, Sod,
# detonation, determinism and restart. Meshes are structured boxes built in
# the tests (solver_test_util.h); reference values in data/*.toml.
file(GLOB SOLVER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_solver ${SOLVER_TEST_SOURCES})
target_link_libraries(test_solver PRIVATE solver_lib GTest::gtest_main tomlplusplus::tomlplusplus)
target_compile_definitions(test_solver PRIVATE SOLVER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(test_solver TEST_PREFIX "solver." PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
