#!/usr/bin/python3
"""Per-sphere figures of a furnace-spheres.json render: furnace_numbers.py IMAGE.exr [...]

For each of the six spheres (make_furnace_gltf.py), the mean of the image over its disc, at its
centre (view at normal incidence: projected radius < 0.3 R) and on its rim (0.9 R to 0.97 R,
cos(view) 0.24 to 0.44), as the mean of R, G and B. In a white furnace these are albedos: 1 is
energy conserving, below 1 loses energy, above 1 creates it. Needs /usr/bin/python3 (numpy,
python3-openimageio)."""
import sys
import numpy as np
import OpenImageIO as oiio

names = ["lambert", "dielectric_r1", "dielectric_r05", "dielectric_r02", "metal_r02", "metal_r1"]
for path in sys.argv[1:]:
    px = oiio.ImageBuf(path).get_pixels(oiio.FLOAT)[:, :, :3].mean(axis=2)
    h, w = px.shape
    scale = h / 4.0  # the camera sees 4 units vertically (furnace-spheres.json)
    ys, xs = np.mgrid[0:h, 0:w] + 0.5
    print(path)
    print(f"  {'sphere':16s} {'disc':>7s} {'centre':>7s} {'rim':>7s}")
    for k, name in enumerate(names):
        cx, cy = w / 2 + (2.0 * (k % 3) - 2.0) * scale, h / 2 - (1.0 - 2.0 * (k // 3)) * scale
        r = np.hypot(xs - cx, ys - cy) / (0.5 * scale)
        f = lambda m: px[m].mean()
        print(f"  {name:16s} {f(r < 0.97):7.4f} {f(r < 0.3):7.4f} {f((r > 0.9) & (r < 0.97)):7.4f}")
