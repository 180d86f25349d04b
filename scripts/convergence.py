#!/usr/bin/python3
"""The importance-sampling study (run through scripts/convergence.sh).

Renders the Cornell box (CornellBox-Original, the Cycles reference's view and settings) with four
strategies and measures how fast each converges to a converged swell reference:

  uniform + BSDF    uniform hemisphere directions, light found only by bounce rays
  cosine + BSDF     cosine-weighted directions (p proportional to the cosine in the integrand)
  cosine + NEE      plus light sampling: a point on the light at every vertex
  cosine + MIS      both, weighted by the power heuristic

It also studies McGuire's Glossy box, whose sphere and floor
have GGX lobes (../shared/reference/cbox-glossy, into out/convergence/cbox-glossy/):

  cosine + BSDF     every lobe sampled by cosine-weighted directions, the glossy one included
  ggx + BSDF        the glossy lobe sampled by GGX visible normals (p close to the lobe)
  ggx + NEE         plus light sampling only
  ggx + MIS         both, weighted by the power heuristic

and the studio lit only by the sunset sky (../shared/reference/studio-sunset: a textured ground, a
gold GGX sphere, a glass sphere and the bunny), into out/convergence/studio-sunset/:

  uniform + BSDF    uniform hemisphere directions; the sky is found only by escaping rays
  cosine + BSDF     cosine-weighted directions, the glossy lobe included
  env-is            the sky found only by light sampling, from its texel distribution
  MIS               both (BSDF sampling by each lobe's own distribution), power heuristic
  MIS + uniform env the same, but light sampling picks sky directions uniformly on the sphere

Each strategy is one render with snapshots at 1, 2, 4, ... spp (batches end exactly there, so a
snapshot is the image a render of that many spp gives).

The study runs twice, once per emission convention, into out/convergence/<convention>/:
  one-sided   the light emits from its front face only (swell's default; the real Cornell light)
  two-sided   both faces, as Blender Cycles: this is the configuration validated against the
              Cycles reference (reference_vs_cycles.json). In this scene the light hangs 1 cm
              below the ceiling, and its back face lights that gap: there light sampling by area
              (pdf ~ d^2 / cos) meets cos cos / d^2 ~ 1 / (1 cm)^2 and produces fireflies, while a
              cosine-sampled ray finds the light's back almost surely.
Each folder holds:
  convergence.csv, convergence.json    spp, seconds, RMSE, relMSE per strategy
  relmse_vs_spp.png, relmse_vs_seconds.png   log-log, with the ideal 1/N slope
  strip_<spp>spp.png                   the strategies side by side at equal spp, their errors below
  ratios.json, ratios.md               relMSE ratios at equal spp and at equal time
  reference.exr, reference_vs_cycles.json   the converged reference and its agreement with Cycles
"""
import argparse
import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import OpenImageIO as oiio  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
REF_DIR = ROOT.parent / "shared" / "reference" / "cbox-original"
def strategy(label, sampling, lights, *extra):
    """A strategy: its label and the render options that select it. Its numbers are independent
    unless `extra` names a --sampler (the study's baselines predate the quasi-Monte Carlo
    samplers, and each of those has a line of its own)."""
    sampler = [] if "--sampler" in extra else ["--sampler", "independent"]
    return (label, ["--sampling", sampling, "--lights", lights, *sampler, *extra])


STRATEGIES = [
    strategy("uniform+bsdf", "uniform", "bsdf"),
    strategy("cosine+bsdf", "cosine", "bsdf"),
    strategy("cosine+nee", "cosine", "nee"),
    strategy("cosine+mis", "cosine", "mis"),
]
# Each studied scene: its Cycles reference folder, the render arguments, the strategies and the
# pairs whose relMSE ratios are reported (worse / better).
SCENES = {
    "cbox-original": {
        "ref_dir": REF_DIR,
        "args": [str(REF_DIR / "CornellBox-Original-nodup.obj"), "--camera-pos", "0,1,3.9",
                 "--look-at", "0,1,0", "--fov", "40"],
        # The four light strategies with independent numbers, cosine+mis with area lights sampled
        # by area everywhere (--emitter-sampling area; kernels/triangle_light.h), then
        # cosine+mis with each quasi-Monte Carlo sampler (--sampler; kernels/sampler.h).
        "strategies": STRATEGIES + [strategy("cosine+mis+area-light", "cosine", "mis",
                                             "--emitter-sampling", "area"),
                                    strategy("cosine+mis+sobol", "cosine", "mis", "--sampler", "sobol"),
                                    strategy("cosine+mis+zsobol", "cosine", "mis", "--sampler", "zsobol")],
        "pairs": [("uniform+bsdf", "cosine+bsdf"), ("cosine+bsdf", "cosine+nee"),
                  ("cosine+bsdf", "cosine+mis"), ("cosine+nee", "cosine+mis"),
                  ("cosine+mis+area-light", "cosine+mis"),
                  ("cosine+mis", "cosine+mis+sobol"), ("cosine+mis", "cosine+mis+zsobol")],
        "title": "Cornell box",
    },
    "cbox-glossy": {
        "ref_dir": REF_DIR.parent / "cbox-glossy",
        "args": [str(REF_DIR.parent / "cbox-glossy" / "scene.json")],
        "strategies": [strategy("cosine+bsdf", "cosine", "bsdf"),
                       strategy("ggx+bsdf", "bsdf", "bsdf"), strategy("ggx+nee", "bsdf", "nee"),
                       strategy("ggx+mis", "bsdf", "mis")],
        "pairs": [("cosine+bsdf", "ggx+bsdf"), ("ggx+bsdf", "ggx+nee"), ("ggx+bsdf", "ggx+mis"),
                  ("ggx+nee", "ggx+mis")],
        "title": "Glossy Cornell box",
    },
    "studio-sunset": {
        "ref_dir": REF_DIR.parent / "studio-sunset",
        "args": [str(REF_DIR.parent / "studio-sunset" / "scene.json")],
        "strategies": [strategy("uniform+bsdf", "uniform", "bsdf"),
                       strategy("cosine+bsdf", "cosine", "bsdf"),
                       strategy("env-is", "bsdf", "nee"),
                       strategy("mis", "bsdf", "mis"),
                       strategy("mis+uniform-env", "bsdf", "mis",
                                "--environment-sampling", "uniform")],
        "pairs": [("uniform+bsdf", "cosine+bsdf"), ("cosine+bsdf", "mis"), ("env-is", "mis"),
                  ("mis+uniform-env", "mis"), ("cosine+bsdf", "env-is")],
        "title": "Studio under a sunset sky",
        "convention": "sky",  # lit by the environment alone
        # The Cycles reference is 320x240: the study renders at half that.
        "shape": (120, 160),
        "max_spp": 256,
        "reference_spp": 4096,
    },
}


def read_exr(path):
    buf = oiio.ImageBuf(str(path))
    return buf.get_pixels(oiio.FLOAT)[:, :, :3]


def write_exr(path, pixels):
    out = oiio.ImageOutput.create(str(path))
    out.open(str(path), oiio.ImageSpec(pixels.shape[1], pixels.shape[0], 3, oiio.FLOAT))
    out.write_image(np.ascontiguousarray(pixels, dtype=np.float32))
    out.close()


def srgb(x):
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def render(binary, scene, args, stats):
    cmd = [str(binary), "render", *scene["args"],
           "--max-bounces", "64", "--quiet", "--stats-json", str(stats), *args]
    print("convergence:", " ".join(cmd[1:]), file=sys.stderr)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return json.loads(Path(stats).read_text())


def compare(binary, test, reference, out_json):
    subprocess.run([str(binary), "compare", str(test), str(reference), "--json", str(out_json)],
                   check=True, stdout=subprocess.DEVNULL)
    return json.loads(Path(out_json).read_text())


def interpolate_loglog(xs, ys, x):
    """log-log linear interpolation of y at x (xs ascending)."""
    lx = [math.log(v) for v in xs]
    ly = [math.log(v) for v in ys]
    t = math.log(x)
    for i in range(len(lx) - 1):
        if lx[i] <= t <= lx[i + 1]:
            f = (t - lx[i]) / (lx[i + 1] - lx[i])
            return math.exp(ly[i] + f * (ly[i + 1] - ly[i]))
    return None


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--binary", default=str(ROOT / "build/swell"))
    p.add_argument("--out", default=str(ROOT / "out/convergence"))
    p.add_argument("--size", type=int, default=128, help="image width and height (128 or 256)")
    p.add_argument("--max-spp", type=int, default=1024)
    p.add_argument("--reference-spp", type=int, default=16384)
    p.add_argument("--strip-spp", type=int, default=16)
    p.add_argument("--reuse-reference", action="store_true",
                   help="keep an existing out/convergence/reference.exr of the same size")
    p.add_argument("--conventions", default="one-sided,two-sided",
                   help="emission conventions to study on cbox-original (one-sided, two-sided)")
    p.add_argument("--scenes", default="cbox-original,cbox-glossy,studio-sunset",
                   help="scenes to study: cbox-original (both conventions), cbox-glossy "
                        "(two-sided, as its scene file and its Cycles reference), studio-sunset "
                        "(160x120, 256 spp, against a 4096 spp reference, whatever --size, "
                        "--max-spp and --reference-spp say)")
    a = p.parse_args()
    summary = {}
    for name in a.scenes.split(","):
        scene = SCENES[name]
        if not (scene["ref_dir"] / "reference.exr").exists():
            sys.exit(f"convergence: {scene['ref_dir']} is absent; the study needs the shared "
                     "reference scene")
        if name == "cbox-original":
            for convention in a.conventions.split(","):
                extra = ["--two-sided-lights"] if convention == "two-sided" else []
                summary[convention] = study(a, scene, Path(a.out) / convention, extra, convention)
        else:
            summary[name] = study(a, scene, Path(a.out) / name, [],
                                  scene.get("convention", "two-sided"))
    (Path(a.out) / "summary.json").write_text(json.dumps(summary, indent=2))


def study(a, scene, out, extra, convention):
    strategies = scene["strategies"]
    out.mkdir(parents=True, exist_ok=True)
    height, width = scene.get("shape", (a.size, a.size))
    a = argparse.Namespace(**{**vars(a), "max_spp": scene.get("max_spp", a.max_spp),
                              "reference_spp": scene.get("reference_spp", a.reference_spp)})
    size = ["--width", str(width), "--height", str(height), *extra]

    # 1. The converged reference, and its agreement with Cycles (averaged down to our size: a
    #    one-pixel box filter averaged over n x n pixels is a one-pixel box filter at 1/n size).
    reference = out / "reference.exr"
    if not (a.reuse_reference and reference.exists()):
        render(a.binary, scene, [*size, "--spp", str(a.reference_spp), "--lights", "mis",
                                 "--seed", "1000", "-o", str(reference)],
               out / "reference_stats.json")
    cycles = read_exr(scene["ref_dir"] / "reference.exr")
    factor = cycles.shape[0] // height
    cycles_small = cycles.reshape(height, factor, width, factor, 3).mean(axis=(1, 3))
    write_exr(out / "cycles_reference.exr", cycles_small)
    vs_cycles = compare(a.binary, reference, out / "cycles_reference.exr",
                        out / "reference_vs_cycles.json")
    print(f"convergence: {convention} reference ({a.reference_spp} spp) vs Cycles: relative mean error "
          + ", ".join(f"{100 * e:+.2f}%" for e in vs_cycles["rel_mean_error"])
          + f"; block p95 {100 * vs_cycles['block_rel_error_p95']:.2f}%", file=sys.stderr)

    # 2. One render per strategy, with snapshots at every power of two.
    spps = [1 << k for k in range(int(math.log2(a.max_spp)) + 1)]
    rows = []
    for label, options in strategies:
        pattern = out / f"{label}-{{spp}}.exr"
        stats = render(a.binary, scene, [*size, "--spp", str(a.max_spp), *options,
                                  "--snapshot-spp", ",".join(map(str, spps)),
                                  "--snapshot", str(pattern), "-o", str(out / f"{label}.exr")],
                       out / f"{label}_stats.json")
        for snap in stats["snapshots"]:
            c = compare(a.binary, snap["file"], reference, out / "last_compare.json")
            rows.append({"strategy": label, "spp": snap["spp"], "seconds": snap["seconds"],
                         "rmse": float(np.mean(c["rmse"])), "relmse": c["relmse_mean"]})
    (out / "last_compare.json").unlink(missing_ok=True)

    with open(out / "convergence.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["strategy", "spp", "seconds", "rmse", "relmse"])
        w.writeheader()
        w.writerows(rows)
    (out / "convergence.json").write_text(json.dumps({"reference_spp": a.reference_spp,
                                                      "size": [width, height], "rows": rows}, indent=2))

    by = {label: [r for r in rows if r["strategy"] == label] for label, _ in strategies}

    # 3. Plots: relMSE against spp and against seconds, with the ideal 1/N slope.
    for xkey, xlabel, fname in [("spp", "samples per pixel", "relmse_vs_spp.png"),
                                ("seconds", "seconds (2 cores, PoCL)", "relmse_vs_seconds.png")]:
        fig, ax = plt.subplots(figsize=(7, 5))
        for label, series in by.items():
            ax.loglog([r[xkey] for r in series], [r["relmse"] for r in series], "o-", label=label)
        first = by[strategies[1][0]][0]
        xs = np.array([r[xkey] for r in by[strategies[1][0]]])
        ax.loglog(xs, first["relmse"] * xs[0] / xs, "k--", linewidth=1, label="ideal 1/N")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("relMSE against the converged reference")
        ax.set_title(f"{scene['title']} {width}x{height}, {convention} light: relMSE by strategy")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(out / fname, dpi=120)
        plt.close(fig)

    # 4. The image strip at equal spp, and under it each strategy's signed error against the
    #    reference (mean over channels, one shared colour scale), where the samplers' error
    #    distributions show: white noise for independent numbers, blue noise for zsobol.
    ref_img = read_exr(reference)
    imgs = {label: read_exr(out / f"{label}-{a.strip_spp}.exr") for label, _ in strategies}
    errors = {label: np.mean(img - ref_img, axis=2) for label, img in imgs.items()}
    limit = float(np.percentile(np.abs(np.concatenate([e.ravel() for e in errors.values()])), 99))
    fig, axes = plt.subplots(2, len(strategies),
                             figsize=(4 * len(strategies), 2 * 4.6 * height / width), squeeze=False)
    for k, (label, _) in enumerate(strategies):
        r = next(r for r in by[label] if r["spp"] == a.strip_spp)
        ax = axes[0][k]
        ax.imshow(srgb(imgs[label]), interpolation="nearest")
        ax.set_title(f"{label}, {a.strip_spp} spp ({convention} light)\nrelMSE {r['relmse']:.4f}")
        ax.axis("off")
        ax = axes[1][k]
        ax.imshow(errors[label], cmap="RdBu", vmin=-limit, vmax=limit, interpolation="nearest")
        ax.set_title(f"{label}: error (image - reference)")
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(out / f"strip_{a.strip_spp}spp.png", dpi=100)
    plt.close(fig)

    # 5. Ratios of relMSE: at equal spp, and at equal time (log-log interpolation).
    pairs = scene["pairs"]
    ratios = {"equal_spp": {}, "equal_time": {}}
    for worse, better in pairs:
        key = f"{worse} / {better}"
        ratios["equal_spp"][key] = {
            str(s): next(r["relmse"] for r in by[worse] if r["spp"] == s)
            / next(r["relmse"] for r in by[better] if r["spp"] == s) for s in spps}
        tw = [r["seconds"] for r in by[worse]]
        tb = [r["seconds"] for r in by[better]]
        lo, hi = max(tw[0], tb[0]), min(tw[-1], tb[-1])
        times = [t for t in (lo * 2, math.sqrt(lo * hi), hi) if lo <= t <= hi]
        ratios["equal_time"][key] = {}
        for t in times:
            yw = interpolate_loglog(tw, [r["relmse"] for r in by[worse]], t)
            yb = interpolate_loglog(tb, [r["relmse"] for r in by[better]], t)
            if yw and yb:
                ratios["equal_time"][key][f"{t:.3f}s"] = yw / yb
    # The slope of log relMSE against log spp over the second half of the range (1/N is -1).
    ratios["slopes"] = {}
    for label, series in by.items():
        xs = np.log([r["spp"] for r in series if r["spp"] >= 16])
        ys = np.log([r["relmse"] for r in series if r["spp"] >= 16])
        ratios["slopes"][label] = float(np.polyfit(xs, ys, 1)[0])
    (out / "ratios.json").write_text(json.dumps(ratios, indent=2))
    md = ["| relMSE ratio | " + " | ".join(f"{s} spp" for s in (1, 16, a.max_spp)) +
          " | equal time |", "|---|---:|---:|---:|---:|"]
    for key in ratios["equal_spp"]:
        et = list(ratios["equal_time"][key].items())
        equal_time = f"{et[-1][1]:.2f} at {et[-1][0]}" if et else ""
        md.append(f"| {key} | " + " | ".join(f"{ratios['equal_spp'][key][str(s)]:.2f}"
                                             for s in (1, 16, a.max_spp)) + f" | {equal_time} |")
    md.append("")
    md.append("| strategy | slope of log relMSE vs log spp (16..max) |")
    md.append("|---|---:|")
    for label, slope in ratios["slopes"].items():
        md.append(f"| {label} | {slope:.3f} |")
    (out / "ratios.md").write_text("\n".join(md) + "\n")
    print(f"{convention} light:\n" + "\n".join(md))
    return {"reference_vs_cycles": vs_cycles, "ratios": ratios}


if __name__ == "__main__":
    main()
