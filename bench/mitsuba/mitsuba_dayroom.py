#!/usr/bin/env python3
"""Mitsuba 3 reference for the side-lit room's daylight factor (issue 20).

The quads of tests/data/lighting/dayroom.toml (one-sided `diffuse` kd,
`face_normals`, as mitsuba_daylight.py writes them) under a CIE overcast
sky, L = L_z (1 + 2 sin(elevation)) / 3 above the horizon and black below
(no ground), as an `envmap` of ROWS x 64 texels (+y up, Mitsuba's latlong:
v = acos(y) / pi; rows are constant in azimuth, each the sky at its row's
centre). The irradiance at each sensor is an `irradiancemeter` on a disk of
radius 1 mm facing +y at the sensor (black, so it reflects nothing), by the
`path` integrator (max_depth 65, rr_depth 5), in BATCHES renders of SPP
samples with independent seeds, so the standard error comes from the
batches. DF = 100 E / E_h, E_h = 7 pi L_z / 9 (the sky's own unobstructed
horizontal irradiance, also measured here on an open disk: `open` line).

Usage (from the repository root; the sensors are the --workplane 0.8 grid
of bench/radiance/room.py unless --only picks some by index):

  /work/venv/bin/python bench/mitsuba/mitsuba_dayroom.py \
      --spp 1048576 --batches 4 --out /tmp/mitsuba_dayroom.csv
"""
import argparse
import math
import os
import sys
import tempfile
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "bench/radiance"))
from mitsuba_daylight import quads_by_material, rgb, write_obj  # noqa: E402

SCENE = os.path.join(ROOT, "tests/data/lighting/dayroom.toml")


def grid():
    """The EN 12464-1 grid at 0.8 m of the 6 x 4 m floor (as room.py's grid)."""
    border = 0.5
    ax, az = 6.0 - 2 * border, 4.0 - 2 * border
    d = max(ax, az)
    p = 0.2 * 5 ** math.log10(d)
    nx, nz = math.ceil(ax / p), math.ceil(az / p)
    return [(border + (i + 0.5) * ax / nx, 0.8, border + (j + 0.5) * az / nz)
            for j in range(nz) for i in range(nx)]


def sky_image(np, rows, cols, lz, radiance_horizon=False):
    v = (np.arange(rows) + 0.5) / rows
    y = np.cos(np.pi * v)  # sin(elevation)
    lum = np.where(y > 0.0, lz * (1.0 + 2.0 * y) / 3.0, 0.0)
    if radiance_horizon:
        # Radiance's skybright.cal: wmean((Dz+1.01)^10, sky, (Dz+1.01)^-10,
        # ground), ground 0 with `gensky -g 0`
        w = 1.0 / (1.0 + np.abs(y + 1.01) ** -20.0)
        lum = lum * w
    lum = lum.astype(np.float32)
    img = np.repeat(lum[:, None], cols, axis=1)
    return np.repeat(img[:, :, None], 3, axis=2)


def build(mi, np, scene, tmp, points, rows, lz, radiance_horizon=False):
    T = mi.ScalarTransform4f
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": 65, "rr_depth": 5, "hide_emitters": False},
        "sky": {"type": "envmap", "bitmap": mi.Bitmap(sky_image(np, rows, 64, lz, radiance_horizon))},
    }
    mats = scene.get("materials", {})
    for name, quads in quads_by_material(scene).items():
        m = mats[name]
        path = os.path.join(tmp, "%s.obj" % name)
        write_obj(path, quads)
        d["shape_" + name] = {
            "type": "obj", "filename": path, "face_normals": True,
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": rgb(m.get("kd", 0.0))}},
        }
    for k, p in enumerate(points):
        d["meter%d" % k] = {
            "type": "disk",
            "to_world": T().translate(list(p)) @ T().rotate([1, 0, 0], -90) @ T().scale(1e-3),
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0, 0, 0]}},
            "sensor%d" % k: {
                "type": "irradiancemeter",
                # distinct per meter: the parser shares identical dicts
                "sampler": {"type": "independent", "seed": k},
                "film": {"type": "hdrfilm", "width": 1, "height": 1, "pixel_format": "rgb",
                         "rfilter": {"type": "box"}},
            },
        }
    return mi.load_dict(d)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--spp", type=int, default=1 << 20)
    ap.add_argument("--batches", type=int, default=4)
    ap.add_argument("--rows", type=int, default=4096)
    ap.add_argument("--only", type=int, nargs="*", help="sensor indices (default: all)")
    ap.add_argument("--open", action="store_true", help="also the open sky (no room)")
    ap.add_argument("--radiance-horizon", action="store_true",
                    help="the sky of Radiance's skybright.cal instead: blended into the black ground near the horizon")
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--out", required=True, help="CSV to write")
    args = ap.parse_args(argv)

    import drjit as dr
    import mitsuba as mi
    import numpy as np
    mi.set_variant(args.variant)
    lz = 1.0
    eh = 7.0 * math.pi * lz / 9.0
    with open(SCENE, "rb") as f:
        scene = tomllib.load(f)
    pts = grid()
    idx = args.only if args.only else list(range(len(pts)))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        if args.open:
            sc = build(mi, np, {"objects": [], "materials": {}}, tmp, [(0, 0, 0)], args.rows, lz,
                       args.radiance_horizon)
            vals = []
            for b in range(args.batches):
                img = mi.render(sc, sensor=0, spp=args.spp, seed=1000 + b)
                vals.append(float(np.array(img)[0, 0, 1]) / eh)
            m = sum(vals) / len(vals)
            print("open sky: E / (7 pi Lz / 9) = %.5f" % m, file=sys.stderr)
        sc = build(mi, np, scene, tmp, [pts[i] for i in idx], args.rows, lz, args.radiance_horizon)
        t0 = time.perf_counter()
        for j, i in enumerate(idx):
            vals = []
            for b in range(args.batches):
                img = mi.render(sc, sensor=j, spp=args.spp, seed=7919 * (i + 1) + b)
                dr.sync_thread()
                vals.append(100.0 * float(np.array(img)[0, 0, 1]) / eh)
            m = sum(vals) / len(vals)
            se = (math.sqrt(sum((v - m) ** 2 for v in vals) / (len(vals) - 1) / len(vals))
                  if len(vals) > 1 else float("nan"))
            rows.append((pts[i], m, se))
            print("%d %s DF %.5f %% +- %.5f (%.0f s)" % (i, pts[i], m, se, time.perf_counter() - t0),
                  file=sys.stderr)
    with open(args.out, "w") as f:
        f.write("# bench/mitsuba/mitsuba_dayroom.py: Mitsuba %s %s, %d x %d spp, envmap %d rows%s\n"
                % (mi.__version__, args.variant, args.batches, args.spp, args.rows,
                   ", Radiance's horizon blend" if args.radiance_horizon else ""))
        f.write("x,y,z,daylight_factor_percent,stderr\n")
        for p, m, se in rows:
            f.write("%.6f,%.6f,%.6f,%.5f,%.5f\n" % (p[0], p[1], p[2], m, se))
    return 0


if __name__ == "__main__":
    sys.exit(main())
