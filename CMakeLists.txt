cmake_minimum_required(VERSION 3.25)
project(fragsim VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the solver's cost per element-cycle is a product figure.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)

include(cmake/Dependencies.cmake)
include(cmake/BuildInfo.cmake)

enable_testing()

# Which tools to build (all by default; a subset is handy while a folder is being edited).
set(FRAG_TOOLS "mesher;solver;fragfind;subgrid;stats" CACHE STRING "tools to build")

add_subdirectory(common)
foreach(tool ${FRAG_TOOLS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tool}/CMakeLists.txt)
    add_subdirectory(${tool})
  endif()
endforeach()
# The solver's fracture kernels (Weibull factors, conversion) are a library of their own.
foreach(sub fracture sph)
  if("solver" IN_LIST FRAG_TOOLS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/solver/${sub}/CMakeLists.txt)
    add_subdirectory(solver/${sub})
  endif()
endforeach()
add_subdirectory(tests)
