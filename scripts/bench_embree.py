"""The embree matrix of scripts/bench.py (issue 14, section 2): swell's traversal against Embree 3.

Runs build/tests/benchmarks/traversal_bench (built only where Embree 3 is installed: Debian's
libembree-dev), which records the ray sets swell traces in one batch of the bunny in the box,
Sponza and a generated 1M-triangle mesh, and traces each with swell's kernels on every installed
OpenCL implementation (PoCL, and Intel's CPU runtime where scripts/setup.sh installed it; or the
devices of --devices) and with Embree on as many threads, in interleaved rounds. Writes
out/bench/embree.json (the bench's own report: {"sets": [{"scene", "rays", "kind",
"swell_rays_per_s", "embree_rays_per_s", "ratio", "implementations": [{"platform", "ratio",
...}], ...}]}, the top-level fields of the first device), embree.md (the tables, also printed) and
embree.png (the bar plot).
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


def implementations_table(report):
    """Issue 37's twelve ratios: swell / Embree single rays per set, on each implementation, and
    the best of them per set; empty when only one device ran."""
    devices = report.get("devices", [])
    if len(devices) < 2:
        return []
    names = [d["platform"] for d in devices]
    lines = ["swell's rays/s over Embree's rtcIntersect1/rtcOccluded1 (default flags) on each "
             "implementation, the same rays against the same Embree runs in every round; median "
             "of the per-round ratios (min-max), target 1.0 on every set (issue 37)", "",
             "| scene | kind | rays | Embree 1 M rays/s | " +
             " | ".join(f"{n}: M rays/s | {n}: ratio" for n in names) + " | best |",
             "|---|---|---:|---:|" + "---:|---:|" * len(names) + "---|"]
    for s in report["sets"]:
        impls = s["implementations"]
        best = max(impls, key=lambda i: i["ratio"])
        met = "met" if best["ratio"] >= s["target"] else "missed"
        cells = " | ".join(f"{i['swell_rays_per_s'] / 1e6:.2f} | {i['ratio']:.2f} "
                           f"({i['ratio_min']:.2f}-{i['ratio_max']:.2f})" for i in impls)
        lines.append(f"| {s['scene']} | {s['kind']} | {s['rays']} | "
                     f"{s['embree_rays_per_s'] / 1e6:.2f} | {cells} | {best['platform']} "
                     f"{best['ratio']:.2f} ({met}) |")
    return lines + [""]


def table(report):
    lines = implementations_table(report) + [f"swell on {report['device']} against Embree {report['embree_version']} "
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
            label=f"swell ({report.get('platform', report['device'])})")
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
    n_impl = len(sets[0].get("implementations", [None]))
    bw = 0.7 / n_impl
    for k in range(n_impl):
        rows = [s["implementations"][k] if "implementations" in s else s for s in sets]
        name = rows[0].get("platform", report["device"])
        err = [[r["ratio"] - r["ratio_min"] for r in rows],
               [r["ratio_max"] - r["ratio"] for r in rows]]
        bottom.bar([i + (k - (n_impl - 1) / 2) * bw for i in x], [r["ratio"] for r in rows], bw,
                   yerr=err, capsize=3,
                   label=f"swell on {name} / Embree single-ray (per-round range)")
    bottom.scatter(list(x), [s["target"] for s in sets], marker="_", s=400, color="red",
                   label="target", zorder=3)
    bottom.axhline(1.0, color="grey", lw=0.5)
    bottom.set_ylabel("ratio")
    bottom.legend(fontsize=8)
    bottom.set_xticks(list(x))
    bottom.set_xticklabels(labels, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def run(build_dir, out_dir, repeat, devices=None):
    """`devices`: a swell --device list for the kernels (default: the default device)."""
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
                             "--candidate-bvh", "spatial_alpha=1e-5",
                             *(["--devices", devices] if devices else [])])
    if not out.exists():
        print(f"bench: {exe} wrote no report (exit {result.returncode})", file=sys.stderr)
        return result.returncode or 1
    report = json.loads(out.read_text())
    lines = table(report)
    (Path(out_dir) / "embree.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    plot(report, Path(out_dir) / "embree.png")
    return result.returncode
