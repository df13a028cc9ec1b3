# Sourced by run/sim, run/tests, run/bench and run/reproduce: installs what is missing (Debian 12),
# registers the Python package python/tidesph with /usr/bin/python3, then configures and builds
# tidesph in build/ (incrementally: a changed source is rebuilt). Not meant to be run by itself.

TIDESPH_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export TIDESPH_ROOT
TIDESPH_BUILD=${TIDESPH_BUILD:-$TIDESPH_ROOT/build}
TIDESPH_PACKAGES=(g++ make cmake pkg-config openmpi-bin libopenmpi-dev libhdf5-openmpi-dev hdf5-tools
  libeigen3-dev libgsl-dev libgtest-dev libyaml-cpp-dev libcli11-dev clang-format-14
  python3 python3-numpy python3-h5py python3-matplotlib python3-pytest python3-yaml python3-yt)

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
  # TIDESPH_BUILD_TARGETS: only these targets (separated by spaces or lines), where a caller needs
  # no more.
  # The build system is regenerated first: make reads the Makefile before it regenerates it,
  # and an older one may not know a target that the sources now have.
  local targets=()
  local names=()
  read -r -d '' -a names <<<"${TIDESPH_BUILD_TARGETS:-}" || true  # every line; ends at EOF
  for t in ${names[@]+"${names[@]}"}; do targets+=(--target "$t"); done
  if [ ${#targets[@]} -gt 0 ]; then cmake "$TIDESPH_BUILD" >/dev/null || exit 1; fi
  cmake --build "$TIDESPH_BUILD" -j "$(nproc)" ${targets[@]+"${targets[@]}"} >&2 || {
    echo "run: build failed" >&2
    exit 1
  }
}

# `import tidesph` for Debian's python3, from anywhere: a tidesph.pth file naming this checkout's
# python/ folder in its site-packages (the user's own where not root), which is what an editable
# `pip install -e python` would leave. A venv user runs `pip install ./python` instead.
tidesph_register_python() {
  local site want="$TIDESPH_ROOT/python"
  if [ "$(id -u)" -eq 0 ]; then
    site=$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')
  else
    site=$(/usr/bin/python3 -m site --user-site)
  fi
  [ "$(cat "$site/tidesph.pth" 2>/dev/null)" = "$want" ] && return 0
  if mkdir -p "$site" 2>/dev/null && echo "$want" >"$site/tidesph.pth" 2>/dev/null; then
    echo "run: import tidesph now finds $want ($site/tidesph.pth)" >&2
  else
    echo "run: could not write $site/tidesph.pth; run/ still finds the package through PYTHONPATH" >&2
  fi
}

# The scripts under run/ take this checkout's package whatever another checkout registered.
export PYTHONPATH="$TIDESPH_ROOT/python${PYTHONPATH:+:$PYTHONPATH}"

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
tidesph_register_python
tidesph_build
