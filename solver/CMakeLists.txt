# solver: explicit Lagrangian dynamics. The material point physics (equations
# of state, strength, damage, burn) is its own library, solver/materials.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/materials/CMakeLists.txt)
  add_subdirectory(materials)
endif()
