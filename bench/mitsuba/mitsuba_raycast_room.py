#!/usr/bin/env python3
"""Mitsuba 3 reference for the 118 000-triangle room of tests/raycast.rs
(`a_hundred_thousand_triangles_render_at_the_defaults`, issue 22's mend).

The room: an inward box 4 x 3 x 5 (x, y, z; one-sided `diffuse`,
reflectance 0.7, grey) and a 1 x 1 lamp at y = 2.999 facing down (x 1.5..2.5,
z 2..3; an `area` emitter of radiance 10 on a black one-sided `diffuse`).
Geometry as the test builds it before tessellation (the test's 92 x 92
cells of two triangles a face are the same planes). Each of the six walls
is its own shape carrying an `irradiancemeter`, which measures the mean
irradiance H over the shape's front side; its mean radiosity is 0.7 H.
The `path` integrator (max_depth 200, rr_depth 8: 0.7^200 of the energy is
left), in BATCHES renders of SPP samples with independent seeds; the
standard error of each wall's mean comes from the batches.

Writes tests/data/raycast_room/mitsuba_walls.json (the walls in the test's
order: floor, ceiling, x0, x1, z0, z1; area, mean radiosity, standard
error).

Usage (from the repository root):

  /work/venv/bin/python bench/mitsuba/mitsuba_raycast_room.py \
      --spp 786432 --batches 4
"""
import argparse
import json
import os
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
OUT = os.path.join(ROOT, "tests/data/raycast_room/mitsuba_walls.json")
SIZE = (4.0, 3.0, 5.0)
RHO = 0.7
LAMP_RADIANCE = 10.0


def corner(x, y, z):
    return (SIZE[0] * x, SIZE[1] * y, SIZE[2] * z)


# Counter-clockwise seen from inside, as tests/raycast.rs's inward_box.
WALLS = [
    ("floor", [corner(0, 0, 0), corner(0, 0, 1), corner(1, 0, 1), corner(1, 0, 0)]),
    ("ceiling", [corner(0, 1, 0), corner(1, 1, 0), corner(1, 1, 1), corner(0, 1, 1)]),
    ("x0", [corner(0, 0, 0), corner(0, 1, 0), corner(0, 1, 1), corner(0, 0, 1)]),
    ("x1", [corner(1, 0, 0), corner(1, 0, 1), corner(1, 1, 1), corner(1, 1, 0)]),
    ("z0", [corner(0, 0, 0), corner(1, 0, 0), corner(1, 1, 0), corner(0, 1, 0)]),
    ("z1", [corner(0, 0, 1), corner(0, 1, 1), corner(1, 1, 1), corner(1, 0, 1)]),
]
LAMP = [(1.5, 2.999, 2.0), (2.5, 2.999, 2.0), (2.5, 2.999, 3.0), (1.5, 2.999, 3.0)]


def write_quad(path, quad):
    with open(path, "w") as f:
        for v in quad:
            f.write("v %r %r %r\n" % v)
        f.write("f 1 2 3 4\n")


def area(quad):
    import numpy as np

    a, b, c = (np.array(quad[k]) for k in range(3))
    return float(np.linalg.norm(np.cross(b - a, c - a)))


def build(mi, tmp, spp, seed):
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 200, "rr_depth": 8},
    }
    for k, (name, quad) in enumerate(WALLS):
        path = os.path.join(tmp, name + ".obj")
        write_quad(path, quad)
        d[name] = {
            "type": "obj",
            "filename": path,
            "face_normals": True,
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [RHO] * 3}},
            "sensor": {
                "type": "irradiancemeter",
                "film": {"type": "hdrfilm", "width": 1, "height": 1, "rfilter": {"type": "box"},
                         "pixel_format": "rgb"},
                # Distinct seeds also keep Mitsuba from merging the
                # six identical sensor definitions into one.
                "sampler": {"type": "independent", "sample_count": spp, "seed": 16 * seed + k},
            },
        }
    path = os.path.join(tmp, "lamp.obj")
    write_quad(path, LAMP)
    d["lamp"] = {
        "type": "obj",
        "filename": path,
        "face_normals": True,
        "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.0] * 3}},
        "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [LAMP_RADIANCE] * 3}},
    }
    return mi.load_dict(d)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--spp", type=int, default=786432)
    ap.add_argument("--batches", type=int, default=4)
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--out", default=OUT)
    args = ap.parse_args()
    import mitsuba as mi
    import numpy as np

    mi.set_variant(args.variant)
    t0 = time.time()
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for b in range(args.batches):
            scene = build(mi, tmp, args.spp, seed=1000 + b)
            # The scene's sensor list is not in the dictionary's order:
            # find each wall's sensor through its shape.
            sensors = {s.id(): s.sensor() for s in scene.shapes() if s.is_sensor()}
            row = []
            for k, (name, _) in enumerate(WALLS):
                img = mi.render(scene, sensor=sensors[name], seed=16 * (1000 + b) + k, spp=args.spp)
                row.append(float(np.array(img).reshape(-1)[:3].mean()))
            runs.append(row)
            print("batch %d: %s" % (b, " ".join("%.5f" % v for v in row)), flush=True)
    h = np.array(runs)
    mean = h.mean(axis=0)
    se = h.std(axis=0, ddof=1) / np.sqrt(len(runs))
    walls = []
    for k, (name, quad) in enumerate(WALLS):
        b, s = RHO * mean[k], RHO * se[k]
        walls.append({"name": name, "area": area(quad), "irradiance": float(mean[k]),
                      "radiosity": float(b), "standard_error": float(s)})
        print("%-8s H %.5f  B = 0.7 H %.5f +- %.5f (%.2e relative)" % (name, mean[k], b, s, s / b))
    out = {
        "about": "Mean radiosity of each wall of tests/raycast.rs's 118k-triangle room "
                 "by Mitsuba 3 (irradiancemeter per wall, path tracer); "
                 "bench/mitsuba/mitsuba_raycast_room.py",
        "mitsuba": mi.__version__, "variant": args.variant,
        "spp": args.spp, "batches": args.batches, "seconds": round(time.time() - t0, 1),
        "walls": walls,
    }
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as f:
        json.dump(out, f, indent=2)
        f.write("\n")
    print("wrote", args.out, "in %.0f s" % (time.time() - t0))


if __name__ == "__main__":
    main()
