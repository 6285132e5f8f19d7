#!/usr/bin/env python3
"""What a texture costs: the Cornell box with its back wall textured
(tests/data/texture/cornell, an 8 x 8 checker) against the same box with the
back wall untextured at the checker's mean reflectance, same settings,
rendered by `twopass render` at 256 x 256 (tests/data/cornell/camera.json).
Runs are interleaved (textured, untextured, ...) so load changes hit both;
the stage times of the CLI summary are reported as min and median.

Usage: python3 bench/texture_cost.py [--runs 5] [--bin target/release/twopass] [EXTRA ARGS...]
"""
import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
DATA = os.path.join(ROOT, "tests", "data", "texture", "cornell")
CAMERA = os.path.join(ROOT, "tests", "data", "cornell", "camera.json")
STAGES = ["mesh", "form factors", "solve", "render", "total"]


def srgb_to_linear(c):
    c = c / 255.0
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def checker_mean():
    sys.path.insert(0, os.path.join(ROOT, "bench", "mitsuba"))
    sys.dont_write_bytecode = True
    import mitsuba_texture as mt  # the generator of the data: same texels
    texels = [px for row in mt.checker_rows() for px in row]
    return [sum(srgb_to_linear(p[k]) for p in texels) / len(texels) for k in range(3)]


def setup(tmp):
    textured, plain = os.path.join(tmp, "textured"), os.path.join(tmp, "plain")
    for d in (textured, plain):
        os.makedirs(d)
        for f in os.listdir(DATA):
            if f.endswith(".obj"):
                shutil.copy(os.path.join(DATA, f), d)
    shutil.copy(os.path.join(DATA, "checker.png"), textured)
    mtl = open(os.path.join(DATA, "materials.mtl")).read()
    open(os.path.join(textured, "materials.mtl"), "w").write(mtl)
    old = "newmtl back\nKd 1 1 1\nmap_Kd checker.png\n"
    assert old in mtl
    mean = checker_mean()
    open(os.path.join(plain, "materials.mtl"), "w").write(
        mtl.replace(old, "newmtl back\nKd %.6f %.6f %.6f\n" % tuple(mean)))
    return textured, plain


def run(binary, scene, out, extra):
    cmd = [binary, "render", scene, "--camera", CAMERA, "-o", out] + extra
    err = subprocess.run(cmd, capture_output=True, text=True, check=True).stderr
    times = {}
    for s in STAGES:
        m = re.search(r"%s ([0-9.]+) s" % s, err)
        times[s] = float(m.group(1))
    return times


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--bin", default=os.path.join(ROOT, "target", "release", "twopass"))
    args, extra = ap.parse_known_args()
    with tempfile.TemporaryDirectory() as tmp:
        textured, plain = setup(tmp)
        rows = {"textured": [], "untextured": []}
        for _ in range(args.runs):
            rows["textured"].append(run(args.bin, textured, os.path.join(tmp, "t.exr"), extra))
            rows["untextured"].append(run(args.bin, plain, os.path.join(tmp, "u.exr"), extra))
    print("load average before/after: %s" % (os.getloadavg(),))
    print("%-12s" % "" + "".join("%22s" % s for s in STAGES))
    for name, rs in rows.items():
        print("%-12s" % name + "".join(
            "%22s" % ("%.2f / %.2f" % (min(r[s] for r in rs), statistics.median(r[s] for r in rs)))
            for s in STAGES))
    for s in STAGES:
        t = min(r[s] for r in rows["textured"])
        u = min(r[s] for r in rows["untextured"])
        if u > 0:
            print("%-14s textured / untextured (min): %+.1f %%" % (s, 100 * (t / u - 1)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
