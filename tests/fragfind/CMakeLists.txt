# fragfind tests: kernels on hand-built meshes, files, the program whole.
add_executable(test_fragfind test_kernels.cpp test_files.cpp test_exodus.cpp)
target_link_libraries(test_fragfind PRIVATE fragfind_lib GTest::gtest_main tomlplusplus::tomlplusplus)
target_compile_definitions(test_fragfind PRIVATE FRAGFIND_EXE="$<TARGET_FILE:fragfind>"
  FRAGFIND_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(test_fragfind fragfind)
gtest_discover_tests(test_fragfind PROPERTIES LABELS "unit")

# Exodus II from an independent writer (the netCDF4 module; meshio reads it back).
if(TARGET subgrid AND TARGET stats)
add_test(NAME fragfind.exodus_independent_writer
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_exodus_independent.py $<TARGET_FILE:fragfind>
          $<TARGET_FILE:subgrid> $<TARGET_FILE:stats> ${CMAKE_SOURCE_DIR}/scenes/tiny.toml
          ${CMAKE_CURRENT_BINARY_DIR}/exodus_independent)
set_tests_properties(fragfind.exodus_independent_writer PROPERTIES LABELS "unit")
endif()
