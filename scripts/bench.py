#!/usr/bin/python3
"""Benchmark driver for swell (run through scripts/bench.sh).

Runs `build/swell render` for each configuration of a matrix, several times each, reads the
--stats-json of every run and reports medians: one JSON file, a Markdown table and plots in
out/bench/. Timings come from swell's own report (OpenCL profiling events per kernel, and the
wall time of the sample loop, which excludes program build and scene setup).

Matrices:
  quick     the issue-2 benchmark: CornellBox-Original, 512x512, 64 spp, 8 bounces
  targets   the issue-5 targets: Cornell box and bunny in the box, wavefront and megakernel,
            on the first CPU device
  standard  scenes x devices x integrators, plus sweeps of --paths and --local-size
  materials the issue-12 matrix: the diffuse Cornell box and the Glossy and Sphere (mirror and
            glass) boxes of ../shared/reference, wavefront and megakernel, first CPU device
  environment the issue-13 matrix: the studio under the sunset sky (../shared/reference/
            studio-sunset, textured, 320x240) and Sponza under the courtyard sky, wavefront and
            megakernel, first CPU device
  embree    issue 14, section 2: swell's intersect and shadow kernels against Embree 3 on the ray
            sets swell traces (tests/benchmarks/traversal_bench.cpp), on every installed OpenCL
            implementation (PoCL, Intel; or --devices) in the same rounds, into
            out/bench/embree.json, embree.md and embree.png (scripts/bench_embree.py)
  peers     the issue-14 matrix: swell against Blender Cycles and Mitsuba 3 (megakernel and
            wavefront), interleaved, on the Cornell box, the bunny, the lit Sponza and the
            Cornell reference (relMSE x seconds); --devices and --swell-variants add swell rows;
            writes out/bench/peers.json, peers.md, peers.png
            (scripts/bench_peers.py; a peer that is not installed is skipped)
  paired    this build against another (--baseline BINARY), interleaved, on the Cornell box,
            the bunny and the Sphere box: the medians of the rounds' paths/s ratios, into
            out/bench/paired.json and paired.md (scripts/bench_paired.py)
  implementations  PoCL against Intel's CPU OpenCL runtime, interleaved: every kernel's M items/s
            and paths/s on the Cornell box, bunny, Sphere box, studio and Sponza, at 8 and 1 shade
            lanes and work-groups of 64 and 256 (scripts/bench_implementations.py)
"""
import argparse
import json
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import bench_embree  # next to this file, so on sys.path when run as a script
import bench_matrix
import bench_implementations
import bench_paired
import bench_peers

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"
BASE = ["--width", "512", "--height", "512", "--spp", "64", "--max-bounces", "8"]


def run_swell(binary, args, env=None):
    with tempfile.TemporaryDirectory() as tmp:
        stats = Path(tmp) / "stats.json"
        cmd = [str(binary), "render", *args, "--quiet", "--stats-json", str(stats),
               "--output", str(Path(tmp) / "image.exr")]
        result = subprocess.run(cmd, env=env, capture_output=True, text=True)
        if result.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} failed:\n{result.stdout}\n{result.stderr}")
        return json.loads(stats.read_text())


def median_of(runs):
    """Median of every figure over repeated runs (per kernel too)."""
    out = {k: runs[0][k] for k in ("device", "integrator", "width", "height", "spp", "paths",
                                   "local_size", "bytes_per_path", "device_bytes")}
    for k in ("wall_s", "setup_s", "paths_per_s", "rays_per_s"):
        out[k] = statistics.median(r[k] for r in runs)
    out["runs"] = len(runs)
    out["paths_per_s_all"] = [r["paths_per_s"] for r in runs]
    kernels = {}
    for name in runs[0]["kernels"]:
        ks = [r["kernels"][name] for r in runs]
        kernels[name] = {
            "launches": ks[0]["launches"],
            "items": ks[0]["items"],
            "ms": statistics.median(k["ms"] for k in ks),
            "items_per_s": statistics.median(k["items_per_s"] for k in ks),
            "ms_per_launch": statistics.median(k["ms"] / max(1, k["launches"]) for k in ks),
        }
    total_ms = sum(k["ms"] for k in kernels.values())
    for k in kernels.values():
        k["share"] = k["ms"] / total_ms if total_ms > 0 else 0.0
    out["kernels"] = kernels
    return out


# The benchmark's Cornell box is the default scene; the material and studio scenes are the Cycles
# references' scene files (glossy; mirror and glass; textures under a sky), read in place.
BENCH_SCENE_FILES = {"cornell-original": ROOT / "scenes/cornell-box/cornell-box.json",
                     "cbox-glossy": SHARED / "reference/cbox-glossy/scene.json",
                     "cbox-sphere": SHARED / "reference/cbox-sphere/scene.json",
                     "studio-sunset": SHARED / "reference/studio-sunset/scene.json"}


def scene_args(name):
    """Command-line arguments that render scene `name` (scenes/bench/<name>.json or the file
    BENCH_SCENE_FILES names, as it stands); None when a file it names is absent."""
    json_scene = BENCH_SCENE_FILES.get(name, ROOT / "scenes" / "bench" / f"{name}.json")
    if not json_scene.exists():
        return None
    spec = json.loads(json_scene.read_text())
    files = [o["path"] for o in spec["objs"]] + [spec.get("environment", {}).get("path")]
    for f in files:
        if f and not (json_scene.parent / f).resolve().exists():
            return None
    return [str(json_scene)]


def platforms_and_devices(binary):
    """[(index, platform, device)] from `swell devices`."""
    out = subprocess.run([str(binary), "devices"], capture_output=True, text=True,
                         check=True).stdout
    rows = []
    for line in out.splitlines()[1:]:
        m = re.match(r"^(\d+)\s+(.*?)\s{2,}(.*?)\s{2,}", line)
        if m:
            rows.append((int(m.group(1)), m.group(2), m.group(3)))
    return rows


def memory_figures(binary):
    """Device memory per path slot, and for a 1080p render, read from swell's own report."""
    cornell = ROOT / "scenes/cornell-box/cornell-box.json"
    s = run_swell(binary, [str(cornell), "--width", "1920", "--height", "1080", "--spp", "1"])
    m = run_swell(binary, [str(cornell), "--width", "64", "--height", "64", "--spp", "1",
                           "--integrator", "megakernel"])
    return {"bytes_per_path": s["bytes_per_path"], "megakernel_bytes_per_path": m["bytes_per_path"],
            "paths": s["paths"], "device_bytes_1080p": s["device_bytes"]}


def microbenchmarks(build_dir, repeat):
    """The kernel and BVH-build microbenchmarks (tests/benchmarks/kernel_bench.cpp), medians."""
    exe = Path(build_dir) / "tests/benchmarks/kernel_bench"
    if not exe.exists():
        print(f"bench: {exe} not built; skipping microbenchmarks", file=sys.stderr)
        return {}
    out = subprocess.run([str(exe), "--benchmark_format=json",
                          f"--benchmark_repetitions={max(3, repeat)}",
                          "--benchmark_report_aggregates_only=true"],
                         capture_output=True, text=True, check=True).stdout
    result = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        name = b["run_name"].replace("swell::BM_", "").replace("/manual_time", "").replace("/real_time", "")
        result[name] = {k: b[k] for k in ("rays_per_s", "triangles_per_s", "rays", "triangles",
                                          "real_time", "time_unit") if k in b}
        print(f"bench: micro {name}: " + ", ".join(f"{k} {v:.4g}" for k, v in result[name].items()
                                                   if isinstance(v, float)), file=sys.stderr)
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--binary", default=str(ROOT / "build/swell"))
    parser.add_argument("--matrix", default="quick", choices=["quick", "targets", "standard", "materials",
                                                             "environment", "embree", "peers",
                                                             "paired", "implementations"])
    parser.add_argument("--baseline", default=None,
                        help="paired matrix: the other build's swell binary to compare against")
    parser.add_argument("--repeat", type=int, default=3, help="runs per configuration")
    parser.add_argument("--out", default=str(ROOT / "out/bench"))
    parser.add_argument("--devices", default=None,
                        help="comma-separated device names or indices (default: every device)")
    parser.add_argument("--spp", type=int, default=None,
                        help="samples per pixel instead of 64 (a quicker, noisier matrix)")
    parser.add_argument("--no-micro", action="store_true", help="skip the kernel microbenchmarks")
    parser.add_argument("--workloads", default=None,
                        help="peers matrix: comma-separated workloads to run (cornell, bunny, "
                             "sponza, cornell-reference; default: all), e.g. cornell-reference "
                             "--repeat 8 "
                             "for the relMSE over 8 seeds")
    parser.add_argument("--swell-variants", default=None,
                        help="peers matrix: more swell rows in the same rounds, 'NAME:ARGS;...' "
                             "(e.g. 'wg256:--device intel --local-size 256')")
    args = parser.parse_args()
    if args.swell_variants is not None and args.matrix != "peers":
        parser.error("--swell-variants is for --matrix peers")
    if args.workloads is not None and args.matrix != "peers":
        parser.error("--workloads is for --matrix peers")
    if args.matrix == "peers":
        return bench_peers.main(args)
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    if args.matrix == "embree":
        # Every installed implementation unless --devices names some (issue 37: the traversal
        # target is on the best one).
        devices = args.devices
        if devices is None:
            platforms = [p.lower() for _, p, _ in platforms_and_devices(args.binary)]
            found = [i for i in ("pocl", "intel")
                     if any(i in p or (i == "pocl" and "portable" in p) for p in platforms)]
            devices = ",".join(found) if len(found) > 1 else None
        sys.exit(bench_embree.run(Path(args.binary).parent, out_dir, args.repeat, devices))
    if args.matrix == "paired":
        base = list(BASE)
        if args.spp:
            base[base.index("--spp") + 1] = str(args.spp)
        sys.exit(bench_paired.run(args, base, run_swell, scene_args))
    if args.matrix == "implementations":
        base = list(BASE)
        if args.spp:
            base[base.index("--spp") + 1] = str(args.spp)
        sys.exit(bench_implementations.run(args, base, run_swell, scene_args,
                                           lambda: platforms_and_devices(args.binary)))

    configs = []  # (label, scene, extra args, env)
    base = list(BASE)
    if args.spp:
        base[base.index("--spp") + 1] = str(args.spp)
    if args.matrix == "quick":
        configs.append(("cornell-original", "cornell-original", base, None))
    elif args.matrix == "targets":
        configs = bench_matrix.target_configurations(args, base)
    elif args.matrix == "materials":
        configs = bench_matrix.target_configurations(
            args, base, ("cornell-original", "cbox-glossy", "cbox-sphere"))
    elif args.matrix == "environment":
        # Each scene at its own size (the studio is the Cycles reference's 320x240), 64 spp.
        spp = ["--spp", str(args.spp or 64)]
        configs = bench_matrix.target_configurations(args, spp, ("studio-sunset",))
        configs += bench_matrix.target_configurations(args, base, ("sponza",))
    else:
        configs = bench_matrix.configurations(args, base)

    results = []
    present = []
    for label, scene, extra, env in configs:
        sargs = scene_args(scene)
        if sargs is None:
            print(f"bench: skipping {label}: scene files are absent", file=sys.stderr)
            continue
        present.append((label, scene, extra, env, sargs))
    # Repeats are interleaved (every configuration once, then again): on a shared, noisy
    # machine a slow spell then hits all configurations alike instead of biasing the one
    # that happened to run during it, so the ratios between them stay meaningful.
    runs = {label: [] for label, *_ in present}
    for rep in range(args.repeat):
        for label, scene, extra, env, sargs in present:
            runs[label].append(run_swell(args.binary, sargs + extra, env))
            print(f"bench: run {rep + 1}/{args.repeat} {label}: "
                  f"{runs[label][-1]['paths_per_s'] / 1e6:.3f} M paths/s", file=sys.stderr)
    for label, scene, extra, env, sargs in present:
        m = median_of(runs[label])
        # Every run, in order: run k of each configuration ran in the same round.
        m["runs_paths_per_s"] = [r["paths_per_s"] for r in runs[label]]
        m["label"] = label
        m["scene"] = scene
        m["args"] = extra
        results.append(m)
        print(f"bench: {label}: {m['paths_per_s'] / 1e6:.3f} M paths/s, "
              f"{m['rays_per_s'] / 1e6:.3f} M rays/s (median of {len(runs[label])}: "
              + ", ".join(f"{r['paths_per_s'] / 1e6:.3f}" for r in runs[label]) + ")",
              file=sys.stderr)

    report = {"matrix": args.matrix, "repeat": args.repeat, "results": results}
    if args.matrix != "quick":
        report["wavefront_over_megakernel"] = bench_matrix.derived(results)
    report["memory"] = memory_figures(args.binary)
    if not args.no_micro:
        report["microbenchmarks"] = microbenchmarks(Path(args.binary).parent, args.repeat)
    (out_dir / "bench.json").write_text(json.dumps(report, indent=2))
    lines = ["| configuration | device | M paths/s | M rays/s | " +
             " | ".join(f"{k} M items/s (ms/launch, share)" for k in
                        bench_matrix.KERNELS) + " |",
             "|---|---|---:|---:|" + "---:|" * len(bench_matrix.KERNELS)]
    for r in results:
        cells = []
        for k in bench_matrix.KERNELS:
            if k in r["kernels"]:
                kk = r["kernels"][k]
                cells.append(f"{kk['items_per_s'] / 1e6:.2f} ({kk['ms_per_launch']:.2f}, "
                             f"{100 * kk['share']:.0f}%)")
            else:
                cells.append("")
        lines.append(f"| {r['label']} | {r['device']} | {r['paths_per_s'] / 1e6:.3f} | "
                     f"{r['rays_per_s'] / 1e6:.3f} | " + " | ".join(cells) + " |")
    if "wavefront_over_megakernel" in report:
        lines += ["", "| scene, device | wavefront / megakernel (ratio of medians) | "
                  "per round: median (min-max) |", "|---|---:|---:|"]
        lines += [f"| {k} | {v['of_medians']:.2f} | {v['paired_median']:.2f} "
                  f"({v['paired_min']:.2f}-{v['paired_max']:.2f}) |"
                  for k, v in report["wavefront_over_megakernel"].items()]
    m = report["memory"]
    lines += ["", f"Device memory: {m['bytes_per_path']} bytes per path slot (wavefront), "
              f"{m['megakernel_bytes_per_path']} (megakernel); a 1920x1080 render of the Cornell "
              f"box with the default {m['paths']} paths in flight holds "
              f"{m['device_bytes_1080p'] / 2**20:.1f} MiB on the device."]
    if report.get("microbenchmarks"):
        lines += ["", "| microbenchmark (median) | rate |", "|---|---:|"]
        for name, b in report["microbenchmarks"].items():
            rate = b.get("rays_per_s") or b.get("triangles_per_s")
            unit = "M rays/s" if "rays_per_s" in b else "M triangles/s"
            lines.append(f"| {name} | {rate / 1e6:.2f} {unit} |")
    (out_dir / "bench.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    if args.matrix == "standard":
        bench_matrix.plots(results, out_dir)


if __name__ == "__main__":
    main()
