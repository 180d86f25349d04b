#!/usr/bin/env python3
"""Writes the glTF cases of the malformed-input corpus (README.md, "glTF"): each a small file with
one thing wrong, built from one valid triangle. Run from anywhere; it writes beside itself.
   python3 tests/corpus/make_gltf_corpus.py"""
import base64
import copy
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def data_uri(data, mime="application/octet-stream"):
    return "data:%s;base64,%s" % (mime, base64.b64encode(data).decode())


# One triangle: 3 float positions (36 bytes) and 3 ushort indices (6 bytes, padded to 8).
POSITIONS = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
INDICES = struct.pack("<3H", 0, 1, 2) + b"\0\0"


def triangle(positions=POSITIONS, indices=INDICES):
    data = positions + indices
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"name": "tri", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": len(data), "uri": data_uri(data)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
            {"buffer": 0, "byteOffset": len(positions), "byteLength": 6},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],
    }


def glb(doc, bin_data):
    j = json.dumps(doc).encode()
    j += b" " * (-len(j) % 4)
    b = bin_data + b"\0" * (-len(bin_data) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j + struct.pack("<II", len(b), 0x004E4942) + b
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def glb_triangle():
    doc = triangle()
    data = POSITIONS + INDICES
    doc["buffers"] = [{"byteLength": len(data)}]
    return glb(doc, data)


def write(name, content):
    mode = "wb" if isinstance(content, bytes) else "w"
    with open(os.path.join(HERE, name), mode) as f:
        f.write(content if isinstance(content, bytes) else json.dumps(content, indent=1) + "\n")


def main():
    good = glb_triangle()
    write("gltf_truncated.glb", good[: len(good) // 2])
    write("gltf_wrong_magic.glb", b"gLTF" + good[4:])
    bad_chunk = bytearray(good)
    struct.pack_into("<I", bad_chunk, 12, len(good))  # the JSON chunk's length past the end
    write("gltf_chunk_length.glb", bytes(bad_chunk))

    d = triangle()
    d["accessors"][0]["count"] = 30  # 360 bytes from a 36-byte view
    write("gltf_accessor_past_buffer.gltf", d)

    d = triangle()
    d["bufferViews"][0]["byteLength"] = 400  # past the 44-byte buffer
    write("gltf_buffer_view_past_buffer.gltf", d)

    write("gltf_index_out_of_range.gltf", triangle(indices=struct.pack("<3H", 0, 1, 7) + b"\0\0"))

    nan = struct.pack("<9f", 0, 0, 0, 1, float("nan"), 0, 0, 1, 0)
    write("gltf_nan_position.gltf", triangle(positions=nan))

    d = triangle()
    d["bufferViews"][0]["byteStride"] = 4  # less than the 12-byte element
    write("gltf_byte_stride.gltf", d)

    d = triangle()
    sparse_idx = struct.pack("<H", 9) + b"\0\0"
    sparse_val = struct.pack("<3f", 5, 5, 5)
    data = POSITIONS + INDICES + sparse_idx + sparse_val
    d["buffers"] = [{"byteLength": len(data), "uri": data_uri(data)}]
    d["bufferViews"] += [{"buffer": 0, "byteOffset": 44, "byteLength": 2},
                         {"buffer": 0, "byteOffset": 48, "byteLength": 12}]
    d["accessors"][0]["sparse"] = {"count": 1,
                                   "indices": {"bufferView": 2, "componentType": 5123},
                                   "values": {"bufferView": 3}}
    write("gltf_sparse_index_out_of_range.gltf", d)

    def textured(image):
        d = triangle()
        d["materials"] = [{"name": "painted",
                           "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        d["meshes"][0]["primitives"][0]["material"] = 0
        d["textures"] = [{"source": 0}]
        d["images"] = [image]
        return d

    write("gltf_missing_image.gltf", textured({"uri": "does-not-exist.png"}))
    write("gltf_corrupt_image.gltf",
          textured({"uri": data_uri(b"\x89PNG\r\n\x1a\n" + b"\0" * 40, "image/png")}))

    def with_camera(camera):
        d = triangle()
        d["cameras"] = [camera]
        d["nodes"].append({"camera": 0, "translation": [0, 0, 3]})
        d["scenes"][0]["nodes"].append(1)
        return d

    write("gltf_camera_yfov_zero.gltf",
          with_camera({"type": "perspective", "perspective": {"yfov": 0, "znear": 0.1}}))
    # JSON has no NaN: a file that says NaN is not JSON, and 1e999 overflows double.
    text = json.dumps(with_camera({"type": "perspective",
                                   "perspective": {"yfov": 12345, "znear": 0.1}}), indent=1)
    with open(os.path.join(HERE, "gltf_camera_yfov_nan.gltf"), "w") as f:
        f.write(text.replace("12345", "NaN") + "\n")
    with open(os.path.join(HERE, "gltf_camera_yfov_infinite.gltf"), "w") as f:
        f.write(text.replace("12345", "1e999") + "\n")
    def with_alpha(**material):
        d = triangle()
        d["materials"] = [dict(name="leaf", **material)]
        d["meshes"][0]["primitives"][0]["material"] = 0
        return d

    write("gltf_alpha_cutoff_negative.gltf", with_alpha(alphaMode="MASK", alphaCutoff=-0.5))
    write("gltf_alpha_mode_unknown.gltf", with_alpha(alphaMode="CLIP"))
    text = json.dumps(with_alpha(alphaMode="MASK", alphaCutoff=12345), indent=1)
    with open(os.path.join(HERE, "gltf_alpha_cutoff_nan.gltf"), "w") as f:
        f.write(text.replace("12345", "NaN") + "\n")
    write("gltf_orthographic_camera.gltf",
          with_camera({"type": "orthographic", "name": "top",
                       "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}}))

    d = triangle()
    d["extensionsUsed"] = ["EXT_unknown_thing"]
    d["extensionsRequired"] = ["EXT_unknown_thing"]
    write("gltf_unknown_required_extension.gltf", d)
    d = triangle()
    d["extensionsUsed"] = ["KHR_draco_mesh_compression"]
    d["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    write("gltf_draco.gltf", d)
    d = triangle()
    d["extensionsUsed"] = ["EXT_meshopt_compression"]
    write("gltf_meshopt.gltf", d)

    def with_light(light):
        d = triangle()
        d["extensionsUsed"] = ["KHR_lights_punctual"]
        d["extensions"] = {"KHR_lights_punctual": {"lights": [light]}}
        d["nodes"].append({"extensions": {"KHR_lights_punctual": {"light": 0}},
                           "translation": [0, 0, 2]})
        d["scenes"][0]["nodes"].append(1)
        return d

    write("gltf_light_negative_intensity.gltf", with_light({"type": "point", "intensity": -5}))
    write("gltf_light_unknown_type.gltf", with_light({"type": "area", "intensity": 5}))

    d = triangle()
    d["buffers"][0]["uri"] = "does-not-exist.bin"
    write("gltf_missing_buffer.gltf", d)
    d["buffers"][0]["uri"] = "gltf_short_buffer.bin"
    write("gltf_short_buffer.gltf", d)
    write("gltf_short_buffer.bin", POSITIONS[:10])

    d = triangle()
    d["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]
    write("gltf_node_cycle.gltf", d)

    # Warnings, not errors: the file renders.
    d = triangle()
    d["extensionsUsed"] = ["EXT_unknown_thing"]
    write("gltf_unknown_used_extension.gltf", d)
    d = triangle()
    d["meshes"].append({"name": "dots", "primitives": [{"attributes": {"POSITION": 0},
                                                         "mode": 0}]})
    d["nodes"].append({"mesh": 1})
    d["scenes"][0]["nodes"].append(1)
    write("gltf_points_mode.gltf", d)
    write("gltf_light_range.gltf", with_light({"type": "point", "intensity": 5, "range": 3}))


def seeds():
    """Valid files for the glTF fuzzer (tests/fuzz/seeds/): a GLB, and a .gltf with a camera, the
    three kinds of light, a textured material with KHR_texture_transform, a sparse accessor, an
    interleaved buffer view, a node hierarchy with TRS and a mirroring matrix."""
    out = os.path.join(HERE, "..", "fuzz", "seeds")
    with open(os.path.join(out, "gltf_triangle.glb"), "wb") as f:
        f.write(glb_triangle())
    d = triangle()
    # A 1x1 PNG (the fuzzer makes its images up; the bytes only need to be there).
    png = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4z8AAAAMBAQDJ/pLvAAAAAElFTkSuQmCC")
    uvs = struct.pack("<6f", 0, 0, 1, 0, 0, 1)
    inter = struct.pack("<12f", 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0) + struct.pack("<6f", 0, 1, 0, 0, 1, 0)
    sparse_idx = struct.pack("<B", 2) + b"\0\0\0"
    sparse_val = struct.pack("<3f", 0, 2, 0)
    data = POSITIONS + INDICES + uvs + inter + sparse_idx + sparse_val
    d["buffers"] = [{"byteLength": len(data), "uri": data_uri(data)}]
    o = len(POSITIONS) + len(INDICES)
    d["bufferViews"] += [{"buffer": 0, "byteOffset": o, "byteLength": 24},
                         {"buffer": 0, "byteOffset": o + 24, "byteLength": 72, "byteStride": 24},
                         {"buffer": 0, "byteOffset": o + 96, "byteLength": 1},
                         {"buffer": 0, "byteOffset": o + 100, "byteLength": 12}]
    d["accessors"] += [
        {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC3"},
        {"bufferView": 3, "byteOffset": 12, "componentType": 5126, "count": 3, "type": "VEC3"},
        {"componentType": 5126, "count": 3, "type": "VEC3",
         "sparse": {"count": 1, "indices": {"bufferView": 4, "componentType": 5121},
                    "values": {"bufferView": 5}}},
    ]
    d["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 2
    d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 4
    d["meshes"][0]["primitives"][0]["material"] = 0
    d["meshes"].append({"primitives": [{"attributes": {"POSITION": 3}, "mode": 5}]})
    d["meshes"].append({"primitives": [{"attributes": {"POSITION": 5}}]})
    d["materials"] = [{"name": "painted", "emissiveFactor": [1, 0, 0],
                       "pbrMetallicRoughness": {"baseColorTexture": {
                           "index": 0, "extensions": {"KHR_texture_transform": {
                               "offset": [0.5, 0], "rotation": 0.3, "scale": [2, 2]}}}},
                       "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 3},
                                      "KHR_materials_transmission": {"transmissionFactor": 0.5},
                                      "KHR_materials_ior": {"ior": 1.4},
                                      "KHR_materials_volume": {"thicknessFactor": 1}}}]
    d["textures"] = [{"source": 0}]
    d["images"] = [{"uri": data_uri(png, "image/png")}]
    d["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}]
    d["extensionsUsed"] = ["KHR_lights_punctual", "KHR_texture_transform",
                           "KHR_materials_emissive_strength", "KHR_materials_transmission",
                           "KHR_materials_ior", "KHR_materials_volume"]
    d["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"type": "point", "intensity": 100},
        {"type": "spot", "intensity": 50, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}},
        {"type": "directional", "intensity": 3, "color": [1, 0.9, 0.8]}]}}
    d["nodes"] = [
        {"mesh": 0, "children": [1, 2], "translation": [0, 0, -1], "rotation": [0, 0.38, 0, 0.92]},
        {"mesh": 1, "scale": [1, 2, 1]},
        {"mesh": 2, "matrix": [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]},
        {"camera": 0, "translation": [0, 0, 4]},
        {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0, 2, 2]},
        {"extensions": {"KHR_lights_punctual": {"light": 1}}, "translation": [0, 3, 0]},
        {"extensions": {"KHR_lights_punctual": {"light": 2}}},
    ]
    d["scenes"] = [{"nodes": [0, 3, 4, 5, 6]}]
    with open(os.path.join(out, "gltf_features.gltf"), "w") as f:
        f.write(json.dumps(d, indent=1) + "\n")


if __name__ == "__main__":
    main()
    seeds()
