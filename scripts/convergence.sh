#!/usr/bin/env bash
# The importance-sampling study: installs what is missing, builds Release, then renders the
# Cornell box with uniform+BSDF, cosine+BSDF, cosine+NEE and cosine+MIS, the Glossy box with
# cosine+BSDF, GGX+BSDF, GGX+NEE and GGX+MIS, at 1..1024 spp, and the studio under the sunset sky
# with uniform+BSDF, cosine+BSDF, environment sampling only, MIS and MIS with a uniform sky sampler
# at 1..256 spp, each against a converged reference, and writes CSV, JSON, plots, an image strip
# and relMSE ratios to out/convergence/ (see scripts/convergence.py --help). About 15 minutes on
# 2 cores; --scenes picks some.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
swell_build
exec /usr/bin/python3 "$SWELL_ROOT/scripts/convergence.py" --binary "$SWELL_BUILD_DIR/swell" "$@"
