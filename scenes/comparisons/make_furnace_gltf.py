#!/usr/bin/env python3
"""Writes furnace-spheres.gltf: six spheres of radius 0.5 on a grid in the z = 0 plane, three columns
(x = -2, 0, 2) by two rows (y = 1 above, -1 below), so that each sees its neighbours little, each with a white glTF material (base colour 1), for a white furnace
(furnace-spheres.json: a uniform environment of radiance 1) in swell and in Cycles. There a
material that scatters all it receives is invisible (its pixels are 1), and the image shows the
albedo of each material model. Sphere 0's material, 'lambert', is replaced by a JSON Lambert in
the scene file (the control); the others keep their glTF metallic-roughness materials."""
import base64, json, math, struct

materials = [  # name, metallic, roughness
    ("lambert", 0.0, 1.0), ("dielectric_r1", 0.0, 1.0), ("dielectric_r05", 0.0, 0.5),
    ("dielectric_r02", 0.0, 0.2), ("metal_r02", 1.0, 0.2), ("metal_r1", 1.0, 1.0)]

rings, segments, radius = 32, 64, 0.5
pos, nrm, idx = [], [], []
for i in range(rings + 1):
    th = math.pi * i / rings
    for j in range(segments + 1):
        ph = 2 * math.pi * j / segments
        n = (math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph))
        nrm += n; pos += [radius * c for c in n]
for i in range(rings):
    for j in range(segments):
        a, b = i * (segments + 1) + j, (i + 1) * (segments + 1) + j
        if i > 0: idx += [a, b, a + 1]  # counter-clockwise seen from outside
        if i < rings - 1: idx += [a + 1, b, b + 1]
nv = len(pos) // 3

def centre(k):  # row by row from the top left
    return [2.0 * (k % 3) - 2.0, 1.0 - 2.0 * (k // 3), 0.0]
blob = struct.pack(f"<{len(pos)}f", *pos) + struct.pack(f"<{len(nrm)}f", *nrm)
blob += struct.pack(f"<{len(idx)}I", *idx)

gltf = {
    "asset": {"version": "2.0", "generator": "swell scenes/comparisons/make_furnace_gltf.py"},
    "scene": 0,
    "scenes": [{"nodes": list(range(len(materials)))}],
    "nodes": [{"name": m[0], "mesh": k, "translation": centre(k)}
              for k, m in enumerate(materials)],
    "meshes": [{"name": m[0], "primitives": [
        {"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": k}]}
        for k, m in enumerate(materials)],
    "materials": [{"name": m[0], "pbrMetallicRoughness": {
        "baseColorFactor": [1, 1, 1, 1], "metallicFactor": m[1], "roughnessFactor": m[2]}}
        for m in materials],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3",
         "min": [-radius] * 3, "max": [radius] * 3},
        {"bufferView": 1, "componentType": 5126, "count": nv, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5125, "count": len(idx), "type": "SCALAR"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 12 * nv},
                    {"buffer": 0, "byteOffset": 12 * nv, "byteLength": 12 * nv},
                    {"buffer": 0, "byteOffset": 24 * nv, "byteLength": 4 * len(idx)}],
    "buffers": [{"byteLength": len(blob),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
}
json.dump(gltf, open("furnace-spheres.gltf", "w"))
