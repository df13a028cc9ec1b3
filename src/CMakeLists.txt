# One library with every concern; the executable is only the command line around it.
add_library(tidesph_lib
  core/particles.cpp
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
  app/progress.cpp
  app/simulation.cpp
)
target_include_directories(tidesph_lib PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(tidesph_lib
  PUBLIC MPI::MPI_CXX Eigen3::Eigen GSL::gsl yaml-cpp hdf5::hdf5
  PRIVATE tidesph_warnings)
target_compile_features(tidesph_lib PUBLIC cxx_std_20)

add_executable(tidesph app/main.cpp)
target_link_libraries(tidesph PRIVATE tidesph_lib CLI11::CLI11 tidesph_warnings)
set_target_properties(tidesph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
