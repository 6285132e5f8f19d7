#!/usr/bin/env python3
"""Mitsuba 3 reference of a glossy plane's reflection WITHOUT glossy-to-
diffuse transfer (issue 12): what the two-pass method's postprocess should
show on a glossy quad, given a radiosity solution that lacks the light the
glossy surface reflects onto the others.

The scene is a twopass TOML scene that `mitsuba_specular.py` reads; its
glossy quads (a TOML material with ks > 0 and spread > 0) must be planar
quads. The radiance field is Mitsuba's own solution of the same scene with
every ks set to 0 (`mitsuba_specular.build(..., no_specular=True)`: the
glossy quads become kd Lambert only, as in the two-pass preprocess, which
makes no glossy-to-diffuse transfer). For each pixel, camera rays (the
file's camera, box filter: uniform over the pixel) that first meet a
glossy quad from its front take one direction from the lobe of
docs/architecture.md ("The lobe": cos^N(alpha) about the mirror direction,
truncated to alpha <= spread / 2, N = ln(1/16) / ln cos(spread / 2),
normalised over the cone, the cosine to the normal held constant over it),
sampled by the inverse CDF in cos alpha, and add ks times the radiance
Mitsuba's `path` integrator (max_depth 65, rr_depth 5) returns along it in
the ks-0 scene; a direction below the quad brings nothing. Other pixels
and other rays add 0. The image is that glossy part alone:

    G(pixel) = E[ ks L_0(x, w) ],  w ~ lobe about the mirror direction at x,

the pixel's mean over its area (rays that miss the quad count 0), L_0 the
ks-0 scene's radiance. The two-pass image less its own ks-0 image is the
same quantity with its radiosity for L_0.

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
    """(corner, u, v, unit normal u x v, ks, spread) of each glossy quad."""
    scene = tomllib.load(open(path, "rb"))
    mats = scene.get("materials", {})
    out = []
    for o in scene["objects"]:
        if "material" not in o:
            continue
        m = mats[o["material"]]
        ks = mitsuba_specular.rgb(m.get("ks", 0.0))
        spread = float(m.get("spread", 0.0))
        if max(ks) == 0.0 or spread == 0.0:
            continue
        if "quad" not in o or len(set(ks)) != 1:
            raise SystemExit("glossy object %r: a quad with a grey ks only" % o)
        q = o["quad"]
        c, u, v = q["corner"], q["u"], q["v"]
        n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        ln = math.sqrt(sum(x * x for x in n))
        out.append((c, u, v, [x / ln for x in n], ks[0], spread))
    if not out:
        raise SystemExit("%s: no glossy quad" % path)
    return out


def render_half(mi, dr, scene, quads, res, spp, seed, check):
    """One estimate of G (and of the camera rays' radiance if `check`):
    flat float arrays res*res*3, rows top to bottom."""
    sensor = scene.sensors()[0]
    integrator = scene.integrator()
    batch = 64
    acc_g = dr.zeros(mi.Float, res * res * 3)
    acc_c = dr.zeros(mi.Float, res * res * 3)
    done = 0
    while done < spp:
        k = min(batch, spp - done)
        n = res * res * k
        sampler = mi.load_dict({"type": "independent"})
        sampler.seed(seed * 1_000_003 + done, n)
        idx = dr.arange(mi.UInt32, n)
        pix = idx // k
        px = mi.Float(pix % res)
        py = mi.Float(pix // res)
        pos = (mi.Point2f(px, py) + sampler.next_2d()) / res
        ray, _ = sensor.sample_ray(0.0, 0.5, pos, mi.Point2f(0.5))
        si = scene.ray_intersect(ray)
        g = mi.Color3f(0.0)
        for c, u, v, nrm, ks, spread in quads:
            c3, u3, v3, n3 = (mi.Vector3f(*x) for x in (c, u, v, nrm))
            rel = si.p - c3
            a = dr.dot(rel, u3) / dr.squared_norm(u3)
            b = dr.dot(rel, v3) / dr.squared_norm(v3)
            d = ray.d
            on = (si.is_valid() & (dr.abs(dr.dot(rel, n3)) < 1e-3 * dr.norm(u3))
                  & (a >= 0.0) & (a <= 1.0) & (b >= 0.0) & (b <= 1.0) & (dr.dot(d, n3) < 0.0) & (dr.dot(si.n, n3) > 0.999))
            r = d - n3 * (2.0 * dr.dot(d, n3))
            h = 0.5 * spread
            cos_h = math.cos(h)
            expo = math.log(1.0 / 16.0) / math.log(cos_h)
            mass = 1.0 - cos_h ** (expo + 1.0)
            u2 = sampler.next_2d()
            cz = dr.clip(dr.power(1.0 - u2.x * mass, 1.0 / (expo + 1.0)), cos_h, 1.0)
            s = dr.sqrt(dr.maximum(1.0 - cz * cz, 0.0))
            phi = 2.0 * dr.pi * u2.y
            wo = mi.Frame3f(r).to_world(mi.Vector3f(s * dr.cos(phi), s * dr.sin(phi), cz))
            ok = on & (dr.dot(wo, n3) > 0.0)
            p = c3 + u3 * a + v3 * b + n3 * (1e-4 * dr.norm(u3))
            ray2 = mi.RayDifferential3f(mi.Ray3f(p, wo))
            L, _, _ = integrator.sample(scene, sampler, ray2, None, ok)
            g += dr.select(ok, ks * L, 0.0)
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
    with tempfile.TemporaryDirectory() as tmp:
        sc = mitsuba_specular.build(mi, args.scene, args.res, tmp, no_specular=True)
        t0 = time.perf_counter()
        halves, checks = [], []
        for seed in (1, 2):
            g, c = render_half(mi, dr, sc, quads, args.res, args.spp // 2, seed, bool(args.check))
            halves.append(np.array(g, dtype=np.float64).reshape(args.res, args.res, 3))
            checks.append(np.array(c, dtype=np.float64).reshape(args.res, args.res, 3))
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
                scene=args.scene, spp=args.spp, res=args.res, seconds=round(secs, 1),
                what="ks times the ks-0 scene's radiance along one lobe direction per camera "
                     "ray meeting a glossy quad; path, max_depth 65, rr_depth 5; box filter; "
                     "mean of two seeds",
                glossy_pixels=int(lit.sum()),
                noise_abs=noise,
                noise_rel=noise / float(mean[lit].mean()),
                mean_glossy=float(mean[lit].mean()),
                made_by="bench/mitsuba/mitsuba_first_glossy.py %s --res %d --spp %d --out %s%s"
                % (args.scene, args.res, args.spp, args.out,
                   " --check " + args.check if args.check else ""))
    with open(os.path.splitext(args.out)[0] + ".json", "w") as f:
        json.dump(info, f, indent=2)
        f.write("\n")
    print(json.dumps(info, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
