# subgrid: Grady power-law subdivision of the SPH particles (paper section 2.3).
# subgrid_lib holds the kernels (Grady size, power-law fit and sampler, split of
# a parent, aspect fit, pile-up measure) and the whole computation over a
# fragments file; the executable is a thin main. stats links subgrid_lib for
# the power-law fit and the pile-up measure (include "subgrid/pileup.h").
add_library(subgrid_lib STATIC
  src/grady.cpp
  src/powerlaw.cpp
  src/split.cpp
  src/aspect.cpp
  src/subgrid.cpp
  src/params.cpp)
target_include_directories(subgrid_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(subgrid_lib PUBLIC common Eigen3::Eigen GSL::gsl OpenMP::OpenMP_CXX)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(subgrid main.cpp)
  target_link_libraries(subgrid PRIVATE subgrid_lib CLI11::CLI11)
endif()

# Benchmark: 1,000,000 particles, up to 20 children each (prints time and peak memory).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_subgrid.cpp)
  add_executable(bench_subgrid bench_subgrid.cpp)
  target_link_libraries(bench_subgrid PRIVATE subgrid_lib)
endif()
