#!/usr/bin/env python3
"""Writes the checkpoint cases of the corpus (checkpoint_*.ck) and the checkpoint fuzzer's seeds
(tests/fuzz/seeds/*.ck) in the layout of host/render/checkpoint.h (format 3, "SWELLCK3"). Run it
again when that layout changes: python3 tests/corpus/make_checkpoints.py"""
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
SEEDS = os.path.join(HERE, "..", "fuzz", "seeds")


def fnv1a(data):
    h = 14695981039346656037
    for b in data:
        h ^= b
        h = (h * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def checkpoint(width, height, sums, counts, samples_done=None, doubles=None, magic=b"SWELLCK3",
               header=None, checksum=True, aovs=None):
    if samples_done is None:
        samples_done = sum(counts)
    if header is None:
        header = {"identity": {"width": width, "height": height, "max_bounces": 8},
                  "samples_done": samples_done, "width": width, "height": height}
        if doubles is not None:
            header["double_sums"] = True
        if aovs is not None:
            header["aovs"] = True
    text = json.dumps(header, separators=(",", ":")).encode()
    body = magic + struct.pack("<I", len(text)) + text
    body += struct.pack("<%df" % len(sums), *sums)
    body += struct.pack("<%dI" % len(counts), *counts)
    if aovs is not None:
        body += struct.pack("<%df" % len(aovs), *aovs)
    if doubles is not None:
        body += struct.pack("<%dd" % len(doubles), *doubles)
    if checksum:
        body += struct.pack("<Q", fnv1a(body))
    return body


def write(folder, name, data):
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


# 2x1 pixels, 3 samples: 2 in the first pixel, 1 in the second.
SUMS = [0.5, 0.25, 0.125, 6.0, 0.75, 0.5, 0.25, 3.0]
COUNTS = [2, 1]
valid = checkpoint(2, 1, SUMS, COUNTS)


def with_sum(index, value):
    sums = list(SUMS)
    sums[index] = value
    return checkpoint(2, 1, sums, COUNTS)


flipped = bytearray(valid)
flipped[len(valid) - 8 - 8 - 5] ^= 0x10  # a bit of the second pixel's sums
write(HERE, "checkpoint_format2.ck", checkpoint(2, 1, SUMS, COUNTS, magic=b"SWELLCK2"))
write(HERE, "checkpoint_format1.ck", checkpoint(2, 1, SUMS, COUNTS, magic=b"SWELLCK1",
                                                 checksum=False))
write(HERE, "checkpoint_checksum_mismatch.ck", bytes(flipped))
write(HERE, "checkpoint_trailing_bytes.ck", valid + b"\0\0\0")
write(HERE, "checkpoint_truncated.ck", valid[:-10])
write(HERE, "checkpoint_huge_film.ck",
      checkpoint(0, 0, [], [], header={"identity": {}, "samples_done": 0, "width": 65536,
                                       "height": 16384}))
write(HERE, "checkpoint_nan_sum.ck", with_sum(4, math.nan))
write(HERE, "checkpoint_inf_sum.ck", with_sum(1, math.inf))
write(HERE, "checkpoint_negative_sum.ck", with_sum(2, -1e30))
write(HERE, "checkpoint_counts.ck", checkpoint(2, 1, SUMS, [3, 0]))
write(HERE, "checkpoint_header_not_json.ck",
      b"SWELLCK3" + struct.pack("<I", 5) + b"{\"ide" + b"\0" * 8)
# The AOV sums of each pixel (render/film.h): albedo RGB, depth, normal XYZ, hits. Two samples in
# the first pixel, both hits; one in the second, a miss.
AOVS = [1.5, 1.0, 0.5, 4.0, 0.0, 2.0, 0.0, 2.0, 0.25, 0.25, 0.25, 0.0, 0.0, 0.0, 0.0, 0.0]
aovs_hits = list(AOVS)
aovs_hits[15] = 2.0  # two hits in a pixel of one sample
write(HERE, "checkpoint_aov_hits.ck", checkpoint(2, 1, SUMS, COUNTS, aovs=aovs_hits))

os.makedirs(SEEDS, exist_ok=True)
write(SEEDS, "checkpoint_2x1.ck", valid)
write(SEEDS, "checkpoint_2x1_double_sums.ck",
      checkpoint(2, 1, SUMS, COUNTS, doubles=[float(v) for v in SUMS]))
write(SEEDS, "checkpoint_2x1_aovs.ck", checkpoint(2, 1, SUMS, COUNTS, aovs=AOVS))
