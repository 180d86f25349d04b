#!/usr/bin/env bash
# LeakSanitizer on a full render of the Cornell box with the AddressSanitizer build
# (build-sanitize/, made by ./scripts/test.sh --sanitize if missing). Leaks inside the OpenCL
# driver are suppressed (scripts/lsan.supp); any leak in swell's own code fails the script.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
swell_build_sanitize
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$SWELL_ROOT/scripts/lsan.supp:print_suppressions=1"
set +e
"$SWELL_BUILD_DIR/swell" render "$SWELL_ROOT/scenes/cornell-box/cornell-box.json" \
  --spp 16 --width 128 --height 128 -o "$out/a.png" -o "$out/a.exr" \
  --stats-json "$out/s.json" --checkpoint "$out/c.ck" -q >"$out/stdout" 2>"$out/stderr"
rc=$?
set -e
cat "$out/stderr" | grep -v "^rendering" || true
if [ "$rc" != 0 ] || grep -q "ERROR: LeakSanitizer" "$out/stderr"; then
  echo "leakcheck: leaks (or an error) in a full render, exit $rc" >&2
  exit 1
fi
echo "leakcheck: no leaks outside the OpenCL driver in a full render (128x128, 16 spp)"
