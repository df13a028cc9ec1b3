# Serial unit tests of the pure kernels, and MPI tests registered at 1 and 2 ranks.
# Every test has one label, and a time limit with it (tidesph_label at the end):
#   unit     serial tests of kernels and scripts, seconds each
#   mpi      the ranks' communication and I/O, on 1 and 2 ranks
#   physics  whole runs checked against analytic answers and conservation laws
#   long     a minute or more each: the seed's outcomes, relaxed stars at N = 10^4, and the
#            command line's and the restarts' scripts of many short runs
# run/tests --quick runs the unit and mpi labels.
set(TIDESPH_MPIEXEC ${MPIEXEC_EXECUTABLE})
# PYTHONPATH: the Python tests and studies import this checkout's package (python/tidesph);
# TIDESPH_BUILD: tidesph.run finds this build's binaries. odls_base_sigkill_timeout=0: where a
# rank exits with a non-zero status (every bad-input case) mpirun otherwise waits 2 s before
# it returns that status, which made up two thirds of the command-line tests' time.
set(TIDESPH_TEST_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_odls_base_sigkill_timeout=0;PYTHONPATH=${PROJECT_SOURCE_DIR}/python;TIDESPH_BUILD=${CMAKE_BINARY_DIR}")

add_executable(tidesph_unit_tests
  sph/test_kernel.cpp
  sph/test_sums.cpp
  tree/test_neighbours.cpp
  gravity/test_softened_pair.cpp
  gravity/test_direct.cpp
  gravity/test_pair_lanes.cpp
  gravity/test_tree.cpp
  timestep/test_criteria.cpp
  diagnostics/test_energy_guard.cpp
  scene/test_scene.cpp
  scene/test_keys.cpp
  scene/test_polytrope.cpp
  scene/test_profile.cpp
  external/test_point_mass.cpp
  external/test_orbit.cpp
  io/test_hdf5.cpp
  core/test_threads.cpp
)
target_link_libraries(tidesph_unit_tests PRIVATE tidesph_lib GTest::gtest GTest::gtest_main GSL::gsl tidesph_warnings)
# The lanes of src/gravity's pair formulas exist in AVX-512 form only with libmvec's exp and erf.
if(TIDESPH_HAVE_LIBMVEC)
  set_source_files_properties(gravity/test_pair_lanes.cpp PROPERTIES COMPILE_DEFINITIONS TIDESPH_LIBMVEC)
endif()
add_test(NAME unit COMMAND tidesph_unit_tests)

add_library(tidesph_mpi_main STATIC mpi_main.cpp)
target_link_libraries(tidesph_mpi_main PUBLIC tidesph_lib GTest::gtest PRIVATE tidesph_warnings)

# An MPI test binary, registered once per rank count.
function(tidesph_mpi_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tidesph_mpi_main tidesph_warnings)
  foreach(ranks 1 2)
    add_test(NAME ${name}_np${ranks}
             COMMAND ${TIDESPH_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} ${ranks} $<TARGET_FILE:${name}>)
    set_tests_properties(${name}_np${ranks} PROPERTIES PROCESSORS ${ranks} ENVIRONMENT "${TIDESPH_TEST_ENV}")
  endforeach()
endfunction()

tidesph_mpi_test(domain_tests domain/test_decomposition.cpp domain/test_exchange.cpp gravity/test_tree_ranks.cpp)
tidesph_mpi_test(diagnostics_tests diagnostics/test_totals.cpp)
tidesph_mpi_test(physics_tests app/test_free_fall.cpp app/test_collision.cpp app/test_hydro_options.cpp
                 app/test_individual_steps.cpp
                 external/test_orbits.cpp)
tidesph_mpi_test(io_tests io/test_snapshot.cpp)
# The physics tests again with tree gravity in place of the direct sum, at the same tolerances,
# without the test-particle orbits of the generalized Newtonian potential: they have no
# self-gravity for the tree to change, and took three quarters of the run.
add_test(NAME physics_tests_tree_np2
         COMMAND ${TIDESPH_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} 2 $<TARGET_FILE:physics_tests>)
set_tests_properties(physics_tests_tree_np2 PROPERTIES PROCESSORS 2
                     ENVIRONMENT "${TIDESPH_TEST_ENV};TIDESPH_TEST_GRAVITY=tree;GTEST_FILTER=-GeneralizedNewtonian.*")
target_compile_definitions(io_tests PRIVATE TIDESPH_SCENES_DIR="${PROJECT_SOURCE_DIR}/run/scenes")
# Relaxed stars held for 10 dynamical times at N = 10^4: the suite's longest physics, on 2 ranks only.
add_executable(star_tests app/test_stars.cpp)
target_link_libraries(star_tests PRIVATE tidesph_mpi_main tidesph_warnings)
target_compile_definitions(star_tests PRIVATE TIDESPH_SCENES_DIR="${PROJECT_SOURCE_DIR}/run/scenes")
add_test(NAME star_tests_np2 COMMAND ${TIDESPH_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} 2 $<TARGET_FILE:star_tests>)
set_tests_properties(star_tests_np2 PROPERTIES PROCESSORS 2 ENVIRONMENT "${TIDESPH_TEST_ENV}")

# Checkpoint and restart through the command line: on P ranks, restarted on the other count.
find_program(TIDESPH_H5DIFF h5diff REQUIRED)
set(TIDESPH_PYTHON /usr/bin/python3)
foreach(ranks 1 2)
  math(EXPR other "3 - ${ranks}")
  add_test(NAME restart_np${ranks}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/io/restart.sh $<TARGET_FILE:tidesph>
                   "${TIDESPH_MPIEXEC} -q ${MPIEXEC_NUMPROC_FLAG} ${ranks}"
                   "${TIDESPH_MPIEXEC} -q ${MPIEXEC_NUMPROC_FLAG} ${other}"
                   ${PROJECT_SOURCE_DIR}/run/scenes ${TIDESPH_PYTHON})
  set_tests_properties(restart_np${ranks} PROPERTIES PROCESSORS 2 ENVIRONMENT "${TIDESPH_TEST_ENV}")
endforeach()

# run/plot on a small real run: the pictures exist, at their sizes, not blank.
add_test(NAME plot COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot/plot.sh $<TARGET_FILE:tidesph>
                           "${TIDESPH_MPIEXEC} -q ${MPIEXEC_NUMPROC_FLAG} 2" ${PROJECT_SOURCE_DIR})
set_tests_properties(plot PROPERTIES PROCESSORS 2 ENVIRONMENT "${TIDESPH_TEST_ENV}")

# The Python package (python/tidesph): its measures on shapes with known answers, its readers
# against real runs of this build (pytest; python3-pytest).
add_test(NAME python_package COMMAND ${TIDESPH_PYTHON} -m pytest -q -p no:cacheprovider
                                     --ignore=${PROJECT_SOURCE_DIR}/python/tests/test_rings.py
                                     ${PROJECT_SOURCE_DIR}/python/tests)
set_tests_properties(python_package PROPERTIES ENVIRONMENT "${TIDESPH_TEST_ENV}")
# The thesis's debris rings from three shipped scenes run in full, two at a time (~50 s).
add_test(NAME python_rings COMMAND ${TIDESPH_PYTHON} -m pytest -q -p no:cacheprovider
                                   ${PROJECT_SOURCE_DIR}/python/tests/test_rings.py)
set_tests_properties(python_rings PROPERTIES PROCESSORS 2 ENVIRONMENT "${TIDESPH_TEST_ENV}")

# A snapshot read with h5py the way GADGET-format readers read it, and its XDMF file.
add_test(NAME snapshot_python
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/io/gadget_reader.sh $<TARGET_FILE:tidesph>
                 "${TIDESPH_MPIEXEC} -q ${MPIEXEC_NUMPROC_FLAG} 2" ${PROJECT_SOURCE_DIR}/run/scenes ${TIDESPH_PYTHON})
set_tests_properties(snapshot_python PROPERTIES PROCESSORS 2 ENVIRONMENT "${TIDESPH_TEST_ENV}")
# yt, the real client, on a snapshot of the tde scene (skipped where python3-yt is missing).
add_test(NAME yt_client
         COMMAND ${TIDESPH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/io/yt_client.py $<TARGET_FILE:tidesph>
                 ${PROJECT_SOURCE_DIR}/run/scenes)
set_tests_properties(yt_client PROPERTIES ENVIRONMENT "${TIDESPH_TEST_ENV}" SKIP_RETURN_CODE 77)
# ParaView's pvbatch on a snapshot's XDMF file (skipped where ParaView is not installed).
add_test(NAME paraview_client
         COMMAND ${TIDESPH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/io/paraview_client.py
                 $<TARGET_FILE:tidesph> ${PROJECT_SOURCE_DIR}/run/scenes)
set_tests_properties(paraview_client PROPERTIES ENVIRONMENT "${TIDESPH_TEST_ENV}" SKIP_RETURN_CODE 77)

# The command line: bad input exits 2 with one line naming the key, on 1 and 2 ranks.
foreach(ranks 1 2)
  add_test(NAME command_line_np${ranks}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/command_line.sh $<TARGET_FILE:tidesph>
                   "${TIDESPH_MPIEXEC} -q ${MPIEXEC_NUMPROC_FLAG} ${ranks}" ${PROJECT_SOURCE_DIR}/run/scenes)
  set_tests_properties(command_line_np${ranks} PROPERTIES PROCESSORS ${ranks} ENVIRONMENT "${TIDESPH_TEST_ENV}")
endforeach()
target_compile_definitions(tidesph_unit_tests PRIVATE TIDESPH_SCENES_DIR="${PROJECT_SOURCE_DIR}/run/scenes"
                           TIDESPH_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
target_compile_definitions(physics_tests PRIVATE TIDESPH_SCENES_DIR="${PROJECT_SOURCE_DIR}/run/scenes")

# The shortest stress cases (run/bench stress, docs/stress.md): each ends correct, with finite
# output, or stops cleanly (exit 3, one line, a failed_checkpoint file).
add_test(NAME stress_short
         COMMAND ${TIDESPH_PYTHON} -m tidesph.studies.stress ${CMAKE_CURRENT_BINARY_DIR}/stress_short
                 --tidesph $<TARGET_FILE:tidesph> --cases kepler-leapfrog,coincident,n1,n2,cs0-zero,pw-grazing,huge-velocity,migrating-2,sedov-fixed-step,adiabatic-coincident,radial-fixed-step)
set_tests_properties(stress_short PROPERTIES PROCESSORS 2
                     ENVIRONMENT "${TIDESPH_TEST_ENV};TIDESPH_MPIRUN=${TIDESPH_MPIEXEC} -q")

# Threads inside a rank: 1, 2 and 3 threads give the same runs bit for bit, on 1 and 2 ranks.
foreach(ranks 1 2)
  add_test(NAME threads_np${ranks}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/threads.sh $<TARGET_FILE:tidesph>
                   "${TIDESPH_MPIEXEC} -q ${MPIEXEC_NUMPROC_FLAG} ${ranks}" ${PROJECT_SOURCE_DIR}/run/scenes)
  set_tests_properties(threads_np${ranks} PROPERTIES PROCESSORS 2 ENVIRONMENT "${TIDESPH_TEST_ENV}")
endforeach()

# One rank failing inside an exchange ends every rank promptly, with one line.
add_test(NAME injected_fault
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/domain/injected_fault.sh $<TARGET_FILE:tidesph>
                 "${TIDESPH_MPIEXEC} -q ${MPIEXEC_NUMPROC_FLAG} 2" ${PROJECT_SOURCE_DIR}/run/scenes)
set_tests_properties(injected_fault PROPERTIES PROCESSORS 2 ENVIRONMENT "${TIDESPH_TEST_ENV}")

# A 2-rank run killed with SIGKILL three times (once inside a checkpoint write) and restarted
# each time ends bit-identical to the run never killed (run/bench faults: twenty kills).
add_test(NAME faults_short
         COMMAND ${TIDESPH_PYTHON} -m tidesph.studies.faults ${CMAKE_CURRENT_BINARY_DIR}/faults_short
                 --tidesph $<TARGET_FILE:tidesph> --kills 3 --in-write 1 --seed 2)
set_tests_properties(faults_short PROPERTIES PROCESSORS 2
                     ENVIRONMENT "${TIDESPH_TEST_ENV};TIDESPH_MPIRUN=${TIDESPH_MPIEXEC} -q")

# The seed's outcomes: long runs, on 2 ranks only.
add_executable(outcome_tests app/test_outcomes.cpp)
target_link_libraries(outcome_tests PRIVATE tidesph_mpi_main tidesph_warnings)
target_compile_definitions(outcome_tests PRIVATE TIDESPH_SCENES_DIR="${PROJECT_SOURCE_DIR}/run/scenes")
add_test(NAME outcome_tests_np2 COMMAND ${TIDESPH_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} 2 $<TARGET_FILE:outcome_tests>)
set_tests_properties(outcome_tests_np2 PROPERTIES PROCESSORS 2 ENVIRONMENT "${TIDESPH_TEST_ENV}")

# The C++ files follow .clang-format (skipped where clang-format-14 is missing).
add_test(NAME format COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(format PROPERTIES SKIP_RETURN_CODE 77)

# Each test's label and time limit: a hung run fails at its limit instead of holding the suite.
# The cost, the limit, makes ctest start the longest tests first on a fresh build.
function(tidesph_label label timeout)
  set_tests_properties(${ARGN} PROPERTIES LABELS ${label} TIMEOUT ${timeout} COST ${timeout})
endfunction()
tidesph_label(unit 120 unit format)
tidesph_label(mpi 300 domain_tests_np1 domain_tests_np2 diagnostics_tests_np1 diagnostics_tests_np2
              io_tests_np1 io_tests_np2 snapshot_python yt_client paraview_client
              injected_fault python_package)
tidesph_label(physics 600 physics_tests_np1 physics_tests_np2 physics_tests_tree_np2 stress_short plot
              threads_np1 threads_np2)
tidesph_label(long 1200 star_tests_np2 outcome_tests_np2 python_rings restart_np1 restart_np2 command_line_np1
              command_line_np2 faults_short)

add_subdirectory(fuzz)
