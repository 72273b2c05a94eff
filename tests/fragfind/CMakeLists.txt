# fragfind tests: kernels on hand-built meshes, files, the program whole.
add_executable(test_fragfind test_kernels.cpp test_files.cpp)
target_link_libraries(test_fragfind PRIVATE fragfind_lib GTest::gtest_main tomlplusplus::tomlplusplus)
target_compile_definitions(test_fragfind PRIVATE FRAGFIND_EXE="$<TARGET_FILE:fragfind>"
  FRAGFIND_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(test_fragfind fragfind)
gtest_discover_tests(test_fragfind PROPERTIES LABELS "unit")
