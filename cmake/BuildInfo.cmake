# Build facts for the run record: version, git hash, compiler and flags.
# The git hash is read at build time (not configure time) so that it follows commits.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(FRAG_COMPILER "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
set(FRAG_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}} [${CMAKE_BUILD_TYPE}]")
set(FRAG_BUILDINFO_IN ${CMAKE_CURRENT_LIST_DIR}/buildinfo.cpp.in)
set(FRAG_BUILDINFO_OUT ${CMAKE_BINARY_DIR}/generated/buildinfo.cpp)
add_custom_target(frag_buildinfo
  COMMAND ${CMAKE_COMMAND}
    -DSRC_DIR=${CMAKE_SOURCE_DIR} -DIN=${FRAG_BUILDINFO_IN} -DOUT=${FRAG_BUILDINFO_OUT}
    -DVERSION=${PROJECT_VERSION} "-DCOMPILER=${FRAG_COMPILER}" "-DFLAGS=${FRAG_FLAGS}"
    -P ${CMAKE_CURRENT_LIST_DIR}/GitHash.cmake
  BYPRODUCTS ${FRAG_BUILDINFO_OUT}
  COMMENT "Recording build information" VERBATIM)
