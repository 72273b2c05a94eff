# Every dependency comes from Debian 12's packages (see setup.sh) and is used
# through an imported target.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C CXX HL)
find_package(GSL REQUIRED)
find_package(OpenMP REQUIRED)
find_package(GTest REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
find_package(CGAL REQUIRED)

# gmsh ships no CMake or pkg-config file: wrap header and library ourselves.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY NAMES gmsh REQUIRED)
if(NOT TARGET gmsh::gmsh)
  add_library(gmsh::gmsh UNKNOWN IMPORTED)
  set_target_properties(gmsh::gmsh PROPERTIES
    IMPORTED_LOCATION "${GMSH_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${GMSH_INCLUDE_DIR}")
endif()

# METIS (libmetis-dev), optional: solver/bench_partition (issue #18) is built when found.
find_path(METIS_INCLUDE_DIR metis.h)
find_library(METIS_LIBRARY NAMES metis)
if(METIS_INCLUDE_DIR AND METIS_LIBRARY AND NOT TARGET metis::metis)
  add_library(metis::metis UNKNOWN IMPORTED)
  set_target_properties(metis::metis PROPERTIES
    IMPORTED_LOCATION "${METIS_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${METIS_INCLUDE_DIR}")
endif()

# MPI (libopenmpi-dev, openmpi-bin), optional: FRAG_MPI builds the distributed
# solver (issue #18; solver/README.md), which needs METIS too. ON by default
# when both are found; OFF builds everything else as before.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND AND TARGET metis::metis)
  set(_frag_mpi_default ON)
else()
  set(_frag_mpi_default OFF)
endif()
option(FRAG_MPI "distributed-memory solver (MPI and METIS)" ${_frag_mpi_default})
if(FRAG_MPI AND NOT (MPI_CXX_FOUND AND TARGET metis::metis))
  message(FATAL_ERROR "FRAG_MPI needs MPI (libopenmpi-dev) and METIS (libmetis-dev); configure with -DFRAG_MPI=OFF")
endif()
message(STATUS "FRAG_MPI: ${FRAG_MPI}")

# Exodus II (libexodusii-dev): fragfind reads other codes' results and exports runs.
find_path(EXODUS_INCLUDE_DIR exodusII.h REQUIRED)
find_library(EXODUS_LIBRARY NAMES exoIIv2c exodus REQUIRED)
if(NOT TARGET exodus::exodus)
  add_library(exodus::exodus UNKNOWN IMPORTED)
  set_target_properties(exodus::exodus PROPERTIES
    IMPORTED_LOCATION "${EXODUS_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${EXODUS_INCLUDE_DIR}")
endif()
