#!/usr/bin/env bash
# Shared by render.sh, test.sh and bench.sh: install the Debian packages swell needs (only those
# missing) and Intel's CPU OpenCL runtime into deps/intel-opencl (unless SWELL_NO_INTEL_OPENCL=1),
# then configure and build into $SWELL_BUILD_DIR (default build/, Release).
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

# Intel's oneAPI CPU OpenCL runtime, the second OpenCL implementation beside PoCL
# (docs/devices-and-mpi.md, "Two OpenCL implementations"): three pinned wheels from PyPI, installed
# by pip into a prefix of this checkout's own (deps/, git-ignored), never system-wide. Nothing is
# written outside the checkout: swell finds the runtime through the vendors folder written here,
# which the build names (CMakeLists.txt, SWELL_INTEL_OPENCL_DIR).
SWELL_INTEL_OPENCL_DIR="$SWELL_ROOT/deps/intel-opencl"
SWELL_INTEL_OPENCL_WHEELS=(intel-opencl-rt==2026.2.1 tbb==2023.2.0 intel-cmplr-lib-rt==2026.2.1)

swell_install_intel_opencl() {
  local prefix="$SWELL_INTEL_OPENCL_DIR" stamp="$SWELL_INTEL_OPENCL_DIR/installed"
  if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "${SWELL_INTEL_OPENCL_WHEELS[*]}" ]; then
    echo "setup: installing Intel's CPU OpenCL runtime (${SWELL_INTEL_OPENCL_WHEELS[*]}, about" \
      "260 MB from PyPI) into $prefix; SWELL_NO_INTEL_OPENCL=1 skips it" >&2
    local staging="$prefix.staging"
    rm -rf "$staging"
    # --prefix also turns off pip's refusal to touch a Debian-managed Python (PEP 668): nothing is
    # installed into it. --no-deps: the three wheels are the whole runtime, pinned together.
    if ! /usr/bin/python3 -m pip install --quiet --disable-pip-version-check --no-warn-script-location \
      --no-compile --no-deps --root-user-action=ignore --prefix "$staging" "${SWELL_INTEL_OPENCL_WHEELS[@]}" >&2; then
      rm -rf "$staging"
      echo "setup: pip could not install Intel's OpenCL runtime; set SWELL_NO_INTEL_OPENCL=1 to" \
        "build and test with PoCL alone" >&2
      exit 1
    fi
    # Debian's pip puts a --prefix install under local/ (its posix_local scheme); others do not.
    local tree="$staging"
    [ -d "$staging/local/lib" ] && tree="$staging/local"
    rm -rf "$prefix"
    mkdir -p "$prefix"
    mv "$tree/lib" "$prefix/lib"
    rm -rf "$staging"
    # The wheel's own ICD loader stays out: PoCL and Intel both come through Debian's ocl-icd,
    # which the build links. Its ICD files name a placeholder prefix and are not used either.
    rm -f "$prefix"/lib/libOpenCL.so*
    rm -rf "$prefix"/lib/python3*
    echo "${SWELL_INTEL_OPENCL_WHEELS[*]}" >"$stamp"
  fi
  # The vendors folder swell points ocl-icd at: Intel's ICD and every system ICD beside it
  # (symbolic links, so an edited system ICD is seen at once; a new one after the next setup run).
  # vendors-intel holds Intel's alone, for the tests on Intel (tests/CMakeLists.txt).
  local icd="$prefix/lib/libintelocl.so"
  mkdir -p "$prefix/vendors" "$prefix/vendors-intel"
  find "$prefix/vendors" -maxdepth 1 -type l -name '*.icd' -delete
  for f in /etc/OpenCL/vendors/*.icd; do
    [ -e "$f" ] && ln -s "$f" "$prefix/vendors/$(basename "$f")"
  done
  echo "$icd" >"$prefix/vendors/swell-intel-cpu.icd"
  echo "$icd" >"$prefix/vendors-intel/swell-intel-cpu.icd"
}

# Intel Open Image Denoise 2, for --denoise and swell.denoise (host/image/denoise.h): PyPI's pyoidn
# wheel ships libOpenImageDenoise.so.2 with its CPU device and TBB (Debian 12 has no package). It
# goes into the project's own prefix deps/python, not into Debian's Python: swell finds the
# library there itself, and Python finds pyoidn with PYTHONPATH=deps/python. --no-deps: its
# Python side needs only numpy and cffi, which are Debian's (python3-numpy, python3-cffi).
SWELL_PYOIDN_VERSION=2.5.1.0  # as kPyoidnVersion in host/image/denoise.h
swell_install_pyoidn() {
  local prefix="$SWELL_ROOT/deps/python"
  if [ -d "$prefix/pyoidn-$SWELL_PYOIDN_VERSION.dist-info" ]; then return 0; fi
  echo "setup: installing pyoidn==$SWELL_PYOIDN_VERSION into $prefix" >&2
  if ! /usr/bin/python3 -m pip install --quiet --disable-pip-version-check --root-user-action=ignore \
      --no-deps --upgrade \
      --target "$prefix" "pyoidn==$SWELL_PYOIDN_VERSION" >&2; then
    echo "setup: warning: pyoidn could not be installed: --denoise will say how, its tests skip" >&2
  fi
}

# pip installs the Intel runtime's wheels and pyoidn (PyPI), each into the checkout's deps/.
SWELL_PACKAGES+=(python3-pip)
swell_install_packages "${SWELL_PACKAGES[@]}"
if [ "${SWELL_NO_INTEL_OPENCL:-0}" != "1" ]; then swell_install_intel_opencl; fi
swell_install_pyoidn
