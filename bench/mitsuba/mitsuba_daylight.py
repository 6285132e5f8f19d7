#!/usr/bin/env python3
"""Mitsuba 3 reference of a twopass TOML scene lit by a sky, suns and point lights.

Reads a twopass scene file made of `quad` objects (corner, u, v; front face
u x v, one-sided diffuse `kd` materials) with its [camera], and a lights JSON
beside it:

  {"sky_radiance": [r, g, b],          # uniform sky: Mitsuba `constant`
   "sun_direction": [x, y, z],         # towards the sun (unit)
   "sun_irradiance": [r, g, b],        # W m^-2 facing it: Mitsuba `directional`
   "points": [{"position": [x, y, z], "intensity": [r, g, b],  # `point`
               "spot": {"direction": [x, y, z],                   # or `spot`
                        "inner_cone": rad, "outer_cone": rad}}]}

every key optional. A spot's cones (glTF's half-angles) become Mitsuba's
`beam_width` and `cutoff_angle`; the falloffs between them differ (glTF:
t^2 with t linear in the cosine; Mitsuba: linear in the angle), so give
nearly equal cones for a comparison. The quads of each material are written as one OBJ in a
temporary folder and loaded with `face_normals` (flat, one-sided `diffuse`
BSDFs, as twopass's one-sided surfaces). The render uses the `path`
integrator (max_depth 65 = twopass's 64 bounces plus the emitter hit,
rr_depth 5), a box pixel filter and the camera's exact look-at and vertical
field of view, and is written as a float32 RGB EXR.

Usage (from the repository root):
  /work/venv/bin/python bench/mitsuba/mitsuba_daylight.py \
      tests/data/daylight/room.toml tests/data/daylight/room_lights.json \
      --spp 16384 --out tests/data/daylight/room_mitsuba.exr
"""
import argparse
import json
import math
import os
import sys
import tempfile
import time
import tomllib


def quads_by_material(scene):
    out = {}
    for o in scene["objects"]:
        if "quad" not in o:
            raise SystemExit("object %r: only `quad` objects are supported" % o.get("name"))
        q = o["quad"]
        c, u, v = q["corner"], q["u"], q["v"]
        pts = [c, [c[i] + u[i] for i in range(3)],
               [c[i] + u[i] + v[i] for i in range(3)], [c[i] + v[i] for i in range(3)]]
        out.setdefault(o["material"], []).append(pts)
    return out


def rgb(v):
    return [float(v)] * 3 if isinstance(v, (int, float)) else [float(x) for x in v]


def write_obj(path, quads):
    with open(path, "w") as f:
        for q in quads:
            for p in q:
                f.write("v %.9g %.9g %.9g\n" % tuple(p))
        for k in range(len(quads)):
            f.write("f %d %d %d %d\n" % (4 * k + 1, 4 * k + 2, 4 * k + 3, 4 * k + 4))


def build(mi, scene, lights, tmp, spp, seed):
    cam = scene["camera"]
    T = mi.ScalarTransform4f
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 65, "rr_depth": 5, "hide_emitters": False},
        "sensor": {
            "type": "perspective", "fov_axis": "y", "fov": float(cam["vfov_deg"]),
            "near_clip": 1e-3, "far_clip": 1e4,
            "to_world": T().look_at(origin=cam["eye"], target=cam["target"], up=cam["up"]),
            "sampler": {"type": "independent", "sample_count": spp, "seed": seed},
            "film": {"type": "hdrfilm", "width": cam["width"], "height": cam["height"],
                     "pixel_format": "rgb", "component_format": "float32",
                     "rfilter": {"type": "box"}},
        },
    }
    mats = scene.get("materials", {})
    for name, quads in quads_by_material(scene).items():
        m = mats[name]
        for key in m:
            if key not in ("kd",):
                raise SystemExit("material %r: only `kd` is supported (got %r)" % (name, key))
        path = os.path.join(tmp, "%s.obj" % name)
        write_obj(path, quads)
        d["shape_" + name] = {
            "type": "obj", "filename": path, "face_normals": True,
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": rgb(m.get("kd", 0.0))}},
        }
    if "sky_radiance" in lights:
        d["sky"] = {"type": "constant",
                    "radiance": {"type": "rgb", "value": rgb(lights["sky_radiance"])}}
    if "sun_direction" in lights:
        s = lights["sun_direction"]
        d["sun"] = {"type": "directional", "direction": [-s[0], -s[1], -s[2]],
                    "irradiance": {"type": "rgb", "value": rgb(lights["sun_irradiance"])}}
    for k, p in enumerate(lights.get("points", [])):
        intensity = {"type": "rgb", "value": rgb(p["intensity"])}
        if "spot" in p:
            s = p["spot"]
            pos = p["position"]
            target = [pos[i] + s["direction"][i] for i in range(3)]
            up = [1, 0, 0] if abs(s["direction"][0]) < 0.9 else [0, 1, 0]
            d["light%d" % k] = {"type": "spot", "intensity": intensity,
                                "cutoff_angle": math.degrees(s["outer_cone"]),
                                "beam_width": math.degrees(s["inner_cone"]),
                                "to_world": T().look_at(origin=pos, target=target, up=up)}
        else:
            d["light%d" % k] = {"type": "point", "position": p["position"],
                                "intensity": intensity}
    return mi.load_dict(d)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene", help="twopass TOML scene of quads")
    ap.add_argument("lights", help="lights JSON (see the docstring)")
    ap.add_argument("--spp", type=int, default=16384)
    ap.add_argument("--seed", type=int, default=1234567)
    ap.add_argument("--out", required=True, help="EXR to write")
    ap.add_argument("--variant", default="llvm_ad_rgb")
    args = ap.parse_args(argv)

    import mitsuba as mi
    import drjit as dr
    mi.set_variant(args.variant)
    with open(args.scene, "rb") as f:
        scene = tomllib.load(f)
    with open(args.lights) as f:
        lights = json.load(f)
    with tempfile.TemporaryDirectory() as tmp:
        sc = build(mi, scene, lights, tmp, args.spp, args.seed)
        t0 = time.perf_counter()
        img = mi.render(sc, spp=args.spp, seed=args.seed)
        dr.eval(img)
        dr.sync_thread()
        secs = time.perf_counter() - t0
    mi.Bitmap(img).write(args.out)
    print("Mitsuba %s, %s: %s + %s, %d spp, %.1f s -> %s"
          % (mi.__version__, mi.variant(), args.scene, args.lights, args.spp, secs, args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
