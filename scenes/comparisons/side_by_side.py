#!/usr/bin/python3
"""Side by side: side_by_side.py OUT.png A.exr B.exr [--diff SCALE] [--exposure E] [--vertical]

Writes A and B (linear EXR, tone-mapped by the exact sRGB curve after scaling by 2^E), and with
--diff a third panel: (A - B) / B per pixel, averaged over channels and a 4x4 box (to show bias
rather than noise), red where A is brighter and blue where darker, full colour at +-SCALE
(0.1: 10%). --vertical stacks the panels top to bottom. Needs Debian's python3-openimageio and numpy (/usr/bin/python3)."""
import argparse
import numpy as np
import OpenImageIO as oiio

p = argparse.ArgumentParser()
p.add_argument("out"); p.add_argument("a"); p.add_argument("b")
p.add_argument("--diff", type=float, default=0.0); p.add_argument("--exposure", type=float, default=0.0)
p.add_argument("--vertical", action="store_true")
args = p.parse_args()

def read(path):
    img = oiio.ImageBuf(path)
    px = img.get_pixels(oiio.FLOAT)
    if px is None: raise SystemExit(f"{path}: cannot read ({img.geterror()})")
    return px[:, :, :3]

def srgb(x):
    x = np.clip(x * 2.0 ** args.exposure, 0, 1)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)

a, b = read(args.a), read(args.b)
panels = [srgb(a), srgb(b)]
if args.diff > 0:
    k = 4
    h, w = a.shape[0] // k * k, a.shape[1] // k * k
    box = lambda x: x[:h, :w].mean(axis=2).reshape(h // k, k, w // k, k).mean(axis=(1, 3))
    rel = (box(a) - box(b)) / np.maximum(box(b), 1e-3)
    t = np.clip(rel / args.diff, -1, 1).repeat(k, 0).repeat(k, 1)
    d = np.ones(a.shape); d[:h, :w, 1] = 1 - np.abs(t)
    d[:h, :w, 0] = np.where(t < 0, 1 + t, 1); d[:h, :w, 2] = np.where(t > 0, 1 - t, 1)
    panels.append(d)
axis = 0 if args.vertical else 1
gap = np.ones((4, a.shape[1], 3) if args.vertical else (a.shape[0], 4, 3))
strip = np.concatenate([x for p in panels for x in (p, gap)][:-1], axis=axis)
out = oiio.ImageBuf(oiio.ImageSpec(strip.shape[1], strip.shape[0], 3, oiio.UINT8))
out.set_pixels(oiio.ROI(), (strip * 255 + 0.5).astype(np.uint8))
if not out.write(args.out): raise SystemExit(f"{args.out}: {out.geterror()}")
print("wrote", args.out)
