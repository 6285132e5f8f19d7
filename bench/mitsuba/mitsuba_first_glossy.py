#!/usr/bin/env python3
"""Mitsuba 3 reference of a glossy plane's reflection (or a glossy sheet's
transmission) WITHOUT the transfer the two-pass preprocess lacks (issue 12):
what the two-pass method's postprocess should show on a glossy quad, given
a radiosity solution in which glossy surfaces are kd Lambert only and
glossy sheets are opaque (no light reflected by the glossy surface onto the
others, none through the sheet).

The scene is a twopass TOML scene that `mitsuba_specular.py` reads; its
glossy quads must be planar quads: a material with ks > 0 and spread > 0
(a reflection lobe, seen from the front), or a thin sheet with tf > 0 and
tspread > 0 (a transmission lobe about the straight-through direction,
seen from either face; its spread may come from a `pattern:rings`
translucency map, as `mitsuba_specular.rings_spread`). The radiance field is Mitsuba's own solution of
the same scene with every ks, and every non-dielectric tf, set to 0
(`mitsuba_specular.build(..., no_specular=True)`). For each pixel, camera
rays (the file's camera, box filter: uniform over the pixel) that first
meet a glossy quad take one direction from the lobe of
docs/architecture.md ("The lobe": cos^N(alpha) about the mirror or the
straight-through direction, truncated to alpha <= spread / 2,
N = ln(1/16) / ln cos(spread / 2), normalised over the cone, the cosine to
the normal held constant over it), sampled by the inverse CDF in cos alpha,
and add k (ks or tf) times the radiance Mitsuba's `path` integrator
(max_depth 65, rr_depth 5) returns along it in the ks-0, tf-0 scene; a
direction on the wrong side of the quad (below it for reflection, on the
near side for transmission) brings nothing. Other pixels and other rays
add 0. The image is that glossy part alone:

    G(pixel) = E[ k L_0(x, w) ],  w ~ lobe about the axis at x,

the pixel's mean over its area (rays that miss the quad count 0), L_0 the
ks-0, tf-0 scene's radiance. The two-pass image less its own ks-0 (tf-0)
image is the same quantity with its radiosity for L_0.

`--check OUT.exr` also writes the camera rays' own radiance in the ks-0
scene (the same estimator as `mi.render` of that scene: compare it with a
`mitsuba_specular.py --no-specular` render to check the camera rays and
pixel order).

The result is the mean of two seeds of --spp / 2 samples per pixel; the
JSON beside the EXR holds its noise (half the RMS difference of the halves
over the pixels where G > 0, absolute and relative to their mean).

Usage (from the repository root):
  /work/venv/bin/python bench/mitsuba/mitsuba_first_glossy.py \
      examples/glossy-cornell/scene.toml --res 64 --spp 4096 \
      --out tests/data/glossy_cornell/glossy_no_transfer.exr
"""
import argparse
import json
import math
import os
import sys
import tempfile
import time
import tomllib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mitsuba_specular  # noqa: E402


def glossy_quads(path):
    """(corner, u, v, unit normal u x v, k, spread, transmit, map) of each
    glossy quad: a reflection lobe (k = ks, spread; seen from the front
    only), or a thin sheet's transmission lobe (k = tf, tspread, or map =
    (black, white, tile) of a `pattern:rings` translucency map; seen from
    either face, about the straight-through direction)."""
    scene = tomllib.load(open(path, "rb"))
    mats = scene.get("materials", {})
    out = []
    for o in scene["objects"]:
        if "material" not in o:
            continue
        m = mats[o["material"]]
        lobes = []
        ks = mitsuba_specular.rgb(m.get("ks", 0.0))
        if max(ks) > 0.0 and float(m.get("spread", 0.0)) > 0.0:
            lobes.append((ks, float(m["spread"]), False, None))
        tf = mitsuba_specular.rgb(m.get("tf", 0.0))
        if max(tf) > 0.0 and not m.get("dielectric", False):
            tm = m.get("tspread_map")
            if tm is not None:
                if tm.get("map") != "pattern:rings":
                    raise SystemExit("material %r: only pattern:rings maps" % o["material"])
                tm = (float(tm["black"]), float(tm["white"]), float(tm.get("tile", 1.0)))
            if not m.get("thin", False) or (float(m.get("tspread", 0.0)) == 0.0 and tm is None):
                raise SystemExit("material %r: thin sheets with tspread > 0 or a map only"
                                 % o["material"])
            lobes.append((tf, float(m.get("tspread", 0.0)), True, tm))
        for k, spread, transmit, tm in lobes:
            if "quad" not in o or len(set(k)) != 1:
                raise SystemExit("glossy object %r: a quad with a grey ks or tf only" % o)
            q = o["quad"]
            c, u, v = q["corner"], q["u"], q["v"]
            n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                 u[0] * v[1] - u[1] * v[0]]
            ln = math.sqrt(sum(x * x for x in n))
            out.append((c, u, v, [x / ln for x in n], k[0], spread, transmit, tm))
    if not out:
        raise SystemExit("%s: no glossy quad" % path)
    return out


def render_half(mi, dr, scene, quads, res, height, spp, seed, check):
    """One estimate of G (and of the camera rays' radiance if `check`):
    flat float arrays res*height*3, rows top to bottom."""
    sensor = scene.sensors()[0]
    integrator = scene.integrator()
    batch = 64
    acc_g = dr.zeros(mi.Float, res * height * 3)
    acc_c = dr.zeros(mi.Float, res * height * 3)
    done = 0
    while done < spp:
        k = min(batch, spp - done)
        n = res * height * k
        sampler = mi.load_dict({"type": "independent"})
        sampler.seed(seed * 1_000_003 + done, n)
        idx = dr.arange(mi.UInt32, n)
        pix = idx // k
        px = mi.Float(pix % res)
        py = mi.Float(pix // res)
        pos = (mi.Point2f(px, py) + sampler.next_2d()) / mi.Vector2f(res, height)
        ray, _ = sensor.sample_ray(0.0, 0.5, pos, mi.Point2f(0.5))
        si = scene.ray_intersect(ray)
        g = mi.Color3f(0.0)
        for c, u, v, nrm, k_lobe, spread, transmit, tm in quads:
            c3, u3, v3, n3 = (mi.Vector3f(*x) for x in (c, u, v, nrm))
            rel = si.p - c3
            a = dr.dot(rel, u3) / dr.squared_norm(u3)
            b = dr.dot(rel, v3) / dr.squared_norm(v3)
            d = ray.d
            # The face the ray meets: the front, or (a two-sided sheet) either.
            nf = dr.select(dr.dot(d, n3) < 0.0, n3, -n3) if transmit else n3
            on = (si.is_valid() & (dr.abs(dr.dot(rel, n3)) < 1e-3 * dr.norm(u3))
                  & (a >= 0.0) & (a <= 1.0) & (b >= 0.0) & (b <= 1.0)
                  & (dr.dot(d, nf) < 0.0) & (dr.abs(dr.dot(si.n, n3)) > 0.999))
            axis = d if transmit else d - n3 * (2.0 * dr.dot(d, n3))
            side = -1.0 if transmit else 1.0
            if tm is None:
                cos_h = mi.Float(math.cos(0.5 * spread))
            else:
                # The map's spread at the hit (mitsuba_specular.rings_spread).
                t, bt = mitsuba_specular.tangent_frame(nrm)
                black, white, tile = tm
                sp = mitsuba_specular.rings_spread(dr, dr.dot(rel, mi.Vector3f(*t)) / tile,
                                                   dr.dot(rel, mi.Vector3f(*bt)) / tile,
                                                   black, white)
                cos_h = dr.cos(0.5 * dr.maximum(sp, mitsuba_specular.MIN_MAP_SPREAD))
            expo = math.log(1.0 / 16.0) / dr.log(cos_h)
            mass = 1.0 - dr.power(cos_h, expo + 1.0)
            u2 = sampler.next_2d()
            cz = dr.clip(dr.power(1.0 - u2.x * mass, 1.0 / (expo + 1.0)), cos_h, 1.0)
            s = dr.sqrt(dr.maximum(1.0 - cz * cz, 0.0))
            phi = 2.0 * dr.pi * u2.y
            wo = mi.Frame3f(axis).to_world(mi.Vector3f(s * dr.cos(phi), s * dr.sin(phi), cz))
            ok = on & (dr.dot(wo, nf) * side > 0.0)
            p = c3 + u3 * a + v3 * b + nf * (side * 1e-4 * dr.norm(u3))
            ray2 = mi.RayDifferential3f(mi.Ray3f(p, wo))
            L, _, _ = integrator.sample(scene, sampler, ray2, None, ok)
            g += dr.select(ok, k_lobe * L, 0.0)
        for ch in range(3):
            dr.scatter_reduce(dr.ReduceOp.Add, acc_g, g[ch], pix * 3 + ch)
        if check:
            L0, _, _ = integrator.sample(scene, sampler, mi.RayDifferential3f(ray), None, True)
            for ch in range(3):
                dr.scatter_reduce(dr.ReduceOp.Add, acc_c, L0[ch], pix * 3 + ch)
        dr.eval(acc_g, acc_c)
        done += k
    return acc_g / spp, acc_c / spp


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("--res", type=int, default=64)
    ap.add_argument("--height", type=int, help="image height (default: --res)")
    ap.add_argument("--spp", type=int, default=4096)
    ap.add_argument("--out", required=True)
    ap.add_argument("--check", help="also write the ks-0 scene's camera-ray radiance here")
    ap.add_argument("--variant", default="llvm_ad_rgb")
    args = ap.parse_args(argv)
    import drjit as dr
    import mitsuba as mi
    import numpy as np
    mi.set_variant(args.variant)
    quads = glossy_quads(args.scene)
    height = args.height or args.res
    with tempfile.TemporaryDirectory() as tmp:
        sc = mitsuba_specular.build(mi, args.scene, args.res, tmp, no_specular=True,
                                    height=height)
        t0 = time.perf_counter()
        halves, checks = [], []
        for seed in (1, 2):
            g, c = render_half(mi, dr, sc, quads, args.res, height, args.spp // 2, seed,
                               bool(args.check))
            halves.append(np.array(g, dtype=np.float64).reshape(height, args.res, 3))
            checks.append(np.array(c, dtype=np.float64).reshape(height, args.res, 3))
        secs = time.perf_counter() - t0
    mean = 0.5 * (halves[0] + halves[1])
    mi.Bitmap(mean.astype(np.float32)).write(args.out)
    if args.check:
        mi.Bitmap((0.5 * (checks[0] + checks[1])).astype(np.float32)).write(args.check)
    lit = mean.sum(axis=2) > 0.0
    diff = (halves[0] - halves[1])[lit]
    noise = float(np.sqrt(np.mean(diff ** 2)) / 2.0)
    info = dict(renderer="Mitsuba %s (drjit %s), variant %s" % (mi.__version__, dr.__version__,
                                                               mi.variant()),
                scene=args.scene, spp=args.spp, res=args.res, height=height, seconds=round(secs, 1),
                what="ks (tf) times the ks-0, tf-0 scene's radiance along one lobe direction "
                     "per camera ray meeting a glossy quad; path, max_depth 65, rr_depth 5; "
                     "box filter; mean of two seeds",
                glossy_pixels=int(lit.sum()),
                noise_abs=noise,
                noise_rel=noise / float(mean[lit].mean()),
                mean_glossy=float(mean[lit].mean()),
                made_by="bench/mitsuba/mitsuba_first_glossy.py %s --res %d%s --spp %d --out %s%s"
                % (args.scene, args.res, " --height %d" % height if args.height else "",
                   args.spp, args.out,
                   " --check " + args.check if args.check else ""))
    with open(os.path.splitext(args.out)[0] + ".json", "w") as f:
        json.dump(info, f, indent=2)
        f.write("\n")
    print(json.dumps(info, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
