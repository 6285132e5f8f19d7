#!/usr/bin/env python3
"""Test data for textures (tests/texture.rs) and its Mitsuba 3 reference.

Writes, deterministically, with the Python standard library only:

  tests/data/texture/half/     a 1 x 1 wall (z = 0, facing +z) textured half
                               black (u < 0.5), half white (64 x 64 PNG), under a
                               black emitter 0.5 above it (Ke 1); OBJ + MTL
  tests/data/texture/cornell/  the shared Cornell box with its back wall
                               (Kd 1) textured by an 8 x 8 checker of two
                               colours with a red top row (not symmetric under
                               a v flip, so a flipped convention shows), a
                               64 x 64 camera, and the Mitsuba scene.xml that
                               loads exactly these files

then, unless --data-only, renders the textured Cornell box with Mitsuba 3
(`path`, max depth 64, rr depth 5, box filter; the back wall a `bitmap`
texture, sRGB-decoded, filter_type bilinear, wrap repeat; Mitsuba's OBJ
loader flips v as ours does) as the mean of two independent renders of
--spp / 2 samples, into cornell/reference.exr, with reference.json (spp,
versions, and the reference's clamped noise estimated from the two halves).

Usage: /work/venv/bin/python bench/mitsuba/mitsuba_texture.py [--spp 16384] [--data-only]
"""
import argparse
import json
import os
import shutil
import struct
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "tests", "data", "texture")
CORNELL = os.path.join(ROOT, "tests", "data", "cornell")
RES = 64


def write_png(path, width, height, rows):
    """8-bit RGB PNG; rows[y][x] = (r, g, b) codes, top row first."""
    raw = b"".join(b"\x00" + bytes(c for px in row for c in px) for row in rows)

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))


def half_data(d):
    os.makedirs(d, exist_ok=True)
    n = 64
    write_png(os.path.join(d, "half.png"), n, n,
              [[(0, 0, 0) if x < n // 2 else (255, 255, 255) for x in range(n)] for _ in range(n)])
    with open(os.path.join(d, "materials.mtl"), "w") as f:
        f.write("# The wall: Kd 1 times the texture (black for u < 0.5, white beyond).\n"
                "newmtl wall\nKd 1 1 1\nmap_Kd half.png\n\n"
                "# A black emitter of radiance 1 (front face, -z).\n"
                "newmtl light\nKd 0 0 0\nKe 1 1 1\n")
    with open(os.path.join(d, "wall.obj"), "w") as f:
        f.write("# 1 x 1 wall at z = 0 facing +z; u along +x, v (OBJ, up) along +y.\n"
                "mtllib materials.mtl\no wall\n"
                "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                "usemtl wall\nf 1/1 2/2 3/3 4/4\n")
    with open(os.path.join(d, "light.obj"), "w") as f:
        f.write("# The emitter: 1 x 1 at z = 0.5 facing -z.\n"
                "mtllib materials.mtl\no light\n"
                "v 0 0 0.5\nv 0 1 0.5\nv 1 1 0.5\nv 1 0 0.5\n"
                "usemtl light\nf 1 2 3 4\n")


# The checker's two colours (sRGB codes) and the top row's.
CHECK_A = (230, 220, 200)
CHECK_B = (60, 90, 170)
TOP_ROW = (200, 40, 30)


def checker_rows():
    rows = []
    for y in range(8):
        rows.append([TOP_ROW if y == 0 else (CHECK_A if (x + y) % 2 == 0 else CHECK_B)
                     for x in range(8)])
    return rows


SCENE_XML = """<?xml version="1.0" encoding="utf-8"?>
<!-- The Cornell box of tests/data/cornell with its back wall textured
     (checker.png, sRGB, bilinear), made by bench/mitsuba/mitsuba_texture.py. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>
    <default name="res" value="%(res)d"/>
    <integrator type="path">
        <integer name="max_depth" value="64"/>
        <integer name="rr_depth" value="5"/>
        <boolean name="hide_emitters" value="false"/>
    </integrator>
    <sensor type="perspective">
        <string name="fov_axis" value="y"/>
        <float name="fov" value="39.3077"/>
        <float name="near_clip" value="1"/>
        <float name="far_clip" value="10000"/>
        <transform name="to_world">
            <lookat origin="278, 273, -800" target="278, 273, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/>
            <integer name="height" value="$res"/>
            <string name="pixel_format" value="rgb"/>
            <string name="component_format" value="float32"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <bsdf type="diffuse" id="bsdf_white"><rgb name="reflectance" value="0.725, 0.71, 0.68"/></bsdf>
    <bsdf type="diffuse" id="bsdf_red"><rgb name="reflectance" value="0.63, 0.065, 0.05"/></bsdf>
    <bsdf type="diffuse" id="bsdf_green"><rgb name="reflectance" value="0.14, 0.45, 0.091"/></bsdf>
    <bsdf type="diffuse" id="bsdf_light"><rgb name="reflectance" value="0, 0, 0"/></bsdf>
    <bsdf type="diffuse" id="bsdf_back">
        <texture type="bitmap" name="reflectance">
            <string name="filename" value="checker.png"/>
            <string name="filter_type" value="bilinear"/>
            <string name="wrap_mode" value="repeat"/>
            <boolean name="raw" value="false"/>
        </texture>
    </bsdf>
%(shapes)s
</scene>
"""

SHAPES = [("floor_ceiling_white", "bsdf_white", False), ("back_wall", "bsdf_back", False),
          ("left_wall_red", "bsdf_red", False), ("right_wall_green", "bsdf_green", False),
          ("light", "bsdf_light", True), ("short_block_white", "bsdf_white", False),
          ("tall_block_white", "bsdf_white", False)]


def cornell_data(d):
    os.makedirs(d, exist_ok=True)
    write_png(os.path.join(d, "checker.png"), 8, 8, checker_rows())
    for name in ("left_wall_red", "right_wall_green", "light", "short_block_white",
                 "tall_block_white"):
        shutil.copyfile(os.path.join(CORNELL, name + ".obj"), os.path.join(d, name + ".obj"))
    with open(os.path.join(CORNELL, "materials.mtl")) as f:
        mtl = f.read()
    with open(os.path.join(d, "materials.mtl"), "w") as f:
        f.write(mtl + "\n# The back wall: Kd 1 times checker.png (sRGB).\n"
                "newmtl back\nKd 1 1 1\nmap_Kd checker.png\nillum 1\n")
    src = open(os.path.join(CORNELL, "floor_ceiling_back_white.obj")).read().splitlines()
    # Everything but the back wall (the last face, normal 3).
    kept = [l for l in src if not l.startswith("f 2//3")]
    kept = [l.replace("floor_ceiling_back_white", "floor_ceiling_white") for l in kept]
    with open(os.path.join(d, "floor_ceiling_white.obj"), "w") as f:
        f.write("# The white room of tests/data/cornell without its back wall.\n")
        f.write("\n".join(kept[1:]) + "\n")
    with open(os.path.join(d, "back_wall.obj"), "w") as f:
        f.write("# The back wall (z = 559.2, facing -z), textured: the image's top-left\n"
                "# (x = 552.8, y = 548.8, left in the camera's view) is uv (0, 0), OBJ vt (0, 1).\n"
                "mtllib materials.mtl\no back_wall\n"
                "v 0 0 559.2\nv 0 548.8 559.2\nv 552.8 548.8 559.2\nv 552.8 0 559.2\n"
                "vt 1 0\nvt 1 1\nvt 0 1\nvt 0 0\nvn 0 0 -1\n"
                "usemtl back\nf 1/1/1 2/2/1 3/3/1 4/4/1\n")
    cam = json.load(open(os.path.join(CORNELL, "camera.json")))
    cam["width"] = cam["height"] = RES
    with open(os.path.join(d, "camera.json"), "w") as f:
        json.dump(cam, f, indent=2)
        f.write("\n")
    shapes = "\n".join(
        '    <shape type="obj" id="%s">\n'
        '        <string name="filename" value="%s.obj"/>\n'
        '        <boolean name="face_normals" value="true"/>\n'
        '        <ref id="%s"/>\n%s'
        '    </shape>' % (n, n, b, '        <emitter type="area"><rgb name="radiance" '
                                 'value="17, 12, 4"/></emitter>\n' if e else "")
        for n, b, e in SHAPES)
    with open(os.path.join(d, "scene.xml"), "w") as f:
        f.write(SCENE_XML % dict(res=RES, shapes=shapes))


def render(d, spp, variant):
    import drjit as dr
    import mitsuba as mi
    import numpy as np
    mi.set_variant(variant)
    scene = mi.load_file(os.path.join(d, "scene.xml"), res=RES, spp=spp // 2)
    halves = []
    for seed in (1, 2):
        img = mi.render(scene, spp=spp // 2, seed=seed)
        halves.append(np.array(img, dtype=np.float64))
    mean = 0.5 * (halves[0] + halves[1])
    mi.Bitmap(mean.astype(np.float32)).write(os.path.join(d, "reference.exr"))
    # The mean's clamped noise: half the RMS difference of the halves.
    c = [np.clip(h, 0, 1) for h in halves]
    noise = float(np.sqrt(np.mean((c[0] - c[1]) ** 2)) / 2.0)
    info = dict(renderer="Mitsuba %s (drjit %s), variant %s" % (mi.__version__, dr.__version__,
                                                               mi.variant()),
                spp=spp, res=RES, integrator="path, max_depth 64, rr_depth 5, box filter",
                texture="bitmap checker.png, raw false (sRGB), filter_type bilinear, wrap repeat",
                noise_clamped_abs=noise, mean_clamped=float(np.mean(np.clip(mean, 0, 1))),
                made_by="bench/mitsuba/mitsuba_texture.py --spp %d" % spp)
    with open(os.path.join(d, "reference.json"), "w") as f:
        json.dump(info, f, indent=2)
        f.write("\n")
    print(json.dumps(info, indent=2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--spp", type=int, default=16384)
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--data-only", action="store_true")
    args = ap.parse_args()
    half_data(os.path.join(OUT, "half"))
    cornell_data(os.path.join(OUT, "cornell"))
    if not args.data_only:
        render(os.path.join(OUT, "cornell"), args.spp, args.variant)
    return 0


if __name__ == "__main__":
    sys.exit(main())
