"""The embree matrix of scripts/bench.py (issue 14, section 2): swell's traversal against Embree 3.

Runs build/tests/benchmarks/traversal_bench (built only where Embree 3 is installed: Debian's
libembree-dev), which records the ray sets swell traces in one batch of the bunny in the box,
Sponza and a generated 1M-triangle mesh, and traces each with swell's kernels on PoCL and with
Embree on as many threads, in interleaved rounds. Writes out/bench/embree.json (the bench's own
report: {"sets": [{"scene", "rays", "kind", "swell_rays_per_s", "embree_rays_per_s", "ratio",
...}]}), embree.md (the table, also printed) and embree.png (the bar plot).
"""
import json
import subprocess
import sys
from pathlib import Path


def sbvh(s):
    """The SBVH columns of a set: its ratio to Embree (target met or not) and its gain."""
    if "candidate_ratio" not in s:
        return " | |"
    met = "met" if s["candidate_ratio"] >= s["target"] else "missed"
    return (f"{s['candidate_ratio']:.2f} ({met}) | {s['candidate_over_swell']:.2f} "
            f"({s['candidate_over_swell_min']:.2f}-{s['candidate_over_swell_max']:.2f}) "
            f"{s['candidate_mismatches']} differing |")


def table(report):
    lines = [f"swell on {report['device']} against Embree {report['embree_version']} "
             f"({report['embree_quality']} quality) on {report['threads']} threads, "
             f"{report['rounds']} interleaved rounds; ratio = swell / Embree rays/s, median of the "
             "per-round ratios (min-max). Embree 1: rtcIntersect1/rtcOccluded1 with Embree's "
             "default flags (the bar); Cycles' flags: COMPACT | ROBUST; Embree 8: 8-ray packets "
             "(coherent-context flag on the primary and shadow sets), as Mitsuba 3 traces every "
             "ray; SBVH: swell's BVH with spatial splits (swell render --spatial-splits), traced "
             "in the same rounds",
             "",
             "| scene | kind | rays | swell M rays/s | Embree 1 M rays/s | ratio (range) | target | "
             "Cycles' flags M rays/s | swell / Cycles' (range) | "
             "Embree 8 M rays/s | swell / Embree 8 (range) | mismatches (default, Cycles') | "
             "SBVH / Embree 1 | SBVH / swell (range) |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for s in report["sets"]:
        e8 = (f"{s['embree8_rays_per_s'] / 1e6:.2f} | {s['ratio8']:.2f} "
              f"({s['ratio8_min']:.2f}-{s['ratio8_max']:.2f})")
        met = "met" if s["meets_target"] else "missed"
        lines.append(f"| {s['scene']} | {s['kind']} | {s['rays']} | "
                     f"{s['swell_rays_per_s'] / 1e6:.2f} | {s['embree_rays_per_s'] / 1e6:.2f} | "
                     f"{s['ratio']:.2f} ({s['ratio_min']:.2f}-{s['ratio_max']:.2f}) | "
                     f"{s['target']:.1f} ({met}) | {s['embree_cycles_rays_per_s'] / 1e6:.2f} | "
                     f"{s['ratio_cycles']:.2f} ({s['ratio_cycles_min']:.2f}-"
                     f"{s['ratio_cycles_max']:.2f}) | {e8} | {s['mismatches']}, "
                     f"{s['mismatches_cycles']} | {sbvh(s)}")
    return lines


def plot(report, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sets = report["sets"]
    labels = [f"{s['scene']}\n{s['kind']}" for s in sets]
    x = range(len(sets))
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(max(8, 0.9 * len(sets)), 8), sharex=True)
    w = 0.21
    top.bar([i - 1.5 * w for i in x], [s["swell_rays_per_s"] / 1e6 for s in sets], w,
            label="swell (PoCL)")
    top.bar([i - 0.5 * w for i in x], [s["embree_rays_per_s"] / 1e6 for s in sets], w,
            label="Embree rtcIntersect1 (default flags)")
    top.bar([i + 0.5 * w for i in x], [s["embree_cycles_rays_per_s"] / 1e6 for s in sets], w,
            label="Embree rtcIntersect1 (Cycles' flags)")
    top.bar([i + 1.5 * w for i in x], [s["embree8_rays_per_s"] / 1e6 for s in sets], w,
            label="Embree rtcIntersect8 (8-ray packets, as Mitsuba 3 traces)")
    top.set_ylabel("M rays/s")
    top.legend(fontsize=8)
    top.set_title(f"Traversal on {report['threads']} threads: swell against Embree "
                  f"{report['embree_version']}")
    ratios = [s["ratio"] for s in sets]
    err = [[s["ratio"] - s["ratio_min"] for s in sets], [s["ratio_max"] - s["ratio"] for s in sets]]
    bottom.bar(list(x), ratios, 0.5, yerr=err, capsize=3, color="tab:blue",
               label="swell / Embree single-ray (per-round range)")
    bottom.scatter(list(x), [s["target"] for s in sets], marker="_", s=400, color="red",
                   label="target", zorder=3)
    bottom.axhline(1.0, color="grey", lw=0.5)
    bottom.set_ylabel("ratio")
    bottom.legend(fontsize=8)
    bottom.set_xticks(list(x))
    bottom.set_xticklabels(labels, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def run(build_dir, out_dir, repeat):
    exe = Path(build_dir) / "tests/benchmarks/traversal_bench"
    if not exe.exists():
        print(f"bench: {exe} is not built: it needs Embree 3 (apt-get install libembree-dev, "
              "then build again)", file=sys.stderr)
        return 1
    out = Path(out_dir) / "embree.json"
    if out.exists():
        out.unlink()
    rounds = max(5, repeat)
    # The SBVH (--spatial-splits) as the candidate BVH, so one run measures both BVHs.
    result = subprocess.run([str(exe), "--rounds", str(rounds), "--json", str(out),
                             "--candidate-bvh", "spatial_alpha=1e-5"])
    if not out.exists():
        print(f"bench: {exe} wrote no report (exit {result.returncode})", file=sys.stderr)
        return result.returncode or 1
    report = json.loads(out.read_text())
    lines = table(report)
    (Path(out_dir) / "embree.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    plot(report, Path(out_dir) / "embree.png")
    return result.returncode
