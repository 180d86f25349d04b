"""The paired matrix (bench.py --matrix paired --baseline OTHER_BINARY): this build against another
build of swell, on the Cornell box, the bunny in the box and the Sphere box (mirror and glass), at
the benchmark's 512x512, 64 spp, 8 bounces.

Each round renders every scene with both binaries, one right after the other, the order swapped
every round, so a slow spell of a shared machine hits both alike; the ratio of a round is this
build's paths/s over the baseline's, and the figure is the median of the rounds' ratios. Writes
out/bench/paired.json and paired.md.
"""
import json
import statistics
import sys
from pathlib import Path

PAIRED_SCENES = ("cornell-original", "bunny-in-box", "cbox-sphere")


def run(args, base, run_swell, scene_args):
    if not args.baseline:
        sys.exit("bench: --matrix paired needs --baseline BINARY (the build to compare against)")
    binaries = {"this": args.binary, "baseline": args.baseline}
    scenes = [(name, scene_args(name)) for name in PAIRED_SCENES]
    scenes = [(name, a) for name, a in scenes if a is not None]
    ratios = {name: [] for name, _ in scenes}
    seconds = {name: {"this": [], "baseline": []} for name, _ in scenes}
    for rep in range(args.repeat):
        order = ("this", "baseline") if rep % 2 == 0 else ("baseline", "this")
        for name, sargs in scenes:
            pps = {}
            for which in order:
                stats = run_swell(binaries[which], sargs + base)
                pps[which] = stats["paths_per_s"]
                seconds[name][which].append(stats["wall_s"])
            ratios[name].append(pps["this"] / pps["baseline"])
            print(f"bench: round {rep + 1}/{args.repeat} {name}: this/baseline paths/s "
                  f"{ratios[name][-1]:.3f}", file=sys.stderr)
    result = {"binary": str(args.binary), "baseline": str(args.baseline), "rounds": args.repeat,
              "scenes": {name: {"ratio_median": statistics.median(r), "ratios": r,
                                "seconds": seconds[name]}
                         for name, r in ratios.items()}}
    out_dir = Path(args.out)
    (out_dir / "paired.json").write_text(json.dumps(result, indent=2) + "\n")
    lines = [f"paths/s of `{args.binary}` over `{args.baseline}`, {args.repeat} interleaved rounds",
             "", "| scene | median ratio | rounds | median s (this / baseline) |",
             "|---|---:|---|---|"]
    for name, r in ratios.items():
        s = seconds[name]
        lines.append(f"| {name} | {statistics.median(r):.3f} | "
                     f"{', '.join(f'{x:.3f}' for x in r)} | "
                     f"{statistics.median(s['this']):.2f} / {statistics.median(s['baseline']):.2f} |")
    (out_dir / "paired.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0
