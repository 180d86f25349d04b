#!/usr/bin/env python3
"""Writes ground-lights.gltf: a ground quad under DamagedHelmet, a KHR_lights_punctual sun and
point light, and a perspective camera, each placed by a node hierarchy (parents with translation,
children with rotation), so that a swell render and a Cycles render (through Blender's importer)
check the loader's lights, cameras and node transforms. Run it here; it prints the camera as a
scene-file camera (pos, look_at, fov) for the Cycles side, which cannot use a glTF camera."""
import base64, json, math, struct

def normalize(v):
    n = math.sqrt(sum(c * c for c in v)); return [c / n for c in v]

def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]

def quat_of_basis(x, y, z):  # rotation matrix with columns x, y, z -> quaternion (x, y, z, w)
    m = [[x[0], y[0], z[0]], [x[1], y[1], z[1]], [x[2], y[2], z[2]]]
    t = m[0][0] + m[1][1] + m[2][2]
    if t > 0:
        s = 0.5 / math.sqrt(t + 1)
        return [(m[2][1] - m[1][2]) * s, (m[0][2] - m[2][0]) * s, (m[1][0] - m[0][1]) * s, 0.25 / s]
    i = max(range(3), key=lambda k: m[k][k]); j, k = (i + 1) % 3, (i + 2) % 3
    s = 2 * math.sqrt(1 + m[i][i] - m[j][j] - m[k][k]); q = [0, 0, 0, 0]
    q[i] = 0.25 * s; q[j] = (m[j][i] + m[i][j]) / s; q[k] = (m[k][i] + m[i][k]) / s
    q[3] = (m[k][j] - m[j][k]) / s
    return q

def look_rotation(forward, up=(0, 1, 0)):  # a node's -z along forward, +y towards up
    back = normalize([-c for c in forward]); right = normalize(cross(up, back))
    return quat_of_basis(right, cross(back, right), back)

y, h = -0.92, 3.0  # the ground's height (the helmet reaches down to y = -0.90) and half size
pos = [-h, y, -h, h, y, -h, h, y, h, -h, y, h]
nrm = [0, 1, 0] * 4
idx = [0, 2, 1, 0, 3, 2]  # counter-clockwise seen from +y
blob = struct.pack("<12f", *pos) + struct.pack("<12f", *nrm) + struct.pack("<6H", *idx)

cam_parent, cam_pos, cam_target, yfov = [0.5, 0.4, 0.0], [2.2, 1.6, 3.4], [0.0, -0.25, 0.0], 0.55
sun_dir = normalize([-0.4, -1.0, -0.6])
point_parent, point_local = [-1.0, 0.5, 0.0], [-0.5, 1.0, 1.2]  # world (-1.5, 1.5, 1.2)

gltf = {
    "asset": {"version": "2.0", "generator": "swell scenes/comparisons/make_lights_gltf.py"},
    "extensionsUsed": ["KHR_lights_punctual"],
    "extensions": {"KHR_lights_punctual": {"lights": [
        {"type": "directional", "name": "sun", "intensity": 683 * 2.0, "color": [1.0, 0.95, 0.9]},
        {"type": "point", "name": "point", "intensity": 683 * 3.0, "color": [0.8, 0.9, 1.0]}]}},
    "scene": 0,
    "scenes": [{"nodes": [0, 1, 3, 5]}],
    "nodes": [
        {"name": "ground", "mesh": 0},
        {"name": "sun", "rotation": look_rotation(sun_dir),
         "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "point", "translation": point_local,
         "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {"name": "point parent", "translation": point_parent, "children": [2]},
        {"name": "camera", "translation": [p - q for p, q in zip(cam_pos, cam_parent)],
         "rotation": look_rotation([t - p for t, p in zip(cam_target, cam_pos)]), "camera": 0},
        {"name": "camera parent", "translation": cam_parent, "children": [4]}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": yfov, "znear": 0.01}}],
    "meshes": [{"name": "ground", "primitives": [
        {"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
    "materials": [{"name": "ground", "pbrMetallicRoughness": {"metallicFactor": 0}}],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
         "min": [-h, y, -h], "max": [h, y, h]},
        {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 96, "byteLength": 12}],
    "buffers": [{"byteLength": len(blob),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
}
json.dump(gltf, open("ground-lights.gltf", "w"), indent=1)
print(json.dumps({"pos": cam_pos, "look_at": cam_target, "up": [0, 1, 0],
                  "fov": round(math.degrees(yfov), 6)}))
