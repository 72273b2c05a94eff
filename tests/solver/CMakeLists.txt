# Tests of the solver: element math, patch tests, wave and shock speeds, Sod,
# detonation, determinism and restart. Meshes are structured boxes built in
# the tests (solver_test_util.h); reference values in data/*.toml.
file(GLOB SOLVER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(test_solver ${SOLVER_TEST_SOURCES})
target_link_libraries(test_solver PRIVATE solver_lib GTest::gtest_main tomlplusplus::tomlplusplus)
target_compile_definitions(test_solver PRIVATE SOLVER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(test_solver TEST_PREFIX "solver." PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)

# Gurney check on a cylinder sector meshed by the mesher (when it is built):
# mesher -> solver -> check_gurney against data/gurney.toml.
add_executable(check_gurney check_gurney.cpp)
target_link_libraries(check_gurney PRIVATE common tomlplusplus::tomlplusplus)
if(TARGET mesher AND TARGET solver)
  set(_g ${CMAKE_CURRENT_BINARY_DIR}/gurney)
  add_test(NAME solver.GurneySector
           COMMAND sh -c "mkdir -p ${_g} && $<TARGET_FILE:mesher> ${CMAKE_CURRENT_SOURCE_DIR}/data/gurney_sector_scene.toml -o ${_g}/mesh.h5 --force --quiet && $<TARGET_FILE:solver> ${_g}/mesh.h5 -o ${_g}/run.h5 --force --quiet && $<TARGET_FILE:check_gurney> ${_g}/run.h5 ${CMAKE_CURRENT_SOURCE_DIR}/data/gurney.toml")
  set_tests_properties(solver.GurneySector PROPERTIES LABELS "verification" TIMEOUT 300)
endif()
