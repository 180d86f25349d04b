"""The implementations matrix (bench.py --matrix implementations): PoCL against Intel's CPU OpenCL
runtime (docs/devices-and-mpi.md, "Two OpenCL implementations") on the Cornell box, the bunny in
the box, the Sphere box, the studio under the sunset sky and Sponza, every kernel's M items/s and
the whole render's paths/s.

Besides the defaults (8 paths per shade work-item, SWELL_SHADE_LANES=8, and work-groups of 64),
the Cornell box and the bunny also run at 1 lane (what a GPU runs: Intel's compiler vectorises
across work-items itself, so swell's explicit 8-lane code, tuned for PoCL, may not be its best
form there) and at work-groups of 256, on both implementations.

Each round renders every configuration once, PoCL and Intel of one configuration one right after
the other, the order swapped every round, so a slow spell of a shared machine hits both alike. The
figures are the medians over the rounds of Intel's over PoCL's (above 1: Intel faster), per kernel
(M items/s) and for the whole render (paths/s). Writes out/bench/implementations.json, .md and
implementations.png.
"""
import json
import statistics
import sys
from pathlib import Path

SCENES = ("cornell-original", "bunny-in-box", "cbox-sphere", "studio-sunset", "sponza")
SWEEP_SCENES = ("cornell-original", "bunny-in-box")
IMPLEMENTATIONS = ("pocl", "intel")
# (label, extra arguments): the default form first.
VARIANTS = (("lanes 8, wg 64", []),
            ("lanes 1, wg 64", ["--cl-options=-DSWELL_SHADE_LANES=1"]),
            ("lanes 8, wg 256", ["--local-size", "256"]),
            ("lanes 1, wg 256", ["--cl-options=-DSWELL_SHADE_LANES=1", "--local-size", "256"]))
KERNELS = ("raygen", "intersect", "intersect_sorted", "shade_diffuse", "shade_glossy", "shade_glass",
           "shade_escaped", "shadow", "finish_paths", "accumulate")


def configurations(scene_args):
    out = []  # (scene, variant label, scene arguments + variant arguments)
    for scene in SCENES:
        sargs = scene_args(scene)
        if sargs is None:
            print(f"bench: skipping {scene}: scene files are absent", file=sys.stderr)
            continue
        for label, extra in VARIANTS if scene in SWEEP_SCENES else VARIANTS[:1]:
            out.append((scene, label, sargs + extra))
    return out


def ratio(a, b):
    return a / b if b > 0 else float("nan")


def run(args, base, run_swell, scene_args, list_devices):
    names = [name.lower() + " " + platform.lower() for _, platform, name in list_devices()]
    if not any("intel" in n for n in names):
        sys.exit("bench: --matrix implementations needs Intel's CPU OpenCL runtime "
                 "(scripts/setup.sh installs it unless SWELL_NO_INTEL_OPENCL=1)")
    configs = configurations(scene_args)
    # runs[(scene, variant)][implementation] = [stats of each round]
    runs = {(s, v): {i: [] for i in IMPLEMENTATIONS} for s, v, _ in configs}
    for rep in range(args.repeat):
        order = IMPLEMENTATIONS if rep % 2 == 0 else IMPLEMENTATIONS[::-1]
        for scene, variant, cargs in configs:
            for impl in order:
                runs[(scene, variant)][impl].append(run_swell(args.binary,
                                                              cargs + base + ["--device", impl]))
            r = runs[(scene, variant)]
            print(f"bench: round {rep + 1}/{args.repeat} {scene} ({variant}): paths/s PoCL "
                  f"{r['pocl'][-1]['paths_per_s'] / 1e6:.3f} M, Intel "
                  f"{r['intel'][-1]['paths_per_s'] / 1e6:.3f} M", file=sys.stderr)
    results = []
    for (scene, variant), r in runs.items():
        row = {"scene": scene, "variant": variant, "rounds": args.repeat,
               "platforms": {i: r[i][0].get("platform", "") for i in IMPLEMENTATIONS},
               "build_options": {i: r[i][0].get("build_options", "") for i in IMPLEMENTATIONS},
               "paths_per_s": {i: statistics.median(x["paths_per_s"] for x in r[i])
                               for i in IMPLEMENTATIONS},
               "paths_per_s_ratios": [ratio(b["paths_per_s"], a["paths_per_s"])
                                      for a, b in zip(r["pocl"], r["intel"])],
               "kernels": {}}
        row["paths_per_s_ratio"] = statistics.median(row["paths_per_s_ratios"])
        for k in KERNELS:
            if k not in r["pocl"][0]["kernels"]:
                continue
            ips = {i: [x["kernels"][k]["items_per_s"] for x in r[i]] for i in IMPLEMENTATIONS}
            ratios = [ratio(b, a) for a, b in zip(ips["pocl"], ips["intel"])]
            row["kernels"][k] = {"items_per_s": {i: statistics.median(ips[i])
                                                 for i in IMPLEMENTATIONS},
                                 "ratio": statistics.median(ratios), "ratios": ratios}
        results.append(row)
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    report = {"matrix": "implementations", "rounds": args.repeat, "base": base,
              "results": results}
    (out_dir / "implementations.json").write_text(json.dumps(report, indent=2) + "\n")
    lines = [f"Intel over PoCL, medians of {args.repeat} interleaved rounds' ratios (above 1: "
             f"Intel faster); in brackets PoCL's and Intel's median M items/s (M paths/s for the "
             f"whole render). Settings: {' '.join(base)}.", "",
             "| scene | form | whole render | " + " | ".join(KERNELS) + " |",
             "|---|---|---:|" + "---:|" * len(KERNELS)]
    for row in results:
        cells = []
        for k in KERNELS:
            kk = row["kernels"].get(k)
            cells.append("" if kk is None else
                         f"{kk['ratio']:.2f} ({kk['items_per_s']['pocl'] / 1e6:.1f} / "
                         f"{kk['items_per_s']['intel'] / 1e6:.1f})")
        p = row["paths_per_s"]
        lines.append(f"| {row['scene']} | {row['variant']} | {row['paths_per_s_ratio']:.2f} "
                     f"({p['pocl'] / 1e6:.3f} / {p['intel'] / 1e6:.3f}) | " +
                     " | ".join(cells) + " |")
    (out_dir / "implementations.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    plot(results, out_dir / "implementations.png")
    return 0


def plot(results, path):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("bench: matplotlib is missing; no plot", file=sys.stderr)
        return
    rows = [r for r in results if r["variant"] == VARIANTS[0][0]]
    columns = ["whole render"] + list(KERNELS)
    fig, ax = plt.subplots(figsize=(12, 4.5))
    width = 0.8 / max(1, len(rows))
    for n, row in enumerate(rows):
        values = [row["paths_per_s_ratio"]] + [row["kernels"][k]["ratio"] if k in row["kernels"]
                                               else float("nan") for k in KERNELS]
        ax.bar([c + n * width for c in range(len(columns))], values, width, label=row["scene"])
    ax.axhline(1.0, color="black", linewidth=0.8)
    ax.set_xticks([c + 0.4 - width / 2 for c in range(len(columns))])
    ax.set_xticklabels(columns, rotation=30, ha="right")
    ax.set_ylabel("Intel / PoCL (items/s; paths/s)")
    ax.set_title("Intel's CPU OpenCL over PoCL, default form (8 lanes, work-groups of 64)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"bench: wrote {path}", file=sys.stderr)
