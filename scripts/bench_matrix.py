"""The standard benchmark matrix of scripts/bench.py, and its plots.

Configurations: every scene of scenes/bench/ on every OpenCL device found (PoCL is asked to expose
its `basic` device next to `pthread`; a GPU platform is listed as it is), with both integrators;
then sweeps of the wavefront size (--paths), the work-group size (--local-size) and the shade
kernel's lane width (-DSWELL_SHADE_LANES) on the first CPU device.
"""
import os
import re
import statistics
import subprocess
from pathlib import Path

SCENES = ["cornell-original", "bunny-in-box", "teapot-in-box", "sponza", "studio-sunset"]
PATHS_SWEEP = [4096, 16384, 65536, 262144, 1048576]
LOCAL_SWEEP = [16, 32, 64, 128, 256]
# Paths each `shade` work-item shades (kernels/lanes.h); 1 is what a GPU runs.
LANES_SWEEP = [1, 4, 8, 16]
KERNELS = ["raygen", "intersect", "intersect_sorted", "shade_diffuse", "shade_glossy", "shade_glass",
           "shade_escaped", "shadow", "finish_paths", "accumulate", "megakernel"]


def device_env():
    env = dict(os.environ)
    env.setdefault("POCL_DEVICES", "pthread basic")
    return env


def list_devices(binary):
    """[(index, name)] from `swell devices`."""
    out = subprocess.run([str(binary), "devices"], env=device_env(), capture_output=True,
                         text=True, check=True).stdout
    devices = []
    for line in out.splitlines()[1:]:
        m = re.match(r"^(\d+)\s+(.*?)\s{2,}(.*?)\s{2,}", line)
        if m:
            devices.append((int(m.group(1)), m.group(3)))
    return devices


def first_cpu(devices):
    """PoCL's pthread device if present, else the first device; None when there are none."""
    return next((d for d in devices if "pthread" in d[1]), devices[0] if devices else None)


def short_name(device_name):
    """'pthread-skylake-avx512-Intel(R) ...' -> 'pthread'."""
    return device_name.split("-")[0] if "-" in device_name else device_name


def configurations(args, base):
    env = device_env()
    devices = list_devices(args.binary)
    if args.devices:
        wanted = [w.lower() for w in args.devices.split(",")]
        devices = [d for d in devices if any(w in d[1].lower() or w == str(d[0]) for w in wanted)]
    configs = []
    extra = list(base)
    for scene in SCENES:
        for index, name in devices:
            for integrator in ("wavefront", "megakernel"):
                configs.append((f"{scene} {short_name(name)} {integrator}", scene,
                                extra + ["--device", str(index), "--integrator", integrator], env))
    cpu = first_cpu(devices)
    if cpu:
        for paths in PATHS_SWEEP:
            configs.append((f"sweep-paths {paths}", "cornell-original",
                            extra + ["--device", str(cpu[0]), "--paths", str(paths)], env))
            configs.append((f"sweep-paths-megakernel {paths}", "cornell-original",
                            extra + ["--device", str(cpu[0]), "--paths", str(paths),
                                     "--integrator", "megakernel"], env))
        for local in LOCAL_SWEEP:
            configs.append((f"sweep-local {local}", "cornell-original",
                            extra + ["--device", str(cpu[0]), "--local-size", str(local)], env))
        for lanes in LANES_SWEEP:
            configs.append((f"sweep-lanes {lanes}", "cornell-original",
                            extra + ["--device", str(cpu[0]),
                                     f"--cl-options=-DSWELL_SHADE_LANES={lanes}"], env))
    return configs


def target_configurations(args, base, scenes=("cornell-original", "bunny-in-box")):
    """Both integrators on `scenes` on the first CPU device, interleaved: the issue-5 targets
    (Cornell box and bunny in the box), or the material scenes (--matrix materials)."""
    env = device_env()
    devices = list_devices(args.binary)
    cpu = first_cpu(devices)
    device = ["--device", str(cpu[0])] if cpu else []
    short = short_name(cpu[1]) if cpu else "default"
    return [(f"{scene} {short} {integrator}", scene,
             list(base) + device + ["--integrator", integrator], env)
            for scene in scenes
            for integrator in ("wavefront", "megakernel")]


def derived(results):
    """Wavefront / megakernel per scene and device, from the matrix rows: the ratio of the
    medians, and the ratios within each round of the interleaved repeats (the two runs of a round
    ran minutes apart at most, so a slow spell of a shared machine cancels in them)."""
    ratios = {}
    for r in results:
        if not r["label"].endswith(" wavefront"):
            continue
        mega = r["label"][: -len("wavefront")] + "megakernel"
        m = next((x for x in results if x["label"] == mega), None)
        if m:
            paired = [w / k for w, k in zip(r["runs_paths_per_s"], m["runs_paths_per_s"])]
            ratios[r["label"][: -len(" wavefront")]] = {
                "of_medians": r["paths_per_s"] / m["paths_per_s"],
                "paired_median": statistics.median(paired),
                "paired_min": min(paired),
                "paired_max": max(paired),
            }
    return ratios


def plots(results, out_dir):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    out_dir = Path(out_dir)
    # 1. Per-kernel throughput per device (wavefront), one panel per scene.
    rows = [r for r in results if r["label"].endswith(" wavefront")]
    scenes = [s for s in SCENES if any(r["scene"] == s for r in rows)]
    if scenes:
        fig, axes = plt.subplots(1, len(scenes), figsize=(5 * len(scenes), 4.5), squeeze=False)
        for ax, scene in zip(axes[0], scenes):
            srows = [r for r in rows if r["scene"] == scene]
            kernels = [k for k in KERNELS if k in srows[0]["kernels"]]
            x = np.arange(len(kernels))
            width = 0.8 / max(1, len(srows))
            for i, r in enumerate(srows):
                ax.bar(x + i * width, [r["kernels"][k]["items_per_s"] / 1e6 for k in kernels],
                       width, label=r["device"][:28])
            ax.set_xticks(x + width * (len(srows) - 1) / 2)
            ax.set_xticklabels(kernels, rotation=30)
            ax.set_yscale("log")
            ax.set_ylabel("M items/s (median)")
            ax.set_title(scene)
            ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(out_dir / "kernels_per_device.png", dpi=110)
        plt.close(fig)
    # 2. Paths/s against the wavefront size (and the megakernel at the same batch size).
    sweep_plot(plt, out_dir / "paths_vs_wavefront_size.png", "paths in flight (--paths)",
               "M paths/s (median)", "throughput against wavefront size", 10,
               [(label, [(n, r["paths_per_s"] / 1e6) for n, r in sweep_rows(results, prefix)])
                for prefix, label in (("sweep-paths ", "wavefront"),
                                      ("sweep-paths-megakernel ", "megakernel"))])
    # 3. Work-group size sweep.
    sweep_plot(plt, out_dir / "paths_vs_local_size.png", "work-group size (--local-size)",
               "M paths/s (median)", "throughput against work-group size", 2,
               [(None, [(n, r["paths_per_s"] / 1e6)
                        for n, r in sweep_rows(results, "sweep-local ")])])
    # 4. The shade kernel's lane width: its own throughput and the whole render's.
    lanes = sweep_rows(results, "sweep-lanes ")
    sweep_plot(plt, out_dir / "shade_vs_lane_width.png",
               "paths per shade work-item (-DSWELL_SHADE_LANES)", "median",
               "throughput against shade lane width", 2,
               [("shade kernel (M items/s)",
                 [(n, r["kernels"]["shade_diffuse"]["items_per_s"] / 1e6) for n, r in lanes]),
                ("whole render (10 x M paths/s)",
                 [(n, 10 * r["paths_per_s"] / 1e6) for n, r in lanes])])


def sweep_rows(results, prefix):
    """[(swept value, row)] of the rows labelled `prefix` + value, in order of the value."""
    return sorted(((int(r["label"].split()[-1]), r) for r in results
                   if r["label"].startswith(prefix)), key=lambda p: p[0])


def sweep_plot(plt, path, xlabel, ylabel, title, log_base, curves):
    """One line per (label, [(x, y)]) curve against a logarithmic x axis; nothing if all are
    empty."""
    curves = [(label, pts) for label, pts in curves if pts]
    if not curves:
        return
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for label, pts in curves:
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=label)
    ax.set_xscale("log", base=log_base)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title("Cornell box, PoCL pthread: " + title)
    ax.grid(True, alpha=0.3)
    if any(label for label, _ in curves):
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
