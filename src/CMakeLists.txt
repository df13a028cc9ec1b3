# One library with every concern; the executable is only the command line around it.
add_library(tidesph_lib
  core/allocator.cpp
  core/code_path.cpp
  core/particles.cpp
  core/threads.cpp
  core/version.cpp
  tree/octree.cpp
  tree/neighbours.cpp
  sph/sums.cpp
  gravity/direct.cpp
  gravity/tree_build.cpp
  gravity/tree_walk.cpp
  timestep/criteria.cpp
  domain/communicator.cpp
  domain/decomposition.cpp
  domain/exchange.cpp
  diagnostics/totals.cpp
  diagnostics/energy_guard.cpp
  external/orbit.cpp
  scene/keys.cpp
  scene/section.cpp
  scene/scene.cpp
  scene/initial_conditions.cpp
  scene/polytrope.cpp
  scene/profile.cpp
  integrate/forces.cpp
  integrate/integrator.cpp
  integrate/step.cpp
  integrate/steppers.cpp
  io/timeseries.cpp
  io/hdf5.cpp
  io/snapshot.cpp
  io/star_file.cpp
  app/progress.cpp
  app/physics.cpp
  app/simulation.cpp
  app/checkpoint.cpp
  app/stop_request.cpp
)
target_include_directories(tidesph_lib PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(tidesph_lib
  PUBLIC MPI::MPI_CXX Eigen3::Eigen GSL::gsl yaml-cpp hdf5::hdf5
  PRIVATE tidesph_warnings)
target_compile_features(tidesph_lib PUBLIC cxx_std_20)
if(TARGET OpenMP::OpenMP_CXX)
  target_link_libraries(tidesph_lib PUBLIC OpenMP::OpenMP_CXX)
endif()

# Vectorised hot loops (include/tidesph/core/vector_math.hpp, src/core/clones.hpp): a clone per
# instruction set, and glibc's libmvec for exp and erf in them. Neither errno nor the
# floating-point exception flags are ever read, so the loops may skip setting errno and may
# evaluate both arms of a select.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fopenmp-simd")
set(CMAKE_REQUIRED_LIBRARIES mvec)
check_cxx_source_compiles("
#include <cmath>
#pragma omp declare simd notinbranch
extern \"C\" double exp(double) noexcept;
__attribute__((target_clones(\"arch=x86-64-v4\", \"arch=x86-64-v3\", \"default\")))
void f(double* y, int n) { for (int i = 0; i < n; ++i) y[i] = exp(y[i]); }
int main() { double y[8] = {0}; f(y, 8); return static_cast<int>(y[0]) - 1; }" TIDESPH_HAVE_LIBMVEC)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LIBRARIES)
target_compile_options(tidesph_lib PRIVATE -fopenmp-simd -fno-math-errno -fno-trapping-math)
if(TIDESPH_HAVE_LIBMVEC)
  target_compile_definitions(tidesph_lib PRIVATE TIDESPH_LIBMVEC)
  target_link_libraries(tidesph_lib PUBLIC mvec)
endif()

# The version that snapshots and checkpoints record: git describe, refreshed at every build
# (cmake/version.cmake rewrites the header only when the version changed).
set(TIDESPH_VERSION_HEADER ${PROJECT_BINARY_DIR}/generated/tidesph_version.h)
add_custom_target(tidesph_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${TIDESPH_VERSION_HEADER}
          -DFALLBACK=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${TIDESPH_VERSION_HEADER}
  COMMENT "tidesph version")
add_dependencies(tidesph_lib tidesph_version)
target_include_directories(tidesph_lib PRIVATE ${PROJECT_BINARY_DIR}/generated)

add_executable(tidesph app/main.cpp)
target_link_libraries(tidesph PRIVATE tidesph_lib CLI11::CLI11 tidesph_warnings)
set_target_properties(tidesph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
