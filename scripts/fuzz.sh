#!/usr/bin/env bash
# Fuzzes the OBJ/MTL loader (with the BVH builder behind it), the glTF loader, the JSON scene
# parser and the checkpoint reader with libFuzzer, each for a bounded time, starting from the malformed-input
# corpus, the project's scene files, the Cornell boxes of ../shared/scenes (read in place) and the
# valid checkpoints of tests/fuzz/seeds. Builds with clang into
# build-fuzz/. Prints executions and crashes per target; a crash prints the sanitizer's summary and
# the input, leaves the input in build-fuzz/crashes/<target>/ and makes the script fail.
#   ./scripts/fuzz.sh [SECONDS per target, default 60]
# libFuzzer's seed is fixed (SWELL_FUZZ_SEED, default 1), so CI explores the same inputs first on
# every run; set another seed, or run longer, to search further.
set -euo pipefail
seconds="${1:-60}"
export SWELL_BUILD_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/build-fuzz"
export SWELL_BUILD_TYPE=RelWithDebInfo
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
swell_install_packages clang libclang-rt-dev
swell_build -DCMAKE_CXX_COMPILER=clang++ -DSWELL_BUILD_FUZZERS=ON -DSWELL_BUILD_TESTS=OFF

# libFuzzer writes the inputs it finds into its first corpus folder, and most of those are mutated
# copies of the seeds, the public scenes of ../shared included. So that folder is a temporary one
# outside the project, removed when the script ends; build-fuzz/ keeps only crashing inputs.
# (Earlier versions kept it in build-fuzz/corpus, which is deleted here.)
rm -rf "$SWELL_BUILD_DIR/corpus"
work="$(mktemp -d -t swell-fuzz.XXXXXX)"
trap 'rm -rf "$work"' EXIT

# fuzz TARGET SEED...: a seed file (the project's own) is copied into the target's writable corpus;
# a seed folder is handed to libFuzzer as a read-only corpus, which it reads but never writes, so
# the public scenes are read from ../shared where they live.
fuzz() {
  local target="$1"
  shift
  local corpus="$work/corpus/$target" crashes="$SWELL_BUILD_DIR/crashes/$target"
  local seed_dirs=()
  mkdir -p "$corpus" "$crashes"
  for seed in "$@"; do
    if [ -d "$seed" ]; then
      seed_dirs+=("$seed")
    elif [ -f "$seed" ]; then
      cp "$seed" "$corpus/"
    fi
  done
  local log="$SWELL_BUILD_DIR/$target.log"
  set +e
  ASAN_OPTIONS=detect_leaks=1 "$SWELL_BUILD_DIR/$target" -max_total_time="$seconds" \
    -seed="${SWELL_FUZZ_SEED:-1}" \
    -artifact_prefix="$crashes/" -print_final_stats=1 -max_len=65536 "$corpus" "${seed_dirs[@]}" >"$log" 2>&1
  local rc=$?
  set -e
  local execs
  execs=$(grep -E "stat::number_of_executed_units" "$log" | awk '{print $2}')
  local found
  found=$(find "$crashes" -type f | wc -l)
  echo "fuzz: $target: ${execs:-?} executions in ${seconds} s, $found crashing input(s), exit $rc"
  # A CI run leaves nothing behind but its output: print what failed and the input itself, so a
  # crash found on a clean clone can be reproduced (`build-fuzz/TARGET FILE` runs one input).
  if [ "$rc" != 0 ] || [ "$found" != 0 ]; then
    grep -E "^(==[0-9]+==ERROR|SUMMARY|    #[0-9] )" "$log" | head -n 20 || true
    for f in $(find "$crashes" -type f | head -n 3); do
      echo "fuzz: $f ($(stat -c %s "$f") bytes), base64 (first 4 KiB):"
      head -c 4096 "$f" | base64
    done
  fi
  [ "$rc" = 0 ] && [ "$found" = 0 ]
}

# with_mtl FOLDER OBJ...: fuzz_obj reads an OBJ, a NUL byte and its MTL as one input; this writes
# that input into FOLDER for each OBJ whose first mtllib names a file beside it, so the MTL cases
# of the corpus (and the Cornell boxes' glossy, mirror and glass materials) are seeds too.
with_mtl() {
  local out="$1"
  shift
  mkdir -p "$out"
  for obj in "$@"; do
    [ -f "$obj" ] || continue
    local lib
    lib=$(sed -n 's/^[[:space:]]*mtllib[[:space:]]\{1,\}\([^#\r]*\).*/\1/p' "$obj" | head -n 1 |
      sed 's/[[:space:]]*$//') || true
    [ -n "$lib" ] && [ -f "$(dirname "$obj")/$lib" ] || continue
    # The OBJ's first 400 lines, so that the MTL fits in -max_len (a face only refers to vertices
    # before it, so the lines kept are an OBJ of their own).
    { head -n 400 "$obj"; printf '\0'; cat "$(dirname "$obj")/$lib"; } \
      >"$out/$(basename "$obj").with-mtl" || true
  done
}

root="$SWELL_ROOT"
status=0
with_mtl "$work/with-mtl" "$root"/tests/corpus/*.obj "$root"/../shared/scenes/cornell-box/*.obj
fuzz fuzz_obj "$root"/tests/corpus/*.obj "$work"/with-mtl/* "$root"/../shared/scenes/cornell-box ||
  status=1
# The glTF corpus, the hand-written seeds and the shared samples that fit -max_len (their JSON; the
# .bin files they name are not read, so the loader's "cannot read" paths are seeds too).
fuzz fuzz_gltf "$root"/tests/corpus/gltf_* "$root"/tests/fuzz/seeds/*.gltf "$root"/tests/fuzz/seeds/*.glb \
  "$root"/../shared/scenes/gltf-samples/*/*.gltf || status=1
fuzz fuzz_scene_json "$root"/tests/corpus/*.json "$root"/scenes/*/*.json || status=1
fuzz fuzz_checkpoint "$root"/tests/fuzz/seeds/*.ck "$root"/tests/corpus/*.ck || status=1
exit $status
