#!/usr/bin/env bash
# Scaling of an MPI job on one machine: 1 rank with N PoCL threads against N ranks with 1 thread
# each (and the same render without mpirun), in interleaved rounds (a shared machine's speed swings; each round runs both), with the
# median paths/s of each, the ratio per round, and the costs of the chunk requests and film
# transfers from rank 0's stats JSON.
#   scripts/mpi_scaling.sh [ROUNDS] [extra swell render options]
# Environment: SWELL_BUILD_DIR (default build/), RANKS (default: the number of cores).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${SWELL_BUILD_DIR:-$ROOT/build}"
ROUNDS="${1:-5}"
shift || true
RANKS="${RANKS:-$(nproc)}"
OUT="$ROOT/out/mpi_scaling"
mkdir -p "$OUT"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
SCENE="$ROOT/scenes/cornell-box/cornell-box.json"
ARGS=(render "$SCENE" --width 512 --height 512 --spp 32 --chunk-spp 1 -q -o "$OUT/img.exr" "$@")

for round in $(seq 1 "$ROUNDS"); do
  # The same render without mpirun (one process, no chunks): what the chunked path costs.
  POCL_MAX_PTHREAD_COUNT=$RANKS "$BUILD/swell" "${ARGS[@]}" --stats-json "$OUT/alone-$round.json" \
    >/dev/null
  POCL_MAX_PTHREAD_COUNT=$RANKS mpirun --oversubscribe --bind-to none -np 1 "$BUILD/swell" "${ARGS[@]}" \
    --stats-json "$OUT/one-$round.json" >/dev/null
  POCL_MAX_PTHREAD_COUNT=1 mpirun --oversubscribe --bind-to none -x POCL_MAX_PTHREAD_COUNT -np "$RANKS" \
    "$BUILD/swell" "${ARGS[@]}" --stats-json "$OUT/many-$round.json" >/dev/null
done

python3 - "$OUT" "$ROUNDS" "$RANKS" <<'PY'
import json, statistics, sys
out, rounds, ranks = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
alone = [json.load(open(f"{out}/alone-{r}.json")) for r in range(1, rounds + 1)]
pa = [j["paths_per_s"] / 1e6 for j in alone]
one = [json.load(open(f"{out}/one-{r}.json")) for r in range(1, rounds + 1)]
many = [json.load(open(f"{out}/many-{r}.json")) for r in range(1, rounds + 1)]
p1 = [j["paths_per_s"] / 1e6 for j in one]
pn = [j["paths_per_s"] / 1e6 for j in many]
ratios = [b / a for a, b in zip(p1, pn)]
chunked = [b / a for a, b in zip(pa, p1)]
print(f"no mpirun, {ranks} threads: median {statistics.median(pa):.3f} M paths/s "
      f"(rounds {min(pa):.3f}..{max(pa):.3f})")
print(f"1 rank x {ranks} threads: median {statistics.median(p1):.3f} M paths/s "
      f"(rounds {min(p1):.3f}..{max(p1):.3f})")
print(f"{ranks} ranks x 1 thread: median {statistics.median(pn):.3f} M paths/s "
      f"(rounds {min(pn):.3f}..{max(pn):.3f})")
print(f"1 rank / no mpirun per round: median {statistics.median(chunked):.3f} "
      f"(range {min(chunked):.3f}..{max(chunked):.3f})")
print(f"{ranks} ranks / 1 rank per round: median {statistics.median(ratios):.3f} "
      f"(range {min(ratios):.3f}..{max(ratios):.3f}); ratio of medians "
      f"{statistics.median(pn) / statistics.median(p1):.3f}")
m = many[-1]["mpi"]
red = m["reduce"]
print(f"last {ranks}-rank run: {m['chunks']} chunks of {m['chunk_samples']} samples, "
      f"{m['film_bytes_per_full_chunk']} bytes per chunk film")
for r in m["ranks"]:
    req, films = r["chunk_requests"], r["films_sent"]
    print(f"  rank {r['rank']}: {r['chunks']} chunks, busy {r['busy_s']:.2f} s; requests "
          f"{req['count']} mean {req['mean_ms']:.3f} ms max {req['max_ms']:.3f} ms; films sent "
          f"{films['count']} ({films['bytes']} bytes) mean {films['mean_ms']:.3f} ms max "
          f"{films['max_ms']:.3f} ms")
fr, fs, r0 = red["films_received"], red["films_summed"], red["rank0_films_summed"]
print(f"  rank 0: received {fr['count']} films ({fr['bytes']} bytes) mean {fr['mean_ms']:.3f} ms "
      f"max {fr['max_ms']:.3f} ms; summed them in mean {fs['mean_ms']:.3f} ms; its own "
      f"{r0['count']} in mean {r0['mean_ms']:.3f} ms; served {red['chunk_requests_served']['count']} "
      f"requests in mean {red['chunk_requests_served']['mean_ms']:.3f} ms")
print(f"  wall {m['wall_s']:.2f} s")
PY
