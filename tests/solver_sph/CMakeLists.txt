# Tests of the SPH particles (solver/sph).
add_executable(test_solver_sph
  util.cpp
  test_kernel_neighbours.cpp
  test_sod.cpp
  test_collision.cpp
  test_tensile.cpp
  test_contact.cpp
  test_axi_ring.cpp
  test_energy.cpp)
target_link_libraries(test_solver_sph PRIVATE solver_sph GTest::gtest_main tomlplusplus::tomlplusplus)
target_compile_definitions(test_solver_sph PRIVATE SOLVER_SPH_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
# Passive OpenMP waiting: the tests share two cores with other test processes.
gtest_discover_tests(test_solver_sph PROPERTIES LABELS "unit" ENVIRONMENT "OMP_WAIT_POLICY=passive")
