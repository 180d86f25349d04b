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
  libopenimageio-dev libglm-dev libtinyobjloader-dev libtinygltf-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libbenchmark-dev libboost-dev
  openmpi-bin libopenmpi-dev
  python3-numpy python3-matplotlib python3-openimageio unzip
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

swell_install_packages "${SWELL_PACKAGES[@]}"
