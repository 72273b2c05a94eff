# solver_sph: SPH particles (the elements that failed), kernels over arrays, no I/O.
# Uses solver_materials for every material law and solver_fracture's
# ConvertedParticle (what a particle is created from).
add_library(solver_sph STATIC src/particles.cpp src/sph.cpp src/sph_axi.cpp src/contact.cpp)
target_include_directories(solver_sph PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(solver_sph PUBLIC solver_materials solver_fracture common_core OpenMP::OpenMP_CXX
                      PRIVATE Eigen3::Eigen)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_sph.cpp)
  add_executable(bench_sph bench/bench_sph.cpp)
  target_link_libraries(bench_sph PRIVATE solver_sph common)
endif()
