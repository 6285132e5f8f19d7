#!/usr/bin/env python3
"""Where Sibenik's error lives: a low-albedo Sibenik, so that the image is
almost all light straight from the emitting quad (issue 19).

At reflectance 0.7 (the shared scene) about half of every pixel is light
that has bounced; at 0.05 the interreflected part is a few per cent, so the
difference between twopass and a path tracer on this scene is the error of
twopass's direct light (the quad's 64 shadow rays a vertex, interpolated),
not of its gather. The script

  1. writes the scene at --albedo into --out (the shared OBJs, the
     materials' Kd and the Mitsuba reflectance changed, nothing else),
  2. renders a Mitsuba 3 reference there at --spp with seeds 0 and 1
     (`ref.exr` is their mean; its noise is half their clamped RMS
     difference), unless `ref.exr` is there already,
  3. compares each twopass EXR given after --compare with the reference:
     clamped relative RMSE, the reference's noise removed in quadrature,
     with the clamp at 1 x albedo / 0.7 (the shared metric's clamp at 1,
     scaled with the image), and the mean ratio of the non-emitter pixels.

Usage:
  /work/venv/bin/python sibenik_direct.py --out /tmp/sib05 [--albedo 0.05] [--spp 512]
  twopass render /tmp/sib05/scene.toml -o /tmp/sib05/tp.exr [flags]
  /work/venv/bin/python sibenik_direct.py --out /tmp/sib05 --compare /tmp/sib05/tp.exr
"""
import argparse
import json
import os
import shutil
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
EXAMPLE = os.path.join(ROOT, "examples", "sibenik")
SHARED = os.path.normpath(os.path.join(ROOT, "..", "shared", "scenes", "sibenik"))


def write_scene(out, albedo):
    os.makedirs(out, exist_ok=True)
    for f in ("sibenik.obj", "light.obj", "scene.toml"):
        shutil.copy(os.path.join(EXAMPLE, f), out)
    a = f"{albedo:g}"
    mtl = open(os.path.join(EXAMPLE, "materials.mtl")).read()
    open(os.path.join(out, "materials.mtl"), "w").write(
        mtl.replace("Kd 0.7 0.7 0.7", f"Kd {a} {a} {a}"))
    xml = open(os.path.join(SHARED, "scene.xml")).read()
    open(os.path.join(out, "scene.xml"), "w").write(
        xml.replace('value="0.7, 0.7, 0.7"', f'value="{a}, {a}, {a}"'))


def read(path):
    import mitsuba as mi
    return np.array(mi.Bitmap(path), dtype=np.float64)[..., :3]


def reference(out, spp, clamp):
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    images = []
    for seed in (0, 1):
        scene = mi.load_file(os.path.join(out, "scene.xml"), spp=spp, seed=seed)
        t = time.time()
        images.append(np.array(mi.render(scene), dtype=np.float64)[..., :3])
        print(f"seed {seed}: {spp} spp in {time.time() - t:.1f} s", flush=True)
    mean = (images[0] + images[1]) / 2
    mi.Bitmap(mean.astype(np.float32)).write(os.path.join(out, "ref.exr"))
    c = [np.minimum(i, clamp) for i in images]
    noise = float(np.sqrt(np.mean((c[0] - c[1]) ** 2)) / 2)
    json.dump({"spp_per_seed": spp, "noise_clamped_abs": noise, "clamp": clamp},
              open(os.path.join(out, "ref.json"), "w"), indent=1)
    return noise


def compare(path, ref, noise, clamp):
    test = read(path)
    mse = np.mean((np.minimum(test, clamp) - np.minimum(ref, clamp)) ** 2)
    mean = np.mean(np.minimum(ref, clamp))
    lit = ref.mean(-1) < 5.0  # the quad's own pixels out (radiance 20)
    return {
        "image": path,
        "clamped_rel_rmse_pct": 100 * np.sqrt(mse) / mean,
        "noise_removed_pct": 100 * np.sqrt(max(0.0, mse - noise ** 2)) / mean,
        "mean_ratio": float(test[lit].mean() / ref[lit].mean()),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--albedo", type=float, default=0.05)
    ap.add_argument("--spp", type=int, default=512)
    ap.add_argument("--compare", nargs="*", default=[])
    args = ap.parse_args()
    clamp = args.albedo / 0.7
    write_scene(args.out, args.albedo)
    meta = os.path.join(args.out, "ref.json")
    if os.path.exists(meta):
        noise = json.load(open(meta))["noise_clamped_abs"]
    else:
        noise = reference(args.out, args.spp, clamp)
    print(f"reference noise (clamped, absolute): {noise:.6f}")
    ref = read(os.path.join(args.out, "ref.exr"))
    for path in args.compare:
        r = compare(path, ref, noise, clamp)
        print(f"{r['image']}: clamped rel. RMSE {r['clamped_rel_rmse_pct']:.2f} %, "
              f"noise removed {r['noise_removed_pct']:.2f} %, mean ratio {r['mean_ratio']:.4f}")


if __name__ == "__main__":
    main()
