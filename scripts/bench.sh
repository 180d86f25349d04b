#!/usr/bin/env bash
# Installs what is missing, builds Release into build/, then runs the benchmark matrix and writes
# out/bench/bench.json, out/bench/bench.md (and plots for the standard matrix).
#   ./scripts/bench.sh                     the Cornell box benchmark (512x512, 64 spp, 8 bounces)
#   ./scripts/bench.sh --matrix standard   every scene, device, integrator and sweep
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
swell_build
exec /usr/bin/python3 "$SWELL_ROOT/scripts/bench.py" --binary "$SWELL_BUILD_DIR/swell" "$@"
