#!/usr/bin/env bash
# Installs what is missing, builds Release into build/, renders the default Cornell box to
# out/cornell-box.png and out/cornell-box.exr and prints the per-kernel throughput table.
# Extra arguments go to `swell render` (e.g. --spp 256 --device basic).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
swell_build
# The default scene reads CornellBox-Original from ../shared/scenes (public scenes are read from
# there, not copied into the project).
if [ ! -f "$SWELL_ROOT/../shared/scenes/cornell-box/CornellBox-Original.obj" ]; then
  echo "render.sh: the default scene needs $SWELL_ROOT/../shared/scenes/cornell-box/CornellBox-Original.obj," \
    "which is absent; render another scene with: $SWELL_BUILD_DIR/swell render SCENE" >&2
  exit 1
fi
mkdir -p "$SWELL_ROOT/out"
cd "$SWELL_ROOT"
"$SWELL_BUILD_DIR/swell" render scenes/cornell-box/cornell-box.json \
  --output out/cornell-box.png --output out/cornell-box.exr \
  --stats-json out/cornell-box-stats.json "$@"
