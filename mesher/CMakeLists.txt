# mesher: scene -> mesh.h5 (gmsh builds the structured cross-section and extrudes it).
add_library(mesher_lib STATIC src/mesher.cpp src/topology.cpp)
target_include_directories(mesher_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mesher_lib PUBLIC common PRIVATE gmsh::gmsh)

add_executable(mesher main.cpp)
target_link_libraries(mesher PRIVATE mesher_lib common CLI11::CLI11)

# Benchmark (not a test): bench_mesher [SCENE] [--size S]
add_executable(bench_mesher bench_mesher.cpp)
target_link_libraries(bench_mesher PRIVATE mesher_lib common)
