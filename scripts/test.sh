#!/usr/bin/env bash
# Installs what is missing, builds Release into build/ and runs the whole test suite with ctest.
# Extra arguments go to ctest (e.g. -R bvh).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
swell_build
cd "$SWELL_BUILD_DIR"
ctest --output-on-failure "$@"
