# solver_fracture: Weibull variability of the fracture strain and the
# element-to-particle conversion bookkeeping (paper sections 2.1-2.2; docs/physics.md,
# "Damage, variability, conversion"); cracks along faces: face table and node
# splitting, insertion, cohesive law, per-face flaws (issue #14; README.md).
# Kernels over plain arrays, no I/O.
add_library(solver_fracture STATIC src/weibull.cpp src/conversion.cpp src/crack_topology.cpp
                                   src/crack_insertion.cpp src/cohesive.cpp)
target_include_directories(solver_fracture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(solver_fracture PUBLIC common_core PRIVATE GSL::gsl OpenMP::OpenMP_CXX)
