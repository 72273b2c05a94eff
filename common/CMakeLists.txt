# Two libraries. common_core: what the solver's core (its phases and kernels)
# needs, and no HDF5: errors, units, ranges, the materials library, the shared
# vocabulary (frag/vocabulary.h), exact sums (frag/exact_sum.h). Its sources are listed; a header of theirs
# that included HDF5 would not compile (no HDF5 include path here).
# common: every program's I/O and set-up on top of it: HDF5 files and their
# schemas, the mesh, scenes, the run record, atomic outputs, progress, options.
# common's sources are globbed so that each stage can add its own file-format
# module (src/<name>_file.cpp) without editing this list.
set(FRAG_COMMON_CORE_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/vocabulary.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/exact_sum.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/units.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/range.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/materials.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/toml_util.cpp)
file(GLOB FRAG_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM FRAG_COMMON_SOURCES ${FRAG_COMMON_CORE_SOURCES})

# The materials library is data (data/materials.toml); it is compiled in so a
# tool never depends on where it was installed. A scene may name another file.
set(MAT_SRC ${CMAKE_SOURCE_DIR}/data/materials.toml)
set(MAT_OUT ${CMAKE_BINARY_DIR}/generated/materials_data.cpp)
add_custom_command(OUTPUT ${MAT_OUT}
  COMMAND ${CMAKE_COMMAND} -DIN=${MAT_SRC} -DOUT=${MAT_OUT} -P ${CMAKE_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${MAT_SRC} ${CMAKE_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding data/materials.toml")

add_library(common_core STATIC ${FRAG_COMMON_CORE_SOURCES} ${MAT_OUT})
target_include_directories(common_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(common_core PUBLIC FRAG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(common_core PRIVATE tomlplusplus::tomlplusplus)

add_library(common STATIC ${FRAG_COMMON_SOURCES} ${FRAG_BUILDINFO_OUT})
add_dependencies(common frag_buildinfo)
# SHA-256 of the run record's input checksums: Nettle (nettle-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETTLE REQUIRED IMPORTED_TARGET nettle)
target_link_libraries(common PUBLIC common_core hdf5::hdf5 hdf5::hdf5_hl Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE tomlplusplus::tomlplusplus PkgConfig::NETTLE)
