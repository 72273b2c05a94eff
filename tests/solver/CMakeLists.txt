# Tests of the solver: element math, patch tests, wave and shock speeds, Sod,
# detonation, determinism and restart. Meshes are structured boxes built in
# the tests (solver_test_util.h); reference values in data/*.toml.
file(GLOB SOLVER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(REMOVE_ITEM SOLVER_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_partition.cpp)
add_executable(test_solver ${SOLVER_TEST_SOURCES})
target_link_libraries(test_solver PRIVATE solver_lib GTest::gtest_main tomlplusplus::tomlplusplus)
target_compile_definitions(test_solver PRIVATE SOLVER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(test_solver TEST_PREFIX "solver." TEST_FILTER "-Restart.*" PROPERTIES LABELS "unit"
                     DISCOVERY_TIMEOUT 60)
# The restart tests are reliability tests too (issue #16: bit-exact from every
# checkpoint); listed from the source, so that they can carry two labels.
gtest_add_tests(TARGET test_solver SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_restart.cpp TEST_PREFIX "solver."
                TEST_LIST _restart_tests)
set_tests_properties(${_restart_tests} PROPERTIES LABELS "unit;reliability" TIMEOUT 300)

# Gurney check on a cylinder sector meshed by the mesher (when it is built):
# mesher -> solver -> check_gurney against data/gurney.toml.
add_executable(check_gurney check_gurney.cpp)
target_link_libraries(check_gurney PRIVATE common tomlplusplus::tomlplusplus)
if(TARGET mesher AND TARGET solver)
  set(_g ${CMAKE_CURRENT_BINARY_DIR}/gurney)
  add_test(NAME solver.GurneySector
           COMMAND sh -c "mkdir -p ${_g} && $<TARGET_FILE:mesher> ${CMAKE_CURRENT_SOURCE_DIR}/data/gurney_sector_scene.toml -o ${_g}/mesh.h5 --force --quiet && $<TARGET_FILE:solver> ${_g}/mesh.h5 -o ${_g}/run.h5 --force --quiet && $<TARGET_FILE:check_gurney> ${_g}/run.h5 ${CMAKE_CURRENT_SOURCE_DIR}/data/gurney.toml")
  set_tests_properties(solver.GurneySector PROPERTIES LABELS "verification" TIMEOUT 300)
endif()

# The default scene's sector (mesher-made, 6 mm, 45 degrees, to 60 us) with
# element-to-particle conversion: runs past the point (17 us) where the pure
# Lagrangian mesh tangles, to its end; mass exact, energy error < 2%. And the
# same mesh without the geometric criteria stops with the numerical-failure
# error (exit code 4), never a NaN.
add_executable(check_fracture_run check_fracture_run.cpp)
target_link_libraries(check_fracture_run PRIVATE common tomlplusplus::tomlplusplus)
if(TARGET mesher AND TARGET solver)
  set(_f ${CMAKE_CURRENT_BINARY_DIR}/fracture_sector)
  set(_d ${CMAKE_CURRENT_SOURCE_DIR}/data)
  add_test(NAME solver.DefaultSectorWithConversion
           COMMAND sh -c "mkdir -p ${_f} && $<TARGET_FILE:mesher> ${_d}/default_sector_fracture.toml -o ${_f}/mesh.h5 --force --quiet && $<TARGET_FILE:solver> ${_f}/mesh.h5 -o ${_f}/run.h5 --force --quiet && $<TARGET_FILE:check_fracture_run> ${_f}/run.h5 ${_d}/default_sector_fracture_check.toml")
  set_tests_properties(solver.DefaultSectorWithConversion PROPERTIES LABELS "unit" TIMEOUT 120)
  add_test(NAME solver.DefaultSectorTanglesWithoutConversion
           COMMAND sh -c "mkdir -p ${_f} && $<TARGET_FILE:mesher> ${_d}/default_sector_fracture.toml -o ${_f}/mesh0.h5 --force --quiet && sed 's/^min_scaled_jacobian = .*/min_scaled_jacobian = 0/' ${_d}/default_sector_fracture.toml > ${_f}/noconv.toml && $<TARGET_FILE:solver> ${_f}/mesh0.h5 -o ${_f}/run0.h5 --scene ${_f}/noconv.toml --force --quiet 2> ${_f}/noconv.err; rc=$?; cat ${_f}/noconv.err; test $rc -eq 4 && grep -q 'numerical failure' ${_f}/noconv.err && grep -q Jacobian ${_f}/noconv.err")
  set_tests_properties(solver.DefaultSectorTanglesWithoutConversion PROPERTIES LABELS "unit" TIMEOUT 120)
endif()

# Expansion without fracture (issue #15, section 2): the copper tube filled
# with Composition B, lit at one end, axisymmetric at 0.5 mm, damage off
# (data/tube_expansion.toml). With the distortion criterion it runs past the
# corner's tangle to the end; without it the run stops there with an error
# that names the key to set.
if(TARGET mesher AND TARGET solver)
  set(_t ${CMAKE_CURRENT_BINARY_DIR}/tube_expansion)
  add_test(NAME solver.TubeExpansionWithoutDamageRuns
           COMMAND sh -c "mkdir -p ${_t} && $<TARGET_FILE:mesher> ${_d}/tube_expansion.toml -o ${_t}/mesh.h5 --force --quiet && $<TARGET_FILE:solver> ${_t}/mesh.h5 -o ${_t}/run.h5 --threads 1 --force --quiet && $<TARGET_FILE:check_fracture_run> ${_t}/run.h5 ${_d}/tube_expansion_check.toml")
  set_tests_properties(solver.TubeExpansionWithoutDamageRuns PROPERTIES LABELS "unit" TIMEOUT 60)
  add_test(NAME solver.TubeExpansionTangleSaysWhatToChange
           COMMAND sh -c "mkdir -p ${_t} && $<TARGET_FILE:mesher> ${_d}/tube_expansion.toml -o ${_t}/mesh0.h5 --force --quiet && sed 's/^min_scaled_jacobian = .*/min_scaled_jacobian = 0/' ${_d}/tube_expansion.toml > ${_t}/nocrit.toml && $<TARGET_FILE:solver> ${_t}/mesh0.h5 -o ${_t}/run0.h5 --scene ${_t}/nocrit.toml --threads 1 --force --quiet 2> ${_t}/nocrit.err; rc=$?; cat ${_t}/nocrit.err; test $rc -eq 4 && grep -q 'numerical failure' ${_t}/nocrit.err && grep -q 'min_scaled_jacobian' ${_t}/nocrit.err")
  set_tests_properties(solver.TubeExpansionTangleSaysWhatToChange PROPERTIES LABELS "unit" TIMEOUT 60)
  # A long tube lit at one end, in each burn form: nothing ahead of the front
  # lights or moves (issue #15, section 1; check_lit_tube.py).
  set(_lt ${CMAKE_CURRENT_BINARY_DIR}/lit_tube)
  foreach(form lighting_time lighting_time_and_compression compression)
    add_test(NAME solver.LitTubeNothingAheadOfTheFront_${form}
             COMMAND sh -c "mkdir -p ${_lt} && sed 's/^burn = .*/burn = \"${form}\"/' ${_d}/lit_tube.toml > ${_lt}/${form}.toml && $<TARGET_FILE:mesher> ${_lt}/${form}.toml -o ${_lt}/${form}_mesh.h5 --force --quiet && $<TARGET_FILE:solver> ${_lt}/${form}_mesh.h5 -o ${_lt}/${form}.h5 --scene ${_lt}/${form}.toml --threads 1 --force --quiet && /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_lit_tube.py ${_lt}/${form}.h5 ${form}")
    set_tests_properties(solver.LitTubeNothingAheadOfTheFront_${form} PROPERTIES LABELS "unit" TIMEOUT 60)
  endforeach()
endif()

# The default scene with SPH motion (issue #15, the audit's gap): products
# elements that stretch to V/V0 = 2e4-5e4 before the skew criterion converts
# them became particles a thousand times less dense than their neighbours,
# which their pair forces threw off, and the run stopped (132.7 us, later
# 104.5 us). A new products particle below half the summation density at its
# place now takes it (solver/sph/include/solver/sph.h, accelerations): the run
# passes those times to 140 us with its energy kept to 0.5%.
if(TARGET mesher AND TARGET solver)
  set(_s ${CMAKE_CURRENT_BINARY_DIR}/default_sph)
  add_test(NAME solver.DefaultSceneSphRunsPastTheLightParticles
           COMMAND sh -c "mkdir -p ${_s} && sed -e 's/^end_time = .*/end_time = \"140 us\"/' -e '/^\\[fracture\\]/a particle_motion = \"sph\"' ${CMAKE_SOURCE_DIR}/scenes/default.toml > ${_s}/scene.toml && grep -q 'particle_motion = \"sph\"' ${_s}/scene.toml && $<TARGET_FILE:mesher> ${_s}/scene.toml -o ${_s}/mesh.h5 --force --quiet && $<TARGET_FILE:solver> ${_s}/mesh.h5 -o ${_s}/run.h5 --scene ${_s}/scene.toml --threads 1 --force --quiet && /usr/bin/python3 -c \"import h5py, sys; h = h5py.File(sys.argv[1], 'r')['history']; t, e = h['time'][-1], h['energy_error'][-1]; print('t', t, 'energy error', e); sys.exit(0 if t >= 140e-6 * (1 - 1e-12) and e < 0.005 else 1)\" ${_s}/run.h5")
  set_tests_properties(solver.DefaultSceneSphRunsPastTheLightParticles PROPERTIES LABELS "unit" TIMEOUT 300)
endif()

# Axisymmetric against 3D sector (issue #8): Test 5 coarsened (6 mm, to 60 us)
# in both models from one scene; terminal wall velocity at z = 178 mm within
# 2% (data/test5_axi_sector.toml).
add_executable(check_axi_sector check_axi_sector.cpp)
target_link_libraries(check_axi_sector PRIVATE common tomlplusplus::tomlplusplus)
if(TARGET mesher AND TARGET solver)
  set(_a ${CMAKE_CURRENT_BINARY_DIR}/axi_sector)
  set(_d ${CMAKE_CURRENT_SOURCE_DIR}/data)
  add_test(NAME solver.Test5AxisymmetricMatchesSector
           COMMAND sh -c "mkdir -p ${_a} && sed 's/^kind = \"axisymmetric\"/kind = \"sector\"\\nsector_angle = \"45 deg\"/' ${_d}/test5_axi_sector_scene.toml > ${_a}/sector.toml && $<TARGET_FILE:mesher> ${_d}/test5_axi_sector_scene.toml -o ${_a}/axi_mesh.h5 --force --quiet && $<TARGET_FILE:solver> ${_a}/axi_mesh.h5 -o ${_a}/axi_run.h5 --force --quiet && $<TARGET_FILE:mesher> ${_a}/sector.toml -o ${_a}/sector_mesh.h5 --force --quiet && $<TARGET_FILE:solver> ${_a}/sector_mesh.h5 -o ${_a}/sector_run.h5 --force --quiet && $<TARGET_FILE:check_axi_sector> ${_a}/axi_run.h5 ${_a}/sector_run.h5 ${_d}/test5_axi_sector.toml")
  set_tests_properties(solver.Test5AxisymmetricMatchesSector PROPERTIES LABELS "verification" TIMEOUT 300)
endif()

# Test 5 axisymmetric at 2.6 mm (damage conversion off, as the pareto chart
# runs it): nodes that reach the axis stay on it, so the run that stopped at
# 79 us with its energy balance gone reaches 90 us with an energy error below
# 1% (data/test5_axi_near_axis_check.toml).
if(TARGET mesher AND TARGET solver)
  set(_n ${CMAKE_CURRENT_BINARY_DIR}/axi_near_axis)
  add_test(NAME solver.Test5AxisymmetricNearAxisFinishes
           COMMAND sh -c "mkdir -p ${_n} && sed -e 's/^size = \"2 mm\"/size = \"2.6 mm\"/' -e 's/^wall_elements = 10/wall_elements = 7/' -e 's/^\\[fracture\\]/[fracture]\\nconvert_on_damage = false/' ${CMAKE_SOURCE_DIR}/scenes/mock_holt_test5_axi.toml > ${_n}/scene.toml && $<TARGET_FILE:mesher> ${_n}/scene.toml -o ${_n}/mesh.h5 --force --quiet && $<TARGET_FILE:solver> ${_n}/mesh.h5 -o ${_n}/run.h5 --threads 1 --force --quiet && $<TARGET_FILE:check_fracture_run> ${_n}/run.h5 ${CMAKE_CURRENT_SOURCE_DIR}/data/test5_axi_near_axis_check.toml")
  set_tests_properties(solver.Test5AxisymmetricNearAxisFinishes PROPERTIES LABELS "verification" TIMEOUT 120)
endif()

# A plane-strain ring with Weibull factors breaks into fragments (issue #8):
# scenes/plane_strain_ring.toml through mesher, solver and fragfind; the
# fragment count against Grady's estimate at the ring's strain rate
# (data/ring_fragments.toml).
add_executable(check_ring_fragments check_ring_fragments.cpp)
target_link_libraries(check_ring_fragments PRIVATE common tomlplusplus::tomlplusplus)
if(TARGET mesher AND TARGET solver AND TARGET fragfind)
  set(_r ${CMAKE_CURRENT_BINARY_DIR}/ring)
  set(_s ${CMAKE_SOURCE_DIR}/scenes/plane_strain_ring.toml)
  add_test(NAME solver.PlaneStrainRingFragmentsMatchGradyAndMott
           COMMAND sh -c "mkdir -p ${_r} && $<TARGET_FILE:mesher> ${_s} -o ${_r}/mesh.h5 --force --quiet && $<TARGET_FILE:solver> ${_r}/mesh.h5 -o ${_r}/run.h5 --force --quiet && $<TARGET_FILE:fragfind> ${_r}/run.h5 --scene ${_s} -o ${_r}/fragments.h5 --force --quiet && $<TARGET_FILE:check_ring_fragments> ${_r}/run.h5 ${_r}/fragments.h5 ${CMAKE_CURRENT_SOURCE_DIR}/data/ring_fragments.toml")
  set_tests_properties(solver.PlaneStrainRingFragmentsMatchGradyAndMott PROPERTIES LABELS "verification" TIMEOUT 300)
endif()

# 2D runs with fracture and SPH particles (issue #8; particle_phase.h): the
# plane-strain ring and Test 5 axisymmetric at 4 mm, [fracture]
# particle_motion = "sph": they reach their end, mass exact, energy error
# below 2% (data/sph_ring_check.toml, data/sph_axi_check.toml).
if(TARGET mesher AND TARGET solver)
  # solver.NAME: SCENE with the sed edits EDITS and particle_motion = "sph",
  # mesher -> solver (one thread) -> check_fracture_run against data/CHECK.
  function(sph_2d_run name scene edits check)
    set(_p ${CMAKE_CURRENT_BINARY_DIR}/sph_2d)
    add_test(NAME solver.${name}
             COMMAND sh -c "mkdir -p ${_p} && sed ${edits} -e 's/^\\[fracture\\]/[fracture]\\nparticle_motion = \"sph\"/' ${scene} > ${_p}/${name}.toml && $<TARGET_FILE:mesher> ${_p}/${name}.toml -o ${_p}/${name}_mesh.h5 --force --quiet && $<TARGET_FILE:solver> ${_p}/${name}_mesh.h5 -o ${_p}/${name}_run.h5 --threads 1 --force --quiet && $<TARGET_FILE:check_fracture_run> ${_p}/${name}_run.h5 ${CMAKE_CURRENT_SOURCE_DIR}/data/${check}")
    set_tests_properties(solver.${name} PROPERTIES LABELS "verification" TIMEOUT 120)
  endfunction()
  sph_2d_run(PlaneStrainRingWithSphParticles ${CMAKE_SOURCE_DIR}/scenes/plane_strain_ring.toml "" sph_ring_check.toml)
  sph_2d_run(Test5AxisymmetricWithSphParticles ${CMAKE_SOURCE_DIR}/scenes/mock_holt_test5_axi.toml
             "-e 's/^size = \"2 mm\"/size = \"4 mm\"/' -e 's/^wall_elements = 10/wall_elements = 5/'" sph_axi_check.toml)
endif()

# Expanding rings in the faces fracture mode (issue #14): fragment counts at
# three rates, three element sizes and five Weibull seeds against Grady's and
# Mott's estimates, and their convergence with the mesh.
add_executable(verify_expanding_ring verify_expanding_ring.cpp)
target_link_libraries(verify_expanding_ring PRIVATE solver_lib GTest::gtest_main tomlplusplus::tomlplusplus)
target_compile_definitions(verify_expanding_ring PRIVATE SOLVER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(verify_expanding_ring TEST_PREFIX "solver." TEST_FILTER "ExpandingRing.*"
                     PROPERTIES LABELS "verification" TIMEOUT 300 DISCOVERY_TIMEOUT 60)
add_test(NAME solver.ExpandingRingStudy COMMAND verify_expanding_ring --gtest_filter=ExpandingRingStudy.*)
set_tests_properties(solver.ExpandingRingStudy PROPERTIES LABELS "validation" TIMEOUT 7200)

# The layouts of a distributed run's ranks and their local meshes (issue #18;
# built with METIS, as solver_partition is, MPI or not).
if(TARGET solver_partition)
  add_executable(test_solver_partition test_partition.cpp)
  target_link_libraries(test_solver_partition PRIVATE solver_partition solver_lib GTest::gtest_main
                        tomlplusplus::tomlplusplus)
  target_compile_definitions(test_solver_partition PRIVATE SOLVER_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(test_solver_partition TEST_PREFIX "solver." PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
endif()

# The distributed solver (FRAG_MPI, issue #18): the mpi_sector scene (tiny's
# geometry, no fracture) on 1, 2, 3 and 4 ranks gives the run file of one
# process bit for bit, every dataset but the provenance (compare_runs.py), and
# so do its 2D versions (mpi_axisymmetric, mpi_plane_strain) and the Gurney
# sector between rigid walls (mpi_walls) and damage without conversion
# (mpi_damage) on 2 and 3 ranks; the default scene (scenes/default.toml: conversion into
# particles, the particle-mesh contact) to 100 us on 1, 2, 3 and 4 ranks, and the 2D scenes
# with conversion into SPH particles (mpi_particles_*) on 2 and 3 ranks;
# under mpirun a scene with cracks along faces is refused, naming the key. One test per
# case (a second or less each; the default scene's 10-15 s), the mesh and the one-process
# run a fixture.
if(FRAG_MPI AND TARGET mesher AND TARGET solver AND MPIEXEC_EXECUTABLE)
  set(_m ${CMAKE_CURRENT_BINARY_DIR}/mpi_sector)
  set(_ms ${CMAKE_CURRENT_SOURCE_DIR}/data/mpi_sector.toml)
  set(_mc ${CMAKE_CURRENT_SOURCE_DIR}/check_mpi_run.sh)
  # mpirun as root and with more ranks than cores (CI: root, 2 cores); Open MPI's switches.
  set(_menv "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  add_test(NAME solver.MpiSectorSerialRun COMMAND ${_mc} setup ${_m} $<TARGET_FILE:mesher> $<TARGET_FILE:solver> ${_ms})
  set_tests_properties(solver.MpiSectorSerialRun PROPERTIES LABELS "unit" TIMEOUT 60 FIXTURES_SETUP mpi_sector)
  foreach(n 1 2 3 4)
    add_test(NAME solver.MpiRunEqualsSerialOn${n}Ranks
             COMMAND ${_mc} ranks ${n} ${_m} $<TARGET_FILE:solver> ${_ms} ${MPIEXEC_EXECUTABLE} /usr/bin/python3
                     ${CMAKE_CURRENT_SOURCE_DIR}/compare_runs.py)
    set_tests_properties(solver.MpiRunEqualsSerialOn${n}Ranks PROPERTIES LABELS "unit" TIMEOUT 60
                         FIXTURES_REQUIRED mpi_sector ENVIRONMENT "${_menv}")
  endforeach()
  add_test(NAME solver.MpiRefusesCracksAlongFaces
           COMMAND ${_mc} refuse ${_m} $<TARGET_FILE:solver> ${_ms} ${MPIEXEC_EXECUTABLE})
  set_tests_properties(solver.MpiRefusesCracksAlongFaces PROPERTIES LABELS "unit" TIMEOUT 60
                       FIXTURES_REQUIRED mpi_sector ENVIRONMENT "${_menv}")
  # The default scene in the conversion mode (its cracks along faces and erosion are not
  # distributed yet), stopped at 100 us (13,005 hexahedra; by then most of the charge has
  # become particles and the contact acts), snapshots at 50 and 100 us.
  set(_dd ${CMAKE_CURRENT_BINARY_DIR}/mpi_default)
  add_test(NAME solver.Mpi_default_SerialRun
           COMMAND ${_mc} setup ${_dd} $<TARGET_FILE:mesher> $<TARGET_FILE:solver> ${CMAKE_SOURCE_DIR}/scenes/default.toml
                   /usr/bin/python3 ${CMAKE_SOURCE_DIR}/pipelines/scene_with.py "solver.end_time=\"100 us\""
                   "solver.output_times=[\"50 us\", \"100 us\"]" "fracture.mode=\"conversion\""
                   "fracture.distorted_solids=\"particles\"")
  set_tests_properties(solver.Mpi_default_SerialRun PROPERTIES LABELS "unit" TIMEOUT 120 FIXTURES_SETUP mpi_default)
  foreach(n 1 2 3 4)
    add_test(NAME solver.MpiRunEqualsSerial_default_On${n}Ranks
             COMMAND ${_mc} ranks ${n} ${_dd} $<TARGET_FILE:solver> ${_dd}/scene.toml ${MPIEXEC_EXECUTABLE}
                     /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare_runs.py)
    set_tests_properties(solver.MpiRunEqualsSerial_default_On${n}Ranks PROPERTIES LABELS "unit" TIMEOUT 120
                         FIXTURES_REQUIRED mpi_default ENVIRONMENT "${_menv}")
  endforeach()
  # The 2D models: the same scene axisymmetric (270 quads) and in plane strain (48 quads); rigid
  # walls: the Gurney sector to 10 us (816 hexahedra); damage without conversion (the sector lit
  # at the casing, to 24 us: damage above 1, a Weibull factor per element); on 2 and 3 ranks.
  foreach(model axisymmetric plane_strain walls damage particles_axisymmetric particles_plane_strain)
    set(_d ${CMAKE_CURRENT_BINARY_DIR}/mpi_${model})
    set(_s ${CMAKE_CURRENT_SOURCE_DIR}/data/mpi_${model}.toml)
    add_test(NAME solver.Mpi_${model}_SerialRun COMMAND ${_mc} setup ${_d} $<TARGET_FILE:mesher> $<TARGET_FILE:solver> ${_s})
    set_tests_properties(solver.Mpi_${model}_SerialRun PROPERTIES LABELS "unit" TIMEOUT 60 FIXTURES_SETUP mpi_${model})
    foreach(n 2 3)
      add_test(NAME solver.MpiRunEqualsSerial_${model}_On${n}Ranks
               COMMAND ${_mc} ranks ${n} ${_d} $<TARGET_FILE:solver> ${_s} ${MPIEXEC_EXECUTABLE} /usr/bin/python3
                       ${CMAKE_CURRENT_SOURCE_DIR}/compare_runs.py)
      set_tests_properties(solver.MpiRunEqualsSerial_${model}_On${n}Ranks PROPERTIES LABELS "unit" TIMEOUT 60
                           FIXTURES_REQUIRED mpi_${model} ENVIRONMENT "${_menv}")
    endforeach()
  endforeach()
  # Checkpoints across rank counts: written on N ranks (stopped with --stop-at; the checkpoint
  # equals one process's), resumed on M, the run file equals the one-process run never stopped.
  # With particles (the default scene at 60 us: 2,500 particles, their contact springs):
  # 2 ranks to 3; the 2D SPH particles likewise (axisymmetric at 30 us).
  foreach(case "damage;2;3;12 us" "damage;1;2;12 us" "damage;3;1;12 us" "walls;2;3;5 us" "axisymmetric;2;3;5 us"
               "default;2;3;60 us" "particles_axisymmetric;2;3;30 us")
    list(GET case 0 _model)
    list(GET case 1 _n)
    list(GET case 2 _mm)
    list(GET case 3 _stop)
    set(_sc ${CMAKE_CURRENT_SOURCE_DIR}/data/mpi_${_model}.toml)
    if(_model STREQUAL "default")
      set(_sc ${_dd}/scene.toml)
    endif()
    add_test(NAME solver.MpiRestart_${_model}_${_n}RanksTo${_mm}
             COMMAND ${_mc} restart ${_n} ${_mm} ${CMAKE_CURRENT_BINARY_DIR}/mpi_${_model} $<TARGET_FILE:solver>
                     ${_sc} ${MPIEXEC_EXECUTABLE} /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare_runs.py
                     "${_stop}")
    set_tests_properties(solver.MpiRestart_${_model}_${_n}RanksTo${_mm} PROPERTIES LABELS "unit" TIMEOUT 120
                         FIXTURES_REQUIRED mpi_${_model} ENVIRONMENT "${_menv}")
  endforeach()
  add_test(NAME solver.Mpi_damage_SerialRunIsDamaged
           COMMAND ${_mc} damaged ${CMAKE_CURRENT_BINARY_DIR}/mpi_damage /usr/bin/python3)
  set_tests_properties(solver.Mpi_damage_SerialRunIsDamaged PROPERTIES LABELS "unit" TIMEOUT 60
                       FIXTURES_REQUIRED mpi_damage)
endif()
