# solver_materials: the material point physics of the solver (strength,
# equations of state, programmed burn, artificial viscosity, damage), as free
# functions evaluated over arrays of points. No I/O; parameters come from
# frag::Material (common) through the parameter structs of each header.
file(GLOB SOLVER_MATERIALS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(solver_materials STATIC ${SOLVER_MATERIALS_SOURCES})
target_include_directories(solver_materials PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(solver_materials PUBLIC common_core OpenMP::OpenMP_CXX)

# Benchmark of the kernels per point (prints figures; not a test).
add_executable(bench_solver_materials bench/bench_solver_materials.cpp)
target_link_libraries(bench_solver_materials PRIVATE solver_materials common)
