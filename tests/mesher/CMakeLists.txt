add_executable(test_mesher test_mesher.cpp)
target_link_libraries(test_mesher PRIVATE mesher_lib common tomlplusplus::tomlplusplus GTest::gtest_main)
target_compile_definitions(test_mesher PRIVATE
  MESHER_EXE="$<TARGET_FILE:mesher>"
  FRAG_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes"
  MESHER_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(test_mesher mesher)
gtest_discover_tests(test_mesher PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 30)

# The XDMF file is read back by an independent reader (meshio, Debian's python3-meshio).
add_test(NAME mesher.xdmf_read_by_meshio
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_xdmf.py $<TARGET_FILE:mesher>
          ${CMAKE_SOURCE_DIR}/scenes/default.toml ${CMAKE_CURRENT_BINARY_DIR}/xdmf_check)
set_tests_properties(mesher.xdmf_read_by_meshio PROPERTIES LABELS "unit")
