"""The peers matrix of scripts/bench.py (`--matrix peers`, issue 14 section 3).

swell against Blender Cycles 3.4 (`../shared/tools/cycles_render.py`) and Mitsuba 3 `llvm_ad_rgb`
(`../shared/tools/mitsuba_render.py`, megakernel and its own wavefront mode), interleaved: each
round renders every workload with every renderer once, one after another, so that a slow spell
of the shared machine hits a whole round; the report gives ratios within each round and the
median of those ratios, never absolute figures compared across rounds.

Workloads:
  cornell            ../shared/reference/cbox-original (McGuire's CornellBox-Original without its
                     two duplicated quads), 512x512, 64 spp, 8 bounces: time and paths/s
  bunny              scenes/bench/bunny-in-box.json, 512x512, 64 spp, 8 bounces: time and paths/s
  cornell-reference  the same Cornell box at the reference's view, 256x256, 256 spp, 64 bounces:
                     relMSE against ../shared/reference/cbox-original/reference.exr, relMSE x
                     seconds; swell once per sampler (independent, sobol, zsobol)
  sponza             scenes/bench/sponza-lit.json (Sponza's geometry in one grey diffuse, lit by
                     a quad area light over its open roof: what the Mitsuba tool maps), 512x512,
                     16 spp (a quarter of --spp), 8 bounces: time and paths/s

Light conventions: Cycles always emits from both faces of a light; Mitsuba from the front face
only, as swell by default. The reference is a Cycles render, so swell renders the relMSE workload
with --two-sided-lights; in the timing workloads swell keeps its default (one-sided, as Mitsuba).
Mitsuba's relMSE against the two-sided reference includes the light's missing back face (a bias,
not noise), so it is reported but no target is computed from it. Every row says which it used.

Seconds: Cycles' RENDER_S (the render call; Blender's start and the import not counted),
Mitsuba's RENDER_S (a second render, after a first one that JIT-compiles its kernels), swell's
wall_s from --stats-json (the sample loop; kernel build and scene set-up not counted). paths/s is
width x height x spp over those seconds, the same for every renderer. The seed of round k is k,
for every renderer, so relMSE varies over the rounds too.

--devices a,b renders swell's rows on those devices (`swell render --device`), each in the same
rounds: the first as `swell`, the others as `swell@NAME`; --swell-variants 'NAME:ARGS;...' adds
rows `swell@NAME` rendered with those extra arguments (`wg256:--device intel --local-size 256`).
Variants are for the timing workloads; the relMSE workload runs the first row's arguments.

Environment: SWELL_PEERS=cycles,mitsuba (or none) limits the peers tried;
SWELL_MITSUBA_MODES=megakernel leaves out Mitsuba's wavefront mode (4x its time); SWELL_BLENDER names
the blender binary; SWELL_MITSUBA_PYTHON the python that has `pip install mitsuba` (default:
python3 on PATH, then /usr/bin/python3); DRJIT_LIBLLVM_PATH the LLVM library for Dr.Jit
(default /usr/lib/x86_64-linux-gnu/libLLVM-19.so, Debian's libllvm19).
"""
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"
TOOLS = SHARED / "tools"
CORNELL = SHARED / "reference" / "cbox-original"
LIBLLVM = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"
RUN_TIMEOUT_S = 1800

# The targets: swell's paths/s over Mitsuba megakernel's (issue 37's restatement of issue 14's
# 1.5), Cycles' relMSE x seconds over swell's.
PATHS_TARGET = 1.25
RELMSE_S_TARGET = 3.0

SAMPLERS = ("independent", "sobol", "zsobol")


def workloads(spp=None):
    """[(name, scene file, width, height, spp, max_bounces, reference or None)]; `spp` replaces
    the 64 of the timing workloads (not the relMSE one, which is the issue's 256)."""
    s = spp or 64
    return [
        {"name": "cornell", "scene": CORNELL / "spec.json", "width": 512, "height": 512,
         "spp": s, "max_bounces": 8, "reference": None},
        {"name": "bunny", "scene": ROOT / "scenes" / "bench" / "bunny-in-box.json",
         "width": 512, "height": 512, "spp": s, "max_bounces": 8, "reference": None},
        {"name": "cornell-reference", "scene": CORNELL / "spec.json", "width": 256,
         "height": 256, "spp": 256, "max_bounces": 64, "reference": CORNELL / "reference.exr"},
        # A path in Sponza costs about four of the Cornell box's (66k triangles, a light mostly
        # seen through the roof's opening), so a quarter of the samples keeps the rounds short;
        # paths/s does not depend on spp (every batch is the whole image at 1 spp).
        {"name": "sponza", "scene": ROOT / "scenes" / "bench" / "sponza-lit.json",
         "width": 512, "height": 512, "spp": max(1, s // 4), "max_bounces": 8, "reference": None},
    ]


def swell_variants(devices=None, extra=None):
    """[(row name, swell arguments)]: `swell` on the first of `devices` (or the default device),
    `swell@NAME` on each other device, then `swell@NAME` for each NAME:ARGS of `extra`
    ('a:--local-size 256;b:--device intel')."""
    import shlex

    devices = list(devices or [None])
    rows = [("swell" if k == 0 else f"swell@{d}", ["--device", d] if d else [])
            for k, d in enumerate(devices)]
    for item in (extra or "").split(";"):
        if not item.strip():
            continue
        name, sep, args = item.partition(":")
        if not sep or not name.strip():
            raise ValueError(f"--swell-variants: '{item}' is not NAME:ARGS")
        rows.append((f"swell@{name.strip()}", shlex.split(args)))
    return rows


def renderers(workload, peers, variants=None, mitsuba_modes=("megakernel", "wavefront")):
    """The renderers of one workload, in the order a round runs them: [{"name", "kind", "lights",
    "args"}]. Peers not in `peers` (absent, or not asked for) are left out. `variants`: swell's
    rows of the timing workloads, swell_variants(); the relMSE workload runs the first's
    arguments."""
    rows = []
    variants = variants or swell_variants()
    quality = workload["reference"] is not None
    if "cycles" in peers:
        rows.append({"name": "cycles", "kind": "cycles", "lights": "two-sided", "args": []})
    if "mitsuba" in peers:
        rows.append({"name": "mitsuba-megakernel", "kind": "mitsuba", "lights": "one-sided",
                     "args": ["--mode", "megakernel"]})
        # Mitsuba's wavefront draws the same samples as its megakernel (the same relMSE), and
        # takes four times as long: timing workloads only.
        if not quality and "wavefront" in mitsuba_modes:
            rows.append({"name": "mitsuba-wavefront", "kind": "mitsuba", "lights": "one-sided",
                         "args": ["--mode", "wavefront"]})
    if quality:
        for s in SAMPLERS:
            rows.append({"name": f"swell-{s}", "kind": "swell", "lights": "two-sided",
                         "args": ["--two-sided-lights", "--sampler", s, *variants[0][1]]})
    else:
        for name, args in variants:
            rows.append({"name": name, "kind": "swell", "lights": "one-sided", "args": args})
    return rows


def detect_peers(env=None, which=shutil.which, tools=TOOLS):
    """({peer: how to run it}, {peer: why it is absent}) for "cycles" and "mitsuba"."""
    env = dict(os.environ if env is None else env)
    found, missing = {}, {}
    wanted = env.get("SWELL_PEERS")
    wanted = None if wanted is None else {w.strip() for w in wanted.split(",") if w.strip()}

    if wanted is not None and "cycles" not in wanted:
        missing["cycles"] = "not asked for (SWELL_PEERS)"
    elif not (tools / "cycles_render.py").exists():
        missing["cycles"] = f"{tools / 'cycles_render.py'} is absent"
    else:
        blender = env.get("SWELL_BLENDER") or which("blender", path=env.get("PATH"))
        if not blender:
            missing["cycles"] = "blender is not installed (apt-get install blender)"
        else:
            version = probe([blender, "--version"], env)
            if version is None:
                missing["cycles"] = f"{blender} --version failed"
            else:
                found["cycles"] = {"cmd": [blender, "-b", "-noaudio", "-P",
                                           str(tools / "cycles_render.py"), "--"],
                                   "version": version.splitlines()[0].strip(), "env": env}

    llvm = env.get("DRJIT_LIBLLVM_PATH") or LIBLLVM
    if wanted is not None and "mitsuba" not in wanted:
        missing["mitsuba"] = "not asked for (SWELL_PEERS)"
    elif not (tools / "mitsuba_render.py").exists():
        missing["mitsuba"] = f"{tools / 'mitsuba_render.py'} is absent"
    elif not Path(llvm).exists():
        missing["mitsuba"] = f"{llvm} is absent (apt-get install libllvm19)"
    else:
        menv = dict(env, DRJIT_LIBLLVM_PATH=llvm)
        candidates = ([env["SWELL_MITSUBA_PYTHON"]] if env.get("SWELL_MITSUBA_PYTHON") else
                      [which("python3", path=env.get("PATH")), "/usr/bin/python3"])
        seen = []
        for py in candidates:
            if not py or py in seen:
                continue
            seen.append(py)
            version = probe([py, "-c", "import mitsuba as mi; mi.set_variant('llvm_ad_rgb'); "
                             "print(mi.__version__)"], menv)
            if version is not None:
                found["mitsuba"] = {"cmd": [py, str(tools / "mitsuba_render.py")],
                                    "version": "Mitsuba " + version.strip(), "env": menv}
                break
        else:
            missing["mitsuba"] = ("no python3 imports mitsuba with its llvm_ad_rgb variant "
                                  f"(tried {', '.join(seen)}; pip install mitsuba)")
    return found, missing


def probe(cmd, env):
    """stdout of `cmd`, or None when it cannot run or fails."""
    try:
        r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return r.stdout if r.returncode == 0 else None


def scene_file(workload, seed, path):
    """Writes `workload`'s scene file, with absolute paths and the workload's size, spp, bounces
    and `seed`, to `path`: the one file every renderer reads."""
    src = Path(workload["scene"])
    spec = json.loads(src.read_text())
    for o in spec["objs"]:
        o["path"] = str((src.parent / o["path"]).resolve())
    if "environment" in spec and "path" in spec["environment"]:
        spec["environment"]["path"] = str((src.parent / spec["environment"]["path"]).resolve())
    for m in spec.get("materials", {}).values():
        if "diffuse_texture" in m:
            m["diffuse_texture"] = str((src.parent / m["diffuse_texture"]).resolve())
    spec.pop("threads", None)  # Cycles' key (its default is 2 threads); swell has none
    for k in ("width", "height", "spp", "max_bounces"):
        spec[k] = workload[k]
    spec["seed"] = seed
    spec.setdefault("camera", {}).setdefault("up", [0, 1, 0])
    Path(path).write_text(json.dumps(spec, indent=1))
    return path


def render_seconds(stdout):
    """The last RENDER_S line a peer printed, in seconds."""
    lines = [l for l in stdout.splitlines() if l.startswith("RENDER_S ")]
    if not lines:
        raise RuntimeError("no RENDER_S line in its output")
    return float(lines[-1].split()[1])


def run_one(renderer, peers, binary, scene, image, seed):
    """Renders `scene` to `image` with `renderer`; returns the render's seconds."""
    kind = renderer["kind"]
    if kind == "swell":
        stats = Path(image).with_suffix(".stats.json")
        cmd = [str(binary), "render", str(scene), "--quiet", "--stats-json", str(stats),
               "--output", str(image), "--seed", str(seed), *renderer["args"]]
        env = None
    elif kind == "cycles":
        cmd = [*peers["cycles"]["cmd"], str(scene), str(image)]
        env = peers["cycles"]["env"]
    else:
        cmd = [*peers["mitsuba"]["cmd"], str(scene), str(image), "--seed", str(seed),
               *renderer["args"]]
        env = peers["mitsuba"]["env"]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=RUN_TIMEOUT_S)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {r.returncode}:\n{r.stdout[-2000:]}\n"
                           f"{r.stderr[-2000:]}")
    if kind == "swell":
        return json.loads(stats.read_text())["wall_s"]
    return render_seconds(r.stdout)


def read_rgb(path):
    """The colour channels of an image (alpha dropped) as a float64 array H x W x C."""
    import numpy as np
    import OpenImageIO as oiio

    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise RuntimeError(f"cannot read {path}: {oiio.geterror()}")
    spec = inp.spec()
    pixels = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
    inp.close()
    pixels = np.asarray(pixels, dtype=np.float64).reshape(spec.height, spec.width,
                                                          spec.nchannels)
    keep = [c for c in range(spec.nchannels) if c != spec.alpha_channel and
            (c >= len(spec.channelnames) or spec.channelnames[c] not in ("A", "alpha"))]
    return pixels[:, :, keep]


def relmse(test, reference):
    """`swell compare`'s relMSE: per colour channel the mean of (t - r)^2 / (r^2 + 0.01), then the
    mean over the channels."""
    import numpy as np

    if test.shape != reference.shape:
        raise ValueError(f"image shapes differ: {test.shape} vs reference {reference.shape}")
    per_channel = ((test - reference) ** 2 / (reference ** 2 + 0.01)).mean(axis=(0, 1))
    return float(np.mean(per_channel))


def spread(values):
    """{"per_round", "median", "min", "max"} of the non-None values; None when there are none."""
    v = [x for x in values if x is not None]
    if not v:
        return None
    return {"per_round": values, "median": statistics.median(v), "min": min(v), "max": max(v)}


def per_round(a, b, f):
    """f(a's run k, b's run k) for every round k in which both have a result."""
    return [f(x, y) if x is not None and y is not None else None for x, y in zip(a, b)]


def derive(rows):
    """The ratios within each round, and their medians:
    wall_time_over_swell[workload][renderer]: the renderer's seconds over swell's (swell-independent
        in the relMSE workload); above 1, swell is faster;
    paths_per_s_swell_over_mitsuba[workload]: swell's paths/s over Mitsuba megakernel's (target
        1.25); [workload@NAME] for swell's row on device NAME (--devices);
    relmse_s_cycles_over_swell[sampler]: Cycles' relMSE x seconds over swell's with that sampler
        on the reference (target 3); both two-sided."""
    by = {(r["workload"], r["renderer"]): r["runs"] for r in rows}
    out = {"wall_time_over_swell": {}, "paths_per_s_swell_over_mitsuba": {},
           "relmse_s_cycles_over_swell": {}}
    for (w, name), runs in by.items():
        swell = by.get((w, "swell")) or by.get((w, "swell-independent"))
        if swell is None or name.startswith("swell"):
            continue
        s = spread(per_round(runs, swell, lambda x, y: x["seconds"] / y["seconds"]))
        if s:
            out["wall_time_over_swell"].setdefault(w, {})[name] = s
    for (w, name), runs in by.items():
        swell_row = name == "swell" or name.startswith("swell@")
        if not swell_row or (w, "mitsuba-megakernel") not in by:
            continue
        s = spread(per_round(runs, by[(w, "mitsuba-megakernel")],
                             lambda x, y: x["paths_per_s"] / y["paths_per_s"]))
        if s:
            key = w + name[len("swell"):]
            out["paths_per_s_swell_over_mitsuba"][key] = dict(s, target=PATHS_TARGET,
                                                              met=s["median"] >= PATHS_TARGET)
    for (w, name), runs in by.items():
        if not name.startswith("swell-") or (w, "cycles") not in by:
            continue
        s = spread(per_round(by[(w, "cycles")], runs, lambda x, y:
                             x["relmse_x_s"] / y["relmse_x_s"]
                             if x.get("relmse_x_s") and y.get("relmse_x_s") else None))
        if s:
            out["relmse_s_cycles_over_swell"][name[len("swell-"):]] = dict(
                s, workload=w, target=RELMSE_S_TARGET, met=s["median"] >= RELMSE_S_TARGET)
    return out


def run_matrix(work, peers, repeat, out_dir, run, log=print, variants=None,
               mitsuba_modes=("megakernel", "wavefront")):
    """Runs every workload x renderer `repeat` times, interleaved (the order of a round reversed
    every other round), through `run(renderer, scene,
    image, seed) -> seconds`; returns the rows ({"workload", "renderer", "lights", "runs"}, a run
    None where it failed). Images of the last round stay in out_dir/peers/."""
    import numpy as np  # noqa: F401 (fail early, before hours of rendering, if it is missing)

    img_dir = Path(out_dir) / "peers"
    img_dir.mkdir(parents=True, exist_ok=True)
    plan = [(w, r) for w in work for r in renderers(w, peers, variants, mitsuba_modes)]
    runs = {(w["name"], r["name"]): [] for w, r in plan}
    refs = {w["name"]: read_rgb(w["reference"]) for w in work if w["reference"] is not None}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(repeat):
            # The order reversed every other round, so that a slow spell starting or ending
            # mid-round does not always land on the same renderer.
            for w, r in (plan if k % 2 == 0 else plan[::-1]):
                scene = scene_file(w, k, Path(tmp) / f"{w['name']}-{k}.json")
                image = img_dir / f"{w['name']}-{r['name']}.exr"
                load = os.getloadavg()[0]
                try:
                    seconds = run(r, scene, image, k)
                except Exception as e:  # a failed run is a hole in the table, not the end
                    log(f"bench: round {k + 1}/{repeat} {w['name']} {r['name']} failed: {e}")
                    runs[(w["name"], r["name"])].append(None)
                    continue
                paths = w["width"] * w["height"] * w["spp"]
                res = {"round": k + 1, "seed": k, "seconds": seconds,
                       "paths_per_s": paths / seconds, "load_before": round(load, 2)}
                if w["name"] in refs:
                    res["relmse"] = relmse(read_rgb(image), refs[w["name"]])
                    res["relmse_x_s"] = res["relmse"] * seconds
                runs[(w["name"], r["name"])].append(res)
                log(f"bench: round {k + 1}/{repeat} {w['name']} {r['name']}: {seconds:.2f} s, "
                    f"{res['paths_per_s'] / 1e6:.3f} M paths/s"
                    + (f", relMSE {res['relmse']:.5f}" if "relmse" in res else ""))
    rows = []
    for w, r in plan:
        rr = runs[(w["name"], r["name"])]
        ok = [x for x in rr if x is not None]
        row = {"workload": w["name"], "renderer": r["name"], "lights": r["lights"],
               "args": r["args"], "runs": rr}
        for key in ("seconds", "paths_per_s", "relmse", "relmse_x_s"):
            vals = [x[key] for x in ok if key in x]
            if vals:
                row[key] = {"median": statistics.median(vals), "min": min(vals), "max": max(vals)}
        rows.append(row)
    return rows


def fmt(s, scale=1.0, digits=2):
    if not s:
        return "—"
    return (f"{s['median'] * scale:.{digits}f} ({s['min'] * scale:.{digits}f}–"
            f"{s['max'] * scale:.{digits}f})")


def markdown(report):
    lines = ["| workload | renderer | lights | seconds | M paths/s | relMSE | relMSE x s |",
             "|---|---|---|---:|---:|---:|---:|"]
    for r in report["rows"]:
        lines.append(f"| {r['workload']} | {r['renderer']} | {r['lights']} | "
                     f"{fmt(r.get('seconds'))} | {fmt(r.get('paths_per_s'), 1e-6, 3)} | "
                     f"{fmt(r.get('relmse'), 1, 4)} | {fmt(r.get('relmse_x_s'), 1, 3)} |")
    lines += ["", "Medians over the rounds, (min–max) in brackets; ratios below are taken within "
              "each round.", "",
              "| ratio | per round | median | target |", "|---|---|---:|---|"]
    d = report["ratios"]

    def rounds(s):
        return ", ".join("—" if x is None else f"{x:.2f}" for x in s["per_round"])

    for w, per in d["wall_time_over_swell"].items():
        for name, s in per.items():
            base = "swell-independent" if w == "cornell-reference" else "swell"
            lines.append(f"| {w}: {name} seconds / {base} seconds | {rounds(s)} | "
                         f"{s['median']:.2f} | |")
    for w, s in d["paths_per_s_swell_over_mitsuba"].items():
        lines.append(f"| {w}: swell paths/s / mitsuba-megakernel paths/s | {rounds(s)} | "
                     f"{s['median']:.2f} | >= {s['target']} ({'met' if s['met'] else 'not met'}) |")
    for name, s in d["relmse_s_cycles_over_swell"].items():
        lines.append(f"| {s['workload']}: cycles relMSE x s / swell-{name} relMSE x s | "
                     f"{rounds(s)} | {s['median']:.2f} | >= {s['target']} "
                     f"({'met' if s['met'] else 'not met'}) |")
    for peer, why in report["peers_absent"].items():
        lines.append(f"\n{peer}: skipped, {why}.")
    return "\n".join(lines) + "\n"


def plot(report, path):
    """Three panels: seconds over swell's per workload and renderer; swell's paths/s over
    Mitsuba megakernel's; Cycles' relMSE x seconds over swell's per sampler. Bars are the median
    of the per-round ratios, whiskers their range. Nothing when there is no ratio."""
    d = report["ratios"]
    if not any(d.values()):
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 5.5))

    def bars(ax, items, title, ylabel, target=None, rotation=25):
        labels = [k for k, _ in items]
        med = [s["median"] for _, s in items]
        err = [[s["median"] - s["min"] for _, s in items], [s["max"] - s["median"] for _, s in items]]
        ax.bar(range(len(items)), med, yerr=err, capsize=4, color="tab:blue")
        ax.set_xticks(range(len(items)))
        ax.set_xticklabels(labels, rotation=rotation, ha="right" if rotation < 90 else "center",
                           fontsize=8)
        ax.axhline(1.0, color="grey", lw=0.8)
        if target:
            ax.axhline(target, color="tab:red", ls="--", lw=1, label=f"target {target}")
            ax.legend(fontsize=8)
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(ylabel)
        ax.grid(True, axis="y", alpha=0.3)

    bars(axes[0], [(f"{w}\n{n}", s) for w, per in d["wall_time_over_swell"].items()
                   for n, s in per.items()],
         "seconds over swell's (above 1: swell faster)", "ratio, median of rounds",
         rotation=90)
    bars(axes[1], list(d["paths_per_s_swell_over_mitsuba"].items()),
         "swell paths/s over Mitsuba llvm_ad_rgb megakernel", "ratio", PATHS_TARGET)
    bars(axes[2], list(d["relmse_s_cycles_over_swell"].items()),
         "Cycles relMSE x s over swell's (Cornell reference)", "ratio", RELMSE_S_TARGET)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def main(args):
    """`bench.py --matrix peers`: writes out/bench/peers.json, peers.md and peers.png."""
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    peers, missing = detect_peers()
    for peer, why in missing.items():
        print(f"bench: peer {peer} skipped: {why}", file=sys.stderr)
    for peer, p in peers.items():
        print(f"bench: peer {peer}: {p['version']}", file=sys.stderr)
    work = workloads(args.spp)
    if getattr(args, "workloads", None):
        wanted = [w.strip() for w in args.workloads.split(",") if w.strip()]
        unknown = sorted(set(wanted) - {w["name"] for w in work})
        if unknown:
            print(f"bench: --workloads: unknown workload(s) {', '.join(unknown)} (known: "
                  f"{', '.join(w['name'] for w in work)})", file=sys.stderr)
            sys.exit(2)
        work = [w for w in work if w["name"] in wanted]
    present = []
    for w in work:
        files = [w["scene"]] + ([w["reference"]] if w["reference"] else [])
        if all(Path(f).exists() for f in files):
            present.append(w)
        else:
            print(f"bench: skipping workload {w['name']}: {', '.join(str(f) for f in files)} "
                  "absent", file=sys.stderr)

    def run(renderer, scene, image, seed):
        return run_one(renderer, peers, args.binary, scene, image, seed)

    started = time.time()
    devices = [d.strip() for d in args.devices.split(",")] if getattr(args, "devices", None) else None
    try:
        variants = swell_variants(devices, getattr(args, "swell_variants", None))
    except ValueError as e:
        print(f"bench: {e}", file=sys.stderr)
        sys.exit(2)
    modes = tuple(m.strip() for m in os.environ.get("SWELL_MITSUBA_MODES",
                                                     "megakernel,wavefront").split(","))
    rows = run_matrix(present, peers, args.repeat, out_dir, run,
                      log=lambda m: print(m, file=sys.stderr, flush=True), variants=variants,
                      mitsuba_modes=modes)
    report = {"matrix": "peers", "repeat": args.repeat, "command": " ".join(sys.argv),
              "swell_variants": variants, "mitsuba_modes": list(modes),
              "load_average_at_end": os.getloadavg(),
              "minutes": (time.time() - started) / 60,
              "peers": {k: v["version"] for k, v in peers.items()}, "peers_absent": missing,
              "workloads": [{k: str(v) if isinstance(v, Path) else v for k, v in w.items()}
                            for w in present],
              "rows": rows, "ratios": derive(rows)}
    (out_dir / "peers.json").write_text(json.dumps(report, indent=2))
    md = markdown(report)
    (out_dir / "peers.md").write_text(md)
    print(md)
    if plot(report, out_dir / "peers.png"):
        print(f"bench: wrote {out_dir / 'peers.json'}, peers.md, peers.png", file=sys.stderr)
