# stats: distributions, fits, reference data and plots of fragments.h5 / debris.h5.
add_library(stats_lib STATIC
  src/distribution.cpp
  src/fits.cpp
  src/spray.cpp
  src/inputs.cpp
  src/reference.cpp
  src/analysis.cpp
  src/write.cpp
)
target_include_directories(stats_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(stats_lib PUBLIC common PRIVATE subgrid_lib)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(stats main.cpp)
  target_link_libraries(stats PRIVATE stats_lib CLI11::CLI11)
endif()

# Benchmark of the kernels on a large population (prints times).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_stats.cpp)
  add_executable(bench_stats bench_stats.cpp)
  target_link_libraries(bench_stats PRIVATE stats_lib)
endif()
