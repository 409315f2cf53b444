# shellcheck shell=bash
# Shared set-up for scripts/test and scripts/demo (sourced, not run).
#
# Environment overrides (all optional):
#   POWDEM_BUILD_DIR     main build tree            (default: <repo>/build)
#   POWDEM_JOBS          parallel build jobs        (default: nproc)
#   POWDEM_SKIP_APT=1    do not check/install the apt packages below

# The Debian 12 packages powdem's build, tests, examples and benchmarks need. The one list.
POWDEM_APT_PACKAGES=(
  cmake g++ make
  libeigen3-dev libboost-dev
  catch2 libbenchmark-dev libcli11-dev nlohmann-json3-dev
  python3-matplotlib parallel
  python3-ase python3-meshio  # real readers of the LAMMPS dump and VTK files in the io tests
  doxygen   # the HTML reference: the `docs` target and its test powdem.docs
  libtomlplusplus-dev  # toml++ 3.3: the tools' scene files
  # The fuzz stage (fuzz/, POWDEM_BUILD_FUZZERS): clang and the libFuzzer runtime behind
  # -fsanitize=fuzzer, libclang_rt.fuzzer-x86_64.a, which is in libclang-rt-14-dev (only a
  # Recommends of clang, and the install below skips recommends); libfuzzer-14-dev is the
  # standalone libFuzzer.a of the same release.
  clang libclang-rt-14-dev libfuzzer-14-dev
  # The LAMMPS plugin (integrations/lammps): its LAMMPS is built from Debian's source package
  # (apt-get source needs dpkg-dev) with Open MPI. build-lammps checks these itself when run alone.
  openmpi-bin libopenmpi-dev dpkg-dev
)

POWDEM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
POWDEM_BUILD_DIR="${POWDEM_BUILD_DIR:-$POWDEM_ROOT/build}"
POWDEM_JOBS="${POWDEM_JOBS:-$(nproc 2>/dev/null || echo 2)}"

powdem_log() {
  printf '\n==> %s\n' "$*"
}

# Print the packages of POWDEM_APT_PACKAGES that dpkg does not list as installed.
powdem_missing_packages() {
  local pkg status
  for pkg in "${POWDEM_APT_PACKAGES[@]}"; do
    status="$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null || true)"
    if [[ "$status" != "installed" ]]; then
      printf '%s\n' "$pkg"
    fi
  done
}

# Install the missing packages only; touch nothing (not even apt-get update) when all are there.
powdem_ensure_packages() {
  if [[ "${POWDEM_SKIP_APT:-0}" == 1 ]]; then
    powdem_log "Skipping the apt package check (POWDEM_SKIP_APT=1)"
    return 0
  fi
  if ! command -v dpkg-query >/dev/null 2>&1; then
    powdem_log "dpkg-query not found: not a Debian system, assuming these are installed: ${POWDEM_APT_PACKAGES[*]}"
    return 0
  fi
  local missing
  mapfile -t missing < <(powdem_missing_packages)
  if ((${#missing[@]} == 0)); then
    powdem_log "All ${#POWDEM_APT_PACKAGES[@]} required apt packages are installed"
    return 0
  fi
  powdem_log "Installing missing apt packages: ${missing[*]}"
  local sudo=()
  if ((EUID != 0)); then
    if command -v sudo >/dev/null 2>&1; then
      sudo=(sudo)
    else
      echo "error: not root and no sudo; install these packages first: ${missing[*]}" >&2
      return 1
    fi
  fi
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
}

# powdem_configure <build dir> [cmake -D... args]
powdem_configure() {
  local dir="$1"
  shift
  powdem_log "Configuring $dir $*"
  cmake -S "$POWDEM_ROOT" -B "$dir" "$@"
}

# powdem_build <build dir> [targets...]
powdem_build() {
  local dir="$1"
  shift
  local targets=()
  if (($# > 0)); then
    targets=(--target "$@")
  fi
  powdem_log "Building $dir ${*:-(all)} with $POWDEM_JOBS jobs"
  cmake --build "$dir" --parallel "$POWDEM_JOBS" "${targets[@]}"
}

# The main Release build tree, shared by scripts/test and scripts/demo; extra arguments go to cmake.
powdem_configure_main() {
  powdem_configure "$POWDEM_BUILD_DIR" -DCMAKE_BUILD_TYPE=Release "$@"
}
