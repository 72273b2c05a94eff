# solver: explicit Lagrangian dynamics. The material point physics (equations
# of state, strength, damage, burn) is its own library, solver/materials.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/materials/CMakeLists.txt)
  add_subdirectory(materials)
endif()

# solver_lib: the cycle's phases, the driver, set-up from a scene, run output.
file(GLOB SOLVER_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(solver_lib STATIC ${SOLVER_LIB_SOURCES})
target_include_directories(solver_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(solver_lib PUBLIC solver_materials solver_fracture solver_sph common OpenMP::OpenMP_CXX)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(solver main.cpp)
  target_link_libraries(solver PRIVATE solver_lib CLI11::CLI11)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_solver.cpp)
  add_executable(bench_solver bench_solver.cpp)
  target_link_libraries(bench_solver PRIVATE solver_lib)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_stream.cpp)
  add_executable(bench_stream bench/bench_stream.cpp)
  target_link_libraries(bench_stream PRIVATE OpenMP::OpenMP_CXX)
endif()
