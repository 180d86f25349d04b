"""Importance sampling on the Cornell box: relMSE against spp for four strategies.

Uniform and cosine-weighted hemisphere sampling find the light only by chance; next-event
estimation (NEE) samples it, and MIS combines both (docs/sampling.md). Renders 128 x 128 against
../shared/reference/cbox-original (Cycles, 256 x 256, averaged down to 128 x 128) and writes
docs/images/importance_sampling.png. Run: PYTHONPATH=build/python /usr/bin/python3 examples/importance_sampling.py
"""
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import OpenImageIO as oiio
import swell

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
ref_dir = os.path.join(root, "..", "shared", "reference", "cbox-original")
reference = oiio.ImageBuf(os.path.join(ref_dir, "reference.exr")).get_pixels(oiio.FLOAT)[..., :3]
reference = reference.reshape(128, 2, 128, 2, 3).mean(axis=(1, 3))  # a 2x2 box: 128 x 128
scene = swell.load_scene(os.path.join(ref_dir, "CornellBox-Original-nodup.obj"))
camera = dict(camera_pos=(0, 1, 3.9), look_at=(0, 1, 0), fov=40, max_bounces=64,
              two_sided_lights=True, width=128, height=128)  # the reference's (its README)
strategies = {"uniform": dict(sampling="uniform", lights="bsdf"),
              "cosine": dict(sampling="cosine", lights="bsdf"),
              "NEE": dict(sampling="cosine", lights="nee"),
              "MIS": dict(sampling="bsdf", lights="mis")}
spps = [1, 2, 4, 8, 16, 32, 64, 128, 256]
fig, (plot, strip) = plt.subplots(2, 1, figsize=(8, 7.5), gridspec_kw=dict(height_ratios=[3, 1.3]))
images = []
for name, strategy in strategies.items():
    errors = []
    for spp in spps:
        r = swell.render(scene, spp=spp, **camera, **strategy)
        errors.append(swell.compare(r, reference)["relmse_mean"])
        if spp == 16:
            images.append(r.image)
    plot.loglog(spps, errors, "o-", label=name)
    print(name, " ".join(f"{e:.4g}" for e in errors), file=sys.stderr)
plot.loglog(spps, [errors[0] / s for s in spps], "k:", label="1/spp")
plot.set(xlabel="samples per pixel", ylabel="relMSE against Cycles", title="Cornell box, 128x128")
plot.legend()
tonemap = lambda x: np.clip(x, 0, 1) ** (1 / 2.2)
strip.imshow(tonemap(np.concatenate(images + [reference], axis=1)))
strip.set_axis_off()
strip.set_title("16 spp: " + ", ".join(strategies) + "; reference")
fig.tight_layout()
fig.savefig(os.path.join(root, "docs", "images", "importance_sampling.png"), dpi=100)
