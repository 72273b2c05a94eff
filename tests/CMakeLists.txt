# One folder of tests per library; each has its own CMakeLists.txt.
# Labels: every test is "unit" or "verification"; long runs are "validation"
# and are excluded from the default CI run (ctest -LE validation).
include(GoogleTest)
file(GLOB _test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d ${_test_dirs})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
