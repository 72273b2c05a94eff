# solver: explicit Lagrangian dynamics. The material point physics (equations
# of state, strength, damage, burn) is its own library, solver/materials.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/materials/CMakeLists.txt)
  add_subdirectory(materials)
endif()

# solver_core: the cycle's phases (phases.h, crack_phase.h, particle_phase.h,
# conversion_phase.h) over the state's arrays. No I/O: it links common_core,
# not HDF5, as do solver_materials, solver_fracture and solver_sph.
set(SOLVER_CORE_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/phases.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/crack_phase.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/particle_phase.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/conversion_phase.cpp)
add_library(solver_core STATIC ${SOLVER_CORE_SOURCES})
target_include_directories(solver_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(solver_core PUBLIC solver_materials solver_fracture solver_sph common_core OpenMP::OpenMP_CXX)

# solver_lib: the simulation (set-up, cycle, retry, checkpoints), the field
# table, the driver (scene set-up, run output): the rest of src/.
file(GLOB SOLVER_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM SOLVER_LIB_SOURCES ${SOLVER_CORE_SOURCES})
add_library(solver_lib STATIC ${SOLVER_LIB_SOURCES})
target_include_directories(solver_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(solver_lib PUBLIC solver_core common OpenMP::OpenMP_CXX)

# solver_partition: METIS partitions of the element graph and the layout of
# each part as a rank holds it (owned and ghost elements, halo nodes): the
# distributed solver's and bench_partition's (issue #18).
if(TARGET metis::metis)
  add_library(solver_partition STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/mpi/partition.cpp)
  target_include_directories(solver_partition PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(solver_partition PUBLIC common metis::metis OpenMP::OpenMP_CXX)
endif()
# solver_mpi (FRAG_MPI): the MPI session and Domain (domain.h) of a distributed run.
if(FRAG_MPI)
  add_library(solver_mpi STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/mpi/mpi_domain.cpp)
  target_include_directories(solver_mpi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(solver_mpi PUBLIC solver_core solver_partition MPI::MPI_CXX)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(solver main.cpp)
  target_link_libraries(solver PRIVATE solver_lib CLI11::CLI11)
  if(FRAG_MPI)
    target_link_libraries(solver PRIVATE solver_mpi)
    target_compile_definitions(solver PRIVATE FRAG_MPI=1)
  endif()
endif()
# Halo sizes and messages of METIS partitions of a mesh (issue #18; docs/performance/).
if(TARGET solver_partition AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_partition.cpp)
  add_executable(bench_partition bench_partition.cpp)
  target_link_libraries(bench_partition PRIVATE solver_partition)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_solver.cpp)
  add_executable(bench_solver bench_solver.cpp)
  target_link_libraries(bench_solver PRIVATE solver_lib)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_stream.cpp)
  add_executable(bench_stream bench/bench_stream.cpp)
  target_link_libraries(bench_stream PRIVATE common OpenMP::OpenMP_CXX)
endif()
add_executable(bench_flops bench/bench_flops.cpp)
target_link_libraries(bench_flops PRIVATE common OpenMP::OpenMP_CXX)
