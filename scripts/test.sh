#!/usr/bin/env bash
# Installs what is missing, builds Release into build/ and runs the whole test suite with ctest.
#   ./scripts/test.sh              the test suite (extra arguments go to ctest, e.g. -R Furnace)
#   ./scripts/test.sh --sanitize   the same suite built with AddressSanitizer and
#                                  UndefinedBehaviorSanitizer, in build-sanitize/
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
# Only the tests need these: the offline GPU compile check (scripts/gpu_targets.sh).
swell_install_packages clang-15 llvm-15 libclc-15
if [ "${1:-}" = "--sanitize" ]; then
  shift
  swell_build_sanitize
  # Any report fails the test. Leaks are checked by scripts/leakcheck.sh with suppressions for
  # the OpenCL driver, whose caches live until exit.
  export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1:halt_on_error=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
else
  swell_build
fi
cd "$SWELL_BUILD_DIR"
# Tests in parallel, one per core (SWELL_TEST_JOBS overrides): much of the suite is kernel
# compiles, which are single-threaded, and each test process has its own TMPDIR
# (tests/support/test_main.cpp).
ctest --output-on-failure --parallel "${SWELL_TEST_JOBS:-$(nproc)}" "$@"
