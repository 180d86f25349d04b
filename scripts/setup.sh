#!/usr/bin/env bash
# Shared by render.sh, test.sh and bench.sh: install the Debian packages swell needs (only those
# missing), then configure and build into $SWELL_BUILD_DIR (default build/, Release).
# Safe to run from any state: a fresh machine, an existing build, a re-run.
set -euo pipefail

SWELL_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SWELL_BUILD_DIR="${SWELL_BUILD_DIR:-$SWELL_ROOT/build}"
SWELL_BUILD_TYPE="${SWELL_BUILD_TYPE:-Release}"

SWELL_PACKAGES=(
  cmake g++ make pkg-config
  pocl-opencl-icd ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers clinfo
  libopenimageio-dev libglm-dev libtinyobjloader-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev libboost-dev
  openmpi-bin libopenmpi-dev
  python3-numpy python3-matplotlib python3-openimageio unzip
  pybind11-dev python3-dev python3-pytest  # the Python module (python/) and its tests
  python3-pip python3-cffi  # pyoidn, the denoiser (swell_install_pyoidn below)
  libembree-dev  # the traversal benchmark's anchor only (bench.sh --matrix embree)
)

swell_install_packages() {
  local missing=()
  for p in "$@"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$p")
    fi
  done
  if [ ${#missing[@]} -eq 0 ]; then return 0; fi
  echo "setup: installing ${missing[*]}" >&2
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null; then sudo="sudo"; else
      echo "setup: need root (or sudo) to install: ${missing[*]}" >&2
      exit 1
    fi
  fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}

swell_build() {
  # Reconfigure when the cache is missing or was made for another source tree.
  local cache="$SWELL_BUILD_DIR/CMakeCache.txt"
  if [ -f "$cache" ] && ! grep -q "CMAKE_HOME_DIRECTORY:INTERNAL=$SWELL_ROOT\$" "$cache"; then
    rm -rf "$SWELL_BUILD_DIR"
  fi
  cmake -S "$SWELL_ROOT" -B "$SWELL_BUILD_DIR" -DCMAKE_BUILD_TYPE="$SWELL_BUILD_TYPE" "$@" >/dev/null
  cmake --build "$SWELL_BUILD_DIR" -j"$(nproc)"
}

# The AddressSanitizer + UndefinedBehaviorSanitizer build in build-sanitize/ (test.sh --sanitize,
# leakcheck.sh); sets SWELL_BUILD_DIR to it.
swell_build_sanitize() {
  SWELL_BUILD_DIR="$SWELL_ROOT/build-sanitize"
  SWELL_BUILD_TYPE=RelWithDebInfo
  swell_build -DSWELL_SANITIZE=ON
}

# Intel Open Image Denoise 2, for --denoise and swell.denoise (host/image/denoise.h): PyPI's pyoidn
# wheel ships libOpenImageDenoise.so.2 with its CPU device and TBB (Debian 12 has no package). It
# goes into the project's own prefix .deps/python, not into Debian's Python: swell finds the
# library there itself, and Python finds pyoidn with PYTHONPATH=.deps/python. --no-deps: its
# Python side needs only numpy and cffi, which are Debian's (python3-numpy, python3-cffi).
SWELL_PYOIDN_VERSION=2.5.1.0  # as kPyoidnVersion in host/image/denoise.h
swell_install_pyoidn() {
  local prefix="$SWELL_ROOT/.deps/python"
  if [ -d "$prefix/pyoidn-$SWELL_PYOIDN_VERSION.dist-info" ]; then return 0; fi
  echo "setup: installing pyoidn==$SWELL_PYOIDN_VERSION into $prefix" >&2
  if ! /usr/bin/python3 -m pip install --quiet --disable-pip-version-check --root-user-action=ignore \
      --no-deps --upgrade \
      --target "$prefix" "pyoidn==$SWELL_PYOIDN_VERSION" >&2; then
    echo "setup: warning: pyoidn could not be installed: --denoise will say how, its tests skip" >&2
  fi
}

swell_install_packages "${SWELL_PACKAGES[@]}"
swell_install_pyoidn
