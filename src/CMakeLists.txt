# One library with every concern; the executable is only the command line around it.
add_library(tidesph_lib
  core/particles.cpp
  core/version.cpp
  sph/sums.cpp
  gravity/direct.cpp
  timestep/criteria.cpp
  domain/communicator.cpp
  domain/decomposition.cpp
  domain/exchange.cpp
  diagnostics/totals.cpp
  scene/scene.cpp
  scene/initial_conditions.cpp
  integrate/forces.cpp
  integrate/rk4.cpp
  io/timeseries.cpp
  io/hdf5.cpp
  io/snapshot.cpp
  app/progress.cpp
  app/simulation.cpp
  app/checkpoint.cpp
  app/stop_request.cpp
)
target_include_directories(tidesph_lib PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(tidesph_lib
  PUBLIC MPI::MPI_CXX Eigen3::Eigen GSL::gsl yaml-cpp hdf5::hdf5
  PRIVATE tidesph_warnings)
target_compile_features(tidesph_lib PUBLIC cxx_std_20)

# The version that snapshots and checkpoints record, taken when CMake configures.
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE TIDESPH_GIT_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE git_status ERROR_QUIET)
if(NOT git_status EQUAL 0 OR TIDESPH_GIT_VERSION STREQUAL "")
  set(TIDESPH_GIT_VERSION "${PROJECT_VERSION}")
endif()
set_source_files_properties(core/version.cpp PROPERTIES
  COMPILE_DEFINITIONS "TIDESPH_VERSION=\"${TIDESPH_GIT_VERSION}\"")

add_executable(tidesph app/main.cpp)
target_link_libraries(tidesph PRIVATE tidesph_lib CLI11::CLI11 tidesph_warnings)
set_target_properties(tidesph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
