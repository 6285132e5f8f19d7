#!/usr/bin/env python3
"""Writes the glTF test files of tests/gltf.rs (Python 3 standard library only).

    python3 tests/data/gltf/make_cornell.py

- cornell.gltf / cornell.glb: examples/cornell-box (OBJ + MTL) and
  shared/scenes/cornell/camera.json as glTF 2.0. One node and one mesh per
  OBJ object; each quad `f a b c d` becomes the triangles (a, b, c) and
  (a, c, d) with its `vn` normals; baseColorFactor = Kd, metallic 0,
  roughness 1 (twopass's rule maps that to kd = baseColor exactly);
  emissiveFactor = Ke / max(Ke) with KHR_materials_emissive_strength
  max(Ke) (emissiveFactor is clamped to [0, 1]); the camera node's matrix
  puts its -Z on the view direction and +Y on up. The .gltf embeds its
  buffer as a base64 data URI, the .glb carries it in its BIN chunk.
- instancing.gltf / instancing.glb: a small hand-made model whose answers
  are computed by hand in tests/gltf.rs: one mesh used by four nodes
  (translated; rotated and scaled; mirrored, so its winding flips; nested
  under a parent), a u8-indexed quad with UVs and a 2 x 2 PNG texture
  (data URI in the .gltf, a buffer view in the .glb), a non-indexed
  triangle, a u32-indexed triangle strip, a POINTS primitive (skipped), an
  orthographic camera (skipped) before a perspective one, and the three
  KHR_lights_punctual kinds.
- features.gltf: the material extensions (transmission and ior, emissive
  strength, an emissive texture, a base colour texture on texCoord 1), a
  mesh of one good, one zero-area and one zero-normal triangle used by two
  nodes (the repairs counted), a normal under a non-uniform scale, and the
  optional KHR_texture_transform (not supported: a warning). The Khronos
  validator reports its one zero normal (ACCESSOR_VECTOR3_NON_UNIT), on
  purpose.
- bad_indices.gltf: a triangle whose index 7 is out of range (4 vertices).
"""

import base64
import json
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
CORNELL = os.path.join(ROOT, "examples", "cornell-box")
CAMERA = {  # shared/scenes/cornell/camera.json
    "eye": [278.0, 273.0, -800.0],
    "target": [278.0, 273.0, 0.0],
    "up": [0.0, 1.0, 0.0],
    "vfov_deg": 39.3077,
    "width": 256,
    "height": 256,
}
GENERATOR = "twopass tests/data/gltf/make_cornell.py"


class Builder:
    """One buffer of accessors, views and JSON, written as .gltf or .glb."""

    def __init__(self):
        self.bin = bytearray()
        self.gltf = {
            "asset": {"version": "2.0", "generator": GENERATOR},
            "buffers": [],
            "bufferViews": [],
            "accessors": [],
        }

    def view(self, data, target=None):
        while len(self.bin) % 4:
            self.bin.append(0)
        v = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target:
            v["target"] = target
        self.bin += data
        self.gltf["bufferViews"].append(v)
        return len(self.gltf["bufferViews"]) - 1

    def accessor(self, values, kind, component, fmt, target=None, bounds=False):
        """`values`: a list of tuples (or scalars); `fmt` one struct code."""
        flat = [x for v in values for x in (v if isinstance(v, (list, tuple)) else [v])]
        data = struct.pack("<%d%s" % (len(flat), fmt), *flat)
        a = {
            "bufferView": self.view(data, target),
            "componentType": component,
            "count": len(values),
            "type": kind,
        }
        if bounds:
            n = len(values[0])
            a["min"] = [min(v[i] for v in values) for i in range(n)]
            a["max"] = [max(v[i] for v in values) for i in range(n)]
        self.gltf["accessors"].append(a)
        return len(self.gltf["accessors"]) - 1

    def vec3(self, values):
        # Bounds in f32, as the validator compares them.
        values = [tuple(struct.unpack("<3f", struct.pack("<3f", *v))) for v in values]
        return self.accessor(values, "VEC3", 5126, "f", 34962, bounds=True)

    def write_gltf(self, path):
        g = dict(self.gltf)
        uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(self.bin)).decode()
        g["buffers"] = [{"byteLength": len(self.bin), "uri": uri}]
        with open(path, "w") as f:
            json.dump(g, f, indent=1)
            f.write("\n")

    def write_glb(self, path):
        g = dict(self.gltf)
        g["buffers"] = [{"byteLength": len(self.bin)}]
        text = json.dumps(g, separators=(",", ":")).encode()
        text += b" " * (-len(text) % 4)
        binary = bytes(self.bin) + b"\0" * (-len(self.bin) % 4)
        total = 12 + 8 + len(text) + 8 + len(binary)
        with open(path, "wb") as f:
            f.write(struct.pack("<4sII", b"glTF", 2, total))
            f.write(struct.pack("<I4s", len(text), b"JSON") + text)
            f.write(struct.pack("<I4s", len(binary), b"BIN\0") + binary)


def read_mtl(path):
    mats, cur = {}, None
    for line in open(path):
        w = line.split("#")[0].split()
        if not w:
            continue
        if w[0] == "newmtl":
            cur = mats.setdefault(w[1], {})
        elif w[0] in ("Kd", "Ke"):
            cur[w[0]] = [float(x) for x in w[1:4]]
    return mats


def read_obj(path):
    """(object name, material, faces): each face a list of (position, normal)."""
    vs, vns, faces, name, mat = [], [], [], None, None
    for line in open(path):
        w = line.split("#")[0].split()
        if not w:
            continue
        if w[0] == "v":
            vs.append([float(x) for x in w[1:4]])
        elif w[0] == "vn":
            vns.append([float(x) for x in w[1:4]])
        elif w[0] == "o":
            name = w[1]
        elif w[0] == "usemtl":
            mat = w[1]
        elif w[0] == "f":
            face = []
            for c in w[1:]:
                p = c.split("/")
                face.append((vs[int(p[0]) - 1], vns[int(p[2]) - 1]))
            faces.append(face)
    return name, mat, faces


def camera_matrix(cam):
    """Column-major node matrix: X right, Y up, Z backwards, origin the eye."""
    eye, target, up = cam["eye"], cam["target"], cam["up"]
    f = [t - e for t, e in zip(target, eye)]
    n = math.sqrt(sum(x * x for x in f))
    f = [x / n for x in f]
    cross = lambda a, b: [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    r = cross(f, up)
    n = math.sqrt(sum(x * x for x in r))
    r = [x / n for x in r]
    u = cross(r, f)
    back = [-x for x in f]
    return r + [0.0] + u + [0.0] + back + [0.0] + eye + [1.0]


def cornell():
    mtl = read_mtl(os.path.join(CORNELL, "materials.mtl"))
    b = Builder()
    g = b.gltf
    g["extensionsUsed"] = ["KHR_materials_emissive_strength"]
    g["materials"], g["meshes"], g["nodes"] = [], [], []
    mat_index = {}
    for obj in sorted(f for f in os.listdir(CORNELL) if f.endswith(".obj")):
        name, mat, faces = read_obj(os.path.join(CORNELL, obj))
        if mat not in mat_index:
            m = mtl[mat]
            entry = {
                "name": mat,
                "pbrMetallicRoughness": {
                    "baseColorFactor": m["Kd"] + [1.0],
                    "metallicFactor": 0.0,
                    "roughnessFactor": 1.0,
                },
            }
            ke = m.get("Ke", [0, 0, 0])
            if max(ke) > 0:
                s = max(ke)
                entry["emissiveFactor"] = [x / s for x in ke]
                if s != 1.0:
                    entry["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": s}}
            mat_index[mat] = len(g["materials"])
            g["materials"].append(entry)
        positions, normals, indices = [], [], []
        for face in faces:
            base = len(positions)
            for p, n in face:
                positions.append(p)
                normals.append(n)
            for k in range(1, len(face) - 1):
                indices += [base, base + k, base + k + 1]
        prim = {
            "attributes": {"POSITION": b.vec3(positions), "NORMAL": b.vec3(normals)},
            "indices": b.accessor(indices, "SCALAR", 5123, "H", 34963),
            "material": mat_index[mat],
        }
        g["meshes"].append({"name": name, "primitives": [prim]})
        g["nodes"].append({"name": name, "mesh": len(g["meshes"]) - 1})
    aspect = CAMERA["width"] / CAMERA["height"]
    g["cameras"] = [
        {
            "name": "camera",
            "type": "perspective",
            "perspective": {"yfov": math.radians(CAMERA["vfov_deg"]), "aspectRatio": aspect, "znear": 1.0},
        }
    ]
    g["nodes"].append({"name": "camera", "camera": 0, "matrix": camera_matrix(CAMERA)})
    g["scenes"] = [{"nodes": list(range(len(g["nodes"])))}]
    g["scene"] = 0
    b.write_gltf(os.path.join(HERE, "cornell.gltf"))
    b.write_glb(os.path.join(HERE, "cornell.glb"))


def png(width, height, rows):
    """An 8-bit RGB PNG; `rows` a list of lists of (r, g, b)."""
    raw = b"".join(b"\0" + bytes(c for px in row for c in px) for row in rows)
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def instancing(glb):
    b = Builder()
    g = b.gltf
    g["extensionsUsed"] = ["KHR_lights_punctual"]
    image = png(2, 2, [[(255, 0, 0), (0, 255, 0)], [(0, 0, 255), (255, 255, 255)]])
    if glb:
        g["images"] = [{"name": "checker", "bufferView": b.view(image), "mimeType": "image/png"}]
    else:
        uri = "data:image/png;base64," + base64.b64encode(image).decode()
        g["images"] = [{"name": "checker", "uri": uri}]
    g["samplers"] = [{"wrapS": 33071, "wrapT": 33648}]  # clamp, mirror
    g["textures"] = [{"sampler": 0, "source": 0}]
    g["materials"] = [
        {
            "name": "textured",
            "pbrMetallicRoughness": {
                "baseColorFactor": [0.5, 0.5, 0.5, 1.0],
                "baseColorTexture": {"index": 0},
                "metallicFactor": 0.0,
            },
        },
        {
            "name": "polished",
            "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.6, 0.4, 1.0], "roughnessFactor": 0.0},
            "doubleSided": True,
        },
    ]
    # The unit quad in z = 0, counter-clockwise seen from +z, u8 indices.
    quad = b.vec3([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)])
    uv = b.accessor([(0, 1), (1, 1), (1, 0), (0, 0)], "VEC2", 5126, "f", 34962)
    quad_idx = b.accessor([0, 1, 2, 0, 2, 3], "SCALAR", 5121, "B", 34963)
    # A triangle at z = 0.5, not indexed.
    tri = b.vec3([(0, 0, 0.5), (1, 0, 0.5), (0, 1, 0.5)])
    # A strip of two triangles at z = 1, u32 indices.
    strip = b.vec3([(0, 0, 1), (1, 0, 1), (0, 1, 1), (1, 1, 1)])
    strip_idx = b.accessor([0, 1, 2, 3], "SCALAR", 5125, "I", 34963)
    points = b.vec3([(0, 0, 0), (1, 1, 1)])
    g["meshes"] = [
        {
            "name": "Shapes",
            "primitives": [
                {"attributes": {"POSITION": quad, "TEXCOORD_0": uv}, "indices": quad_idx, "material": 0},
                {"attributes": {"POSITION": tri}, "material": 1},
                {"attributes": {"POSITION": strip}, "indices": strip_idx, "mode": 5, "material": 1},
                {"attributes": {"POSITION": points}, "mode": 0},
            ],
        }
    ]
    s = math.sqrt(0.5)
    g["cameras"] = [
        {"type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}},
        {"name": "view", "type": "perspective", "perspective": {"yfov": 0.8, "aspectRatio": 1.5, "znear": 0.1}},
    ]
    g["extensions"] = {
        "KHR_lights_punctual": {
            "lights": [
                {"name": "sun", "type": "directional", "color": [1.0, 0.5, 0.25], "intensity": 683.0},
                {"name": "bulb", "type": "point", "intensity": 68.3, "range": 100.0},
                {
                    "name": "spot",
                    "type": "spot",
                    "color": [0.0, 1.0, 0.0],
                    "intensity": 6.83,
                    "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5},
                },
            ]
        }
    }
    g["nodes"] = [
        {"name": "A", "mesh": 0, "translation": [2, 0, 0]},
        # 90 degrees about +z, scaled by 2: (x, y, z) -> (-2y, 2x, 2z).
        {"name": "B", "mesh": 0, "rotation": [0, 0, s, s], "scale": [2, 2, 2]},
        # Mirrored in x: the winding flips so the quad still faces +z.
        {"name": "Mirror", "mesh": 0, "scale": [-1, 1, 1]},
        {"name": "Parent", "translation": [0, 0, 5], "children": [4]},
        {"name": "Child", "mesh": 0, "translation": [1, 0, 0]},
        {"name": "ortho", "camera": 0},
        # Looking down -z from (0, 0, 10), rotated 90 degrees about +y: looks down -x.
        {"name": "cam", "camera": 1, "translation": [0, 0, 10], "rotation": [0, s, 0, s]},
        # Rotated -90 degrees about x: its -z (where the light shines) is -y; the sun is towards +y.
        {"name": "sun", "rotation": [-s, 0, 0, s], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "bulb", "translation": [0, 3, 0], "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {
            "name": "spot",
            "translation": [1, 2, 3],
            "rotation": [-s, 0, 0, s],
            "extensions": {"KHR_lights_punctual": {"light": 2}},
        },
    ]
    g["scenes"] = [{"nodes": [0, 1, 2, 3, 5, 6, 7, 8, 9]}]
    g["scene"] = 0
    if glb:
        b.write_glb(os.path.join(HERE, "instancing.glb"))
    else:
        b.write_gltf(os.path.join(HERE, "instancing.gltf"))


def bad_indices():
    b = Builder()
    g = b.gltf
    pos = b.vec3([(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)])
    idx = b.accessor([0, 1, 7], "SCALAR", 5123, "H", 34963)
    g["meshes"] = [{"name": "Broken", "primitives": [{"attributes": {"POSITION": pos}, "indices": idx}]}]
    g["nodes"] = [{"mesh": 0}]
    g["scenes"] = [{"nodes": [0]}]
    b.write_gltf(os.path.join(HERE, "bad_indices.gltf"))


def features():
    b = Builder()
    g = b.gltf
    g["extensionsUsed"] = [
        "KHR_materials_transmission",
        "KHR_materials_ior",
        "KHR_materials_emissive_strength",
        "KHR_texture_transform",
    ]
    image = png(2, 2, [[(255, 255, 255), (0, 0, 0)], [(0, 0, 0), (255, 255, 255)]])
    g["images"] = [{"uri": "data:image/png;base64," + base64.b64encode(image).decode()}]
    g["textures"] = [{"source": 0}]
    g["materials"] = [
        {
            "name": "glass",
            "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.9, 0.9, 1], "metallicFactor": 0, "roughnessFactor": 0},
            "extensions": {
                "KHR_materials_transmission": {"transmissionFactor": 1.0},
                "KHR_materials_ior": {"ior": 1.45},
            },
        },
        {
            "name": "lamp",
            "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1]},
            "emissiveFactor": [1.0, 0.5, 0.25],
            "emissiveTexture": {"index": 0},
            "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 8.0}},
        },
        {
            "name": "uv1",
            "pbrMetallicRoughness": {
                "baseColorTexture": {"index": 0, "texCoord": 1, "extensions": {"KHR_texture_transform": {"scale": [2, 2]}}},
                "metallicFactor": 0,
            },
        },
    ]
    # One good triangle, one flat (collinear), one with a zero normal.
    pos = b.vec3([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 0, 1), (1, 0, 1), (0, 1, 1)])
    nrm = b.vec3([(0, 0, 1)] * 6 + [(0, 0, 0), (0, 0, 1), (0, 0, 1)])
    tri = b.vec3([(0, 0, 0), (1, 0, 0), (0, 1, 0)])
    r = math.sqrt(0.5)
    slanted = b.vec3([(r, r, 0)] * 3)
    uv = b.accessor([(0, 0), (1, 0), (0, 1)], "VEC2", 5126, "f", 34962)
    uv9 = b.accessor([(0, 0), (1, 0), (0, 1)] * 3, "VEC2", 5126, "f", 34962)
    g["meshes"] = [
        {"name": "Repairs", "primitives": [{"attributes": {"POSITION": pos, "NORMAL": nrm, "TEXCOORD_0": uv9}, "material": 1}]},
        {"name": "Sheared", "primitives": [{"attributes": {"POSITION": tri, "NORMAL": slanted}, "material": 0}]},
        {"name": "Textured", "primitives": [{"attributes": {"POSITION": tri, "TEXCOORD_0": uv, "TEXCOORD_1": uv}, "material": 2}]},
    ]
    g["nodes"] = [
        {"name": "R1", "mesh": 0},
        {"name": "R2", "mesh": 0, "translation": [0, 0, 3]},
        {"name": "S", "mesh": 1, "scale": [1, 2, 1]},
        {"name": "T", "mesh": 2, "translation": [5, 0, 0]},
    ]
    g["scenes"] = [{"nodes": [0, 1, 2, 3]}]
    b.write_gltf(os.path.join(HERE, "features.gltf"))


if __name__ == "__main__":
    features()
    cornell()
    instancing(False)
    instancing(True)
    bad_indices()
