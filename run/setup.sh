# Sourced by run/sim, run/tests and run/bench: installs what is missing (Debian 12), then
# configures and builds tidesph in build/ (incrementally: a changed source is rebuilt).
# Not meant to be run by itself.

TIDESPH_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
TIDESPH_BUILD=${TIDESPH_BUILD:-$TIDESPH_ROOT/build}
TIDESPH_PACKAGES=(g++ make cmake pkg-config openmpi-bin libopenmpi-dev libhdf5-openmpi-dev hdf5-tools
  libeigen3-dev libgsl-dev libgtest-dev libyaml-cpp-dev libcli11-dev clang-format-14
  python3 python3-numpy python3-h5py python3-matplotlib python3-yt)

tidesph_install_packages() {
  local missing=()
  for p in "${TIDESPH_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "tidesph needs these Debian packages; install them with:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
  echo "run: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >&2 && apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2 || {
    echo "run: apt-get install failed; see above" >&2
    exit 1
  }
}

tidesph_build() {
  if [ ! -f "$TIDESPH_BUILD/CMakeCache.txt" ]; then
    # shellcheck disable=SC2086  # TIDESPH_CMAKE_ARGS: extra configure options, split on spaces
    cmake -S "$TIDESPH_ROOT" -B "$TIDESPH_BUILD" -DCMAKE_BUILD_TYPE=Release ${TIDESPH_CMAKE_ARGS:-} >&2 || exit 1
  fi
  cmake --build "$TIDESPH_BUILD" -j "$(nproc)" >&2 || { echo "run: build failed" >&2; exit 1; }
}

# Open MPI refuses root unless told; these machines run everything as root.
if [ "$(id -u)" -eq 0 ]; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi

# mpirun with P ranks, oversubscribing only when the machine has fewer cores than ranks.
tidesph_mpirun() {
  local ranks=$1
  shift
  local extra=()
  [ "$(nproc)" -lt "$ranks" ] && extra=(--oversubscribe)
  mpirun "${extra[@]}" -np "$ranks" "$@"
}

tidesph_install_packages
tidesph_build
