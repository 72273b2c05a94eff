# One folder of tests per library; each has its own CMakeLists.txt.
# Labels: every test is "unit" or "verification"; long runs are "validation"
# and are excluded from the default CI run (ctest -LE validation).
include(GoogleTest)
file(GLOB _test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(d ${_test_dirs})
  get_filename_component(name ${d} NAME)
  set(wanted FALSE)
  if(name STREQUAL "common" OR name STREQUAL "pipelines" OR name STREQUAL "docs")
    set(wanted TRUE)
  endif()
  foreach(tool ${FRAG_TOOLS})
    if(name MATCHES "^${tool}")
      set(wanted TRUE)
    endif()
  endforeach()
  if(wanted AND IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()

# Every executable (tools, benchmarks, checks) answers --help and --version (issue #17).
set(_cli_programs)
set(_cli_optional)
foreach(t mesher solver fragfind subgrid stats bench_mesher bench_solver bench_solver_materials bench_sph
          bench_fragfind bench_subgrid bench_stats bench_stream bench_flops bench_partition check_axi_sector
          check_fracture_run check_gurney check_ring_fragments)
  if(TARGET ${t})
    list(APPEND _cli_programs $<TARGET_FILE:${t}>)
  else()
    list(APPEND _cli_optional ${t})
  endif()
endforeach()
add_test(NAME cli.EveryExecutableAnswersHelpAndVersion
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_help_version.sh ${CMAKE_SOURCE_DIR} ${_cli_programs})
string(REPLACE ";" " " _cli_optional "${_cli_optional}")
set_tests_properties(cli.EveryExecutableAnswersHelpAndVersion PROPERTIES LABELS "unit" TIMEOUT 120
                     ENVIRONMENT "ALLOW_ABSENT=${_cli_optional}")
