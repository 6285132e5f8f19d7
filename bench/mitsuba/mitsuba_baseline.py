#!/usr/bin/env python3
"""Mitsuba 3 path-tracing baseline on a shared scene (cornell, sibenik, or any scene.xml).

Loads the Mitsuba scene in place (nothing copied), does one untimed warm-up
render (JIT compilation), then renders at --res x --res for each spp in --spp
with a fixed seed, timing only mi.render plus dr.eval / dr.sync_thread so the
time covers the real work. Each image is written as EXR to --out and compared
against the reference with the same definitions as shared/tools/metric.py:

  rel_rmse_clamped_debiased = sqrt(max(0, MSE(min(L,1), min(R,1)) - noise^2))
                              / mean(min(R,1))
  floor ratio               = mean over the floor mask of the test image /
                              the same mean of the reference (per channel;
                              only where the scene has floor_mask.pgm)

noise is the reference's own clamped RMSE against the truth (absolute): the
preset's value, else `noise_clamped_abs_avg_ref` from noise_clamped.json
beside the scene, else 0.

The errors are then fitted with err = a / sqrt(spp) (least squares in log
space) and the render time with t = c * spp, which gives the spp and time
needed for a target error: spp = (a / err)^2, t = c * spp (--target-error).

Usage: /work/venv/bin/python mitsuba_baseline.py {cornell|sibenik|SCENE.xml}
           [--spp N ...] [--out DIR] [--target-error X ...] [--json]
"""
import argparse
import json
import math
import os
import re
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = os.path.normpath(os.path.join(HERE, "..", "..", "..", "shared", "scenes"))

# Per-scene defaults. noise None: read noise_clamped.json beside the scene.
PRESETS = {
    "cornell": dict(scene=os.path.join(SCENES, "cornell", "scene.xml"),
                    noise=0.00053, spp=[16, 64, 256, 1024]),
    "sibenik": dict(scene=os.path.join(SCENES, "sibenik", "scene.xml"),
                    noise=None, spp=[64, 256, 1024, 4096]),
}
GENERIC = dict(noise=None, spp=[64, 256, 1024, 4096])
NOISE_JSON = "noise_clamped.json"
NOISE_KEY = "noise_clamped_abs_avg_ref"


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
    """The definitions of shared/tools/metric.py (floor_ratio = its mask_mean_ratio)."""
    if test.shape != ref.shape:
        raise SystemExit("image shape %s vs reference %s (use --res to match the reference)"
                         % (test.shape, ref.shape))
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
        out["floor_ratio"] = [float(a / b) if b > 0 else None for a, b in zip(mt, mr)]
    return out


def fit(rows, min_spp=0):
    """err = a / sqrt(spp) in log space, free log-log slope as a check, t = c * spp."""
    pts = [(r["spp"], r["rel_rmse_clamped_debiased"]) for r in rows
           if r["spp"] >= min_spp and r["rel_rmse_clamped_debiased"] > 0]
    if not pts:
        return None
    ls = np.log([p[0] for p in pts])
    le = np.log([p[1] for p in pts])
    a = float(np.exp(np.mean(le + 0.5 * ls)))
    slope = float(np.polyfit(ls, le, 1)[0]) if len(pts) >= 2 else None
    used = [r for r in rows if r["spp"] >= min_spp]
    c = sum(r["seconds"] for r in used) / sum(r["spp"] for r in used)
    return {"a": a, "slope_free": slope, "seconds_per_spp": c,
            "spp_used": [p[0] for p in pts]}


def estimate(f, target):
    spp = (f["a"] / target) ** 2
    return {"target_error": target, "spp": spp, "seconds": f["seconds_per_spp"] * spp}


def parse_error(s):
    """'0.05' or '5%' -> 0.05."""
    s = s.strip()
    v = float(s[:-1]) / 100 if s.endswith("%") else float(s)
    if not 0 < v < 10:
        raise argparse.ArgumentTypeError("error %r: give a fraction (0.05) or a percentage (5%%)" % s)
    return v


def resolve_noise(preset_noise, scene_dir, cli_noise):
    if cli_noise is not None:
        return cli_noise, "--noise"
    if preset_noise is not None:
        return preset_noise, "preset"
    p = os.path.join(scene_dir, NOISE_JSON)
    if os.path.exists(p):
        with open(p) as f:
            return float(json.load(f)[NOISE_KEY]), "%s %s" % (p, NOISE_KEY)
    return 0.0, "none found (no %s beside the scene)" % NOISE_JSON


def main(argv=None, preset=None):
    """preset: fixes the scene defaults (mitsuba_cornell.py passes "cornell");
    the positional argument is then an optional scene.xml path."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    if preset is None:
        ap.add_argument("scene", help="preset (%s) or a Mitsuba scene.xml path" % ", ".join(PRESETS))
    else:
        ap.add_argument("scene", nargs="?", default=PRESETS[preset]["scene"],
                        help="Mitsuba scene.xml (default: %(default)s)")
    ap.add_argument("--out", default="/tmp/mitsuba_out", help="folder for the EXR images (default %(default)s)")
    ap.add_argument("--ref", default=None, help="reference EXR (default: reference.exr beside the scene)")
    ap.add_argument("--mask", default=None, help="floor mask PGM (default: floor_mask.pgm beside the scene, if any)")
    ap.add_argument("--noise", type=float, default=None,
                    help="reference's own clamped RMSE (absolute), removed in quadrature "
                         "(default: the preset's, else %s's %s, else 0)" % (NOISE_JSON, NOISE_KEY))
    ap.add_argument("--spp", type=int, nargs="+", default=None,
                    help="spp list (default: cornell 16 64 256 1024, others 64 256 1024 4096)")
    ap.add_argument("--res", type=int, default=256)
    ap.add_argument("--seed", type=int, default=1234567,
                    help="fixed sampler seed for the timed renders (default %(default)s)")
    ap.add_argument("--variant", default="llvm_ad_rgb",
                    help="Mitsuba variant (default %(default)s; scalar_rgb as a fallback)")
    ap.add_argument("--threads", type=int, default=None,
                    help="drjit worker threads (default: drjit's, one per core)")
    ap.add_argument("--target-error", type=parse_error, nargs="+", default=[], metavar="X",
                    help="print the estimated spp and time for these errors "
                         "(rel_rmse_clamped_debiased, fraction 0.05 or percentage 5%%)")
    ap.add_argument("--fit-min-spp", type=int, default=0,
                    help="fit only the renders with at least this spp (default: all)")
    ap.add_argument("--json", action="store_true", help="print JSON instead of a table")
    args = ap.parse_args(argv)

    if preset is None and args.scene in PRESETS:
        name, p = args.scene, PRESETS[args.scene]
        scene_path = p["scene"]
    else:
        p = PRESETS[preset] if preset is not None else GENERIC
        scene_path = os.path.abspath(args.scene)
        name = preset or os.path.basename(os.path.dirname(scene_path)) or "scene"
    if not os.path.exists(scene_path):
        ap.error("no scene file %s (presets: %s)" % (scene_path, ", ".join(PRESETS)))
    spp_list = args.spp or p["spp"]
    scene_dir = os.path.dirname(scene_path)
    noise, noise_src = resolve_noise(p["noise"], scene_dir, args.noise)

    import mitsuba as mi
    import drjit as dr
    mi.set_variant(args.variant)
    if args.threads is not None:
        dr.set_thread_count(args.threads)

    ref_path = args.ref or os.path.join(scene_dir, "reference.exr")
    mask_path = args.mask or os.path.join(scene_dir, "floor_mask.pgm")
    ref = read_exr(ref_path)
    mask = read_pgm(mask_path) if os.path.exists(mask_path) else None
    os.makedirs(args.out, exist_ok=True)

    t0 = time.perf_counter()
    scene = mi.load_file(scene_path, res=args.res, spp=spp_list[0], seed=args.seed)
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
    for spp in spp_list:
        t0 = time.perf_counter()
        img = render(spp, args.seed)
        secs = time.perf_counter() - t0
        arr = np.array(img, dtype=np.float64)[:, :, :3]
        path = os.path.join(args.out, "%s_%dspp.exr" % (name, spp))
        mi.Bitmap(img).write(path)
        m = metrics(arr, ref, mask, noise)
        rows.append(dict(spp=spp, seconds=secs,
                         samples_per_second=args.res * args.res * spp / secs,
                         file=path, **m))

    f = fit(rows, args.fit_min_spp)
    info = {
        "mitsuba": mi.__version__, "drjit": dr.__version__, "variant": mi.variant(),
        "threads": dr.thread_count() if hasattr(dr, "thread_count") else None,
        "libllvm": next((l.split()[-1] for l in open("/proc/self/maps") if "libLLVM" in l), None)
        if os.path.exists("/proc/self/maps") else None,
        "scene": scene_path, "reference": ref_path, "mask": mask_path if mask is not None else None,
        "res": args.res, "seed": args.seed, "noise": noise, "noise_source": noise_src,
        "ref_clamped_mean": float(np.clip(ref, 0, 1).mean()),
        "load_s": load_s, "warmup_s": warm_s, "results": rows, "fit": f,
        "estimates": [estimate(f, x) for x in args.target_error] if f else [],
    }
    if args.json:
        print(json.dumps(info, indent=1))
        return 0
    print("Mitsuba %s (drjit %s), variant %s, %s threads, libLLVM %s"
          % (info["mitsuba"], info["drjit"], info["variant"], info["threads"], info["libllvm"]))
    print("%s: %s, %dx%d, seed %d" % (name, scene_path, args.res, args.res, args.seed))
    print("reference noise %.6g abs = %.2f%% of the clamped mean %.5g (%s)"
          % (noise, 100 * noise / info["ref_clamped_mean"], info["ref_clamped_mean"], noise_src))
    print("scene load %.3f s, warm-up render (4 spp, untimed) %.3f s" % (load_s, warm_s))
    print("%6s %10s %14s %12s %12s %10s  %s" % ("spp", "seconds", "samples/s", "rel_rmse_c",
                                                "rel_rmse_cd", "cd*sqrt(n)",
                                                "floor ratio R/G/B" if mask is not None else ""))
    for r in rows:
        fr = "/".join("%.4f" % x for x in r.get("floor_ratio", []))
        print("%6d %10.3f %14.4g %11.2f%% %11.2f%% %10.3f  %s"
              % (r["spp"], r["seconds"], r["samples_per_second"], 100 * r["rel_rmse_clamped"],
                 100 * r["rel_rmse_clamped_debiased"],
                 r["rel_rmse_clamped_debiased"] * math.sqrt(r["spp"]), fr))
    if f is None:
        print("fit: no render with a positive debiased error")
        return 0
    print("fit over spp %s: rel_rmse_cd ~ %.3f / sqrt(spp) (free log-log slope %s), "
          "time ~ %.4g s * spp; so spp(X) = (%.3f / X)^2, time(X) = %.4g s * spp(X)"
          % (" ".join(map(str, f["spp_used"])), f["a"],
             "%.3f" % f["slope_free"] if f["slope_free"] is not None else "n/a",
             f["seconds_per_spp"], f["a"], f["seconds_per_spp"]))
    if f["slope_free"] is not None and abs(f["slope_free"] + 0.5) > 0.1:
        print("warning: the errors do not fall like 1/sqrt(spp) over these spp (slope %.3f, not -0.5):"
              " the estimates are rough (clamping flattens the curve at low spp; "
              "fit larger spp, or use --fit-min-spp)" % f["slope_free"])
    for e in info["estimates"]:
        print("target %.2f%%: about %.0f spp, %.1f s (%.1f min) at this machine's rate"
              % (100 * e["target_error"], e["spp"], e["seconds"], e["seconds"] / 60))
    return 0


if __name__ == "__main__":
    sys.exit(main())
