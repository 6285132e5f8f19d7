#!/usr/bin/env python3
"""Mitsuba 3 path-tracing baseline on the shared Cornell box.

Loads the Mitsuba scene (not copied), does one untimed warm-up render (JIT
compilation), then renders at 256x256 for each spp in --spp (default
16 64 256 1024) with a fixed seed, timing only the render call plus
dr.eval / dr.sync_thread so the time covers the real work. Each image is
written as EXR to --out and compared against the reference with the same
definitions as shared/tools/metric.py:

  rel_rmse_clamped_debiased = sqrt(max(0, MSE(min(L,1), min(R,1)) - noise^2))
                              / mean(min(R,1))
  floor ratio               = mean over the floor mask of the test image /
                              the same mean of the reference (per channel)

Usage: /work/venv/bin/python mitsuba_cornell.py [SCENE.xml] [--out DIR] [--json]
"""
import argparse
import json
import os
import re
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_SCENE = os.path.normpath(
    os.path.join(HERE, "..", "..", "..", "shared", "scenes", "cornell", "scene.xml"))


def read_exr(path):
    """Float64 (H, W, 3) array; same channel handling as metric.py."""
    import OpenEXR
    with OpenEXR.File(path) as f:
        ch = f.channels()
        for k in ("RGB", "RGBA"):
            if k in ch:
                return np.asarray(ch[k].pixels, dtype=np.float64)[:, :, :3]
        return np.stack([np.asarray(ch[k].pixels, dtype=np.float64)
                         for k in ("R", "G", "B")], -1)


def read_pgm(path):
    with open(path, "rb") as f:
        data = f.read()
    m = re.match(rb"P5\s+(\d+)\s+(\d+)\s+(\d+)\s", data)
    w, h = int(m.group(1)), int(m.group(2))
    return np.frombuffer(data[m.end():m.end() + w * h], dtype=np.uint8).reshape(h, w) > 127


def metrics(test, ref, mask, noise):
    t = np.nan_to_num(test, nan=1e3, posinf=1e3, neginf=-1e3)
    tc, rc = np.clip(t, 0, 1), np.clip(ref, 0, 1)
    mse_c = float(np.mean((tc - rc) ** 2))
    out = {
        "finite": bool(np.isfinite(test).all()),
        "rel_rmse": float(np.sqrt(np.mean((t - ref) ** 2)) / ref.mean()),
        "rel_rmse_clamped": float(np.sqrt(mse_c) / rc.mean()),
        "rel_rmse_clamped_debiased": float(np.sqrt(max(0.0, mse_c - noise ** 2)) / rc.mean()),
        "mean_test": [float(x) for x in t.reshape(-1, 3).mean(0)],
    }
    if mask is not None:
        mt, mr = t[mask].mean(0), ref[mask].mean(0)
        out["floor_ratio"] = [float(a / b) for a, b in zip(mt, mr)]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene", nargs="?", default=DEFAULT_SCENE,
                    help="Mitsuba scene.xml (default: %(default)s)")
    ap.add_argument("--out", default="/tmp/mitsuba_out", help="folder for the EXR images")
    ap.add_argument("--ref", default=None, help="reference EXR (default: reference.exr beside the scene)")
    ap.add_argument("--mask", default=None, help="floor mask PGM (default: floor_mask.pgm beside the scene)")
    ap.add_argument("--noise", type=float, default=0.00053,
                    help="reference's own clamped RMSE, removed in quadrature (default %(default)s)")
    ap.add_argument("--spp", type=int, nargs="+", default=[16, 64, 256, 1024])
    ap.add_argument("--res", type=int, default=256)
    ap.add_argument("--seed", type=int, default=1234567,
                    help="fixed sampler seed for the timed renders (default %(default)s)")
    ap.add_argument("--variant", default="llvm_ad_rgb",
                    help="Mitsuba variant (default %(default)s; scalar_rgb as a fallback)")
    ap.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = ap.parse_args()

    import mitsuba as mi
    import drjit as dr
    mi.set_variant(args.variant)

    scene_path = os.path.abspath(args.scene)
    scene_dir = os.path.dirname(scene_path)
    ref_path = args.ref or os.path.join(scene_dir, "reference.exr")
    mask_path = args.mask or os.path.join(scene_dir, "floor_mask.pgm")
    ref = read_exr(ref_path)
    mask = read_pgm(mask_path) if os.path.exists(mask_path) else None
    os.makedirs(args.out, exist_ok=True)

    t0 = time.perf_counter()
    scene = mi.load_file(scene_path, res=args.res, spp=args.spp[0], seed=args.seed)
    load_s = time.perf_counter() - t0

    def render(spp, seed):
        img = mi.render(scene, spp=spp, seed=seed)
        dr.eval(img)
        dr.sync_thread()
        return img

    # Warm-up (JIT compilation / kernel cache), not timed, different seed.
    t0 = time.perf_counter()
    render(4, args.seed + 999)
    warm_s = time.perf_counter() - t0

    rows = []
    for spp in args.spp:
        t0 = time.perf_counter()
        img = render(spp, args.seed)
        secs = time.perf_counter() - t0
        arr = np.array(img, dtype=np.float64)[:, :, :3]
        path = os.path.join(args.out, "cornell_%dspp.exr" % spp)
        mi.Bitmap(img).write(path)
        m = metrics(arr, ref, mask, args.noise)
        rows.append(dict(spp=spp, seconds=secs,
                         samples_per_second=args.res * args.res * spp / secs,
                         file=path, **m))

    info = {
        "mitsuba": mi.__version__, "drjit": dr.__version__, "variant": mi.variant(),
        "threads": dr.thread_count() if hasattr(dr, "thread_count") else None,
        "libllvm": next((l.split()[-1] for l in open("/proc/self/maps") if "libLLVM" in l), None)
        if os.path.exists("/proc/self/maps") else None,
        "scene": scene_path, "reference": ref_path, "res": args.res, "seed": args.seed,
        "noise": args.noise, "load_s": load_s, "warmup_s": warm_s, "results": rows,
    }
    if args.json:
        print(json.dumps(info, indent=1))
        return
    print("Mitsuba %s (drjit %s), variant %s, %s threads, %dx%d, seed %d"
          % (info["mitsuba"], info["drjit"], info["variant"], info["threads"],
             args.res, args.res, args.seed))
    print("scene load %.3f s, warm-up render (4 spp, untimed) %.3f s" % (load_s, warm_s))
    print("%6s %10s %14s %12s  %s" % ("spp", "seconds", "samples/s", "rel_rmse_cd", "floor ratio R/G/B"))
    for r in rows:
        fr = "/".join("%.4f" % x for x in r.get("floor_ratio", []))
        print("%6d %10.3f %14.4g %11.2f%%  %s"
              % (r["spp"], r["seconds"], r["samples_per_second"],
                 100 * r["rel_rmse_clamped_debiased"], fr))


if __name__ == "__main__":
    sys.exit(main())
