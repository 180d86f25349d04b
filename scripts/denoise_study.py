#!/usr/bin/python3
"""The denoiser's table (docs/denoising.md): relMSE of raw and denoised renders against the shared
references at 4, 16, 64 and 256 spp, the spp at which raw matches denoised-at-16, the denoiser's
seconds at 512 x 512, and the images side by side (raw 16 spp, denoised 16 spp, reference).

  PYTHONPATH=build/python /usr/bin/python3 scripts/denoise_study.py [--aovs] > out/denoise.json
  PYTHONPATH=build/python /usr/bin/python3 scripts/denoise_study.py --time-only  # the seconds only
"""
import json
import math
import os
import statistics
import sys
import time

import numpy as np
import OpenImageIO as oiio
import swell

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
REF = os.path.join(ROOT, "..", "shared", "reference")
SCENES = {
    # Cycles' settings, from each reference's README.
    "cbox": dict(path=os.path.join(REF, "cbox-original", "CornellBox-Original-nodup.obj"),
                 reference=os.path.join(REF, "cbox-original", "reference.exr"),
                 options=dict(camera_pos=(0, 1, 3.9), look_at=(0, 1, 0), fov=40, width=256,
                              height=256, max_bounces=64, two_sided_lights=True)),
    "studio": dict(path=os.path.join(REF, "studio-sunset", "scene.json"),
                   reference=os.path.join(REF, "studio-sunset", "reference.exr"),
                   options=dict(width=320, height=240, max_bounces=64)),
}
SPPS = [4, 16, 64, 256]
USE_AOVS = "--aovs" in sys.argv


def srgb(x):
    x = np.clip(x, 0, 1)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * x ** (1 / 2.4) - 0.055)


def save_strip(path, images):
    strip = np.concatenate([srgb(i) for i in images], axis=1)
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(strip.shape[1], strip.shape[0], 3, oiio.UINT8))
    out.write_image((strip * 255 + 0.5).astype(np.uint8))
    out.close()


def denoised_of(r):
    if USE_AOVS:
        return swell.denoise(r.image, albedo=r.aovs["albedo"], normal=r.aovs["normal"])
    return swell.denoise(r.image)


result = {}
for name, s in ({} if "--time-only" in sys.argv else SCENES).items():
    scene = swell.load_scene(s["path"])
    reference = oiio.ImageBuf(s["reference"]).get_pixels(oiio.FLOAT)[..., :3]
    rows = []
    for spp in SPPS:
        kw = dict(s["options"], spp=spp)
        if USE_AOVS:
            kw["aovs"] = ("albedo", "normal")
        r = swell.render(scene, **kw)
        d = denoised_of(r)
        raw_c, den_c = swell.compare(r, reference), swell.compare(d, reference)
        rows.append(dict(spp=spp, seconds=r.stats["wall_s"], raw_relmse=raw_c["relmse_mean"],
                         denoised_relmse=den_c["relmse_mean"],
                         raw_block_p95=raw_c["block_rel_error_p95"],
                         denoised_block_p95=den_c["block_rel_error_p95"],
                         denoised_rel_mean_error=den_c["rel_mean_error"]))
        print(name, rows[-1], file=sys.stderr)
        if spp == 16:
            os.makedirs(os.path.join(ROOT, "docs", "images"), exist_ok=True)
            suffix = "-aovs" if USE_AOVS else ""
            save_strip(os.path.join(ROOT, "docs", "images", f"denoise-{name}{suffix}.png"),
                       [r.image, d, reference])
    # Raw relMSE falls as 1/spp (checked across the rows): the spp at which raw matches the
    # denoised 16 spp, from the 256 spp row.
    d16 = next(r for r in rows if r["spp"] == 16)["denoised_relmse"]
    r256 = rows[-1]["raw_relmse"]
    result[name] = dict(rows=rows, raw_spp_matching_denoised_16=256 * r256 / d16)

# The denoiser's time at 256 x 256 and 512 x 512 (beauty only, and with two auxiliary images,
# each prefiltered): median of 5.
for size in (256, 512):
    image = np.random.default_rng(1).random((size, size, 3), dtype=np.float32)
    aux = np.full_like(image, 0.5)
    for label, args in [("beauty", {}), ("beauty_albedo_normal", dict(albedo=aux, normal=aux))]:
        times = []
        for _ in range(5):
            t = time.perf_counter()
            swell.denoise(image, **args)
            times.append(time.perf_counter() - t)
        result[f"denoise_{size}_seconds_{label}"] = statistics.median(times)
json.dump(result, sys.stdout, indent=2)
print()
