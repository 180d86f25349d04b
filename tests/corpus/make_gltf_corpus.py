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


if __name__ == "__main__":
    main()
