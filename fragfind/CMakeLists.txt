# fragfind: fragments as connected components of the remaining elements.
# CGAL lives in one small library (geometry_cgal.cpp, ~13 s and 1 GB to
# compile, adds -frounding-math), linked privately into fragfind_lib.
add_library(fragfind_cgal STATIC src/geometry_cgal.cpp)
target_include_directories(fragfind_cgal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# CGAL_HAS_THREADS: CGAL keeps static state (filters, rounding) per thread
# only when it knows about threads; without it concurrent hulls differ in the
# last bits (seen: thread-count-dependent hull volumes).
target_compile_definitions(fragfind_cgal PRIVATE CGAL_EIGEN3_ENABLED CGAL_HAS_THREADS)
target_link_libraries(fragfind_cgal PRIVATE CGAL::CGAL Eigen3::Eigen OpenMP::OpenMP_CXX common)

add_library(fragfind_lib STATIC src/components.cpp src/properties.cpp src/fragfind.cpp src/driver.cpp src/exodus.cpp)
target_include_directories(fragfind_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Exodus II (src/exodus.cpp): other codes' results in, a run's snapshot out.
# The face table of the solver's faces mode (solver_fracture, a kernel library
# without I/O) names the crack faces of a run's snapshots.
target_link_libraries(fragfind_lib PUBLIC common Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE fragfind_cgal exodus::exodus
                      solver_fracture)

add_executable(fragfind src/main.cpp)
target_link_libraries(fragfind PRIVATE fragfind_lib CLI11::CLI11)

# Benchmark: a synthetic 1,000,000-element mesh cut into ~10,000 fragments.
add_executable(bench_fragfind bench/bench_fragfind.cpp)
target_link_libraries(bench_fragfind PRIVATE fragfind_lib)
