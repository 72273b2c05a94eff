add_executable(test_common test_common.cpp)
target_link_libraries(test_common PRIVATE common GTest::gtest_main)
target_compile_definitions(test_common PRIVATE FRAG_DOCS_DIR="${CMAKE_SOURCE_DIR}/docs")
gtest_discover_tests(test_common PROPERTIES LABELS "unit")
