"""Radiance reference for the daylight factor of a side-lit room (issue 20):
the quads of tests/data/lighting/dayroom.toml (twopass frame, +y up;
Radiance (x, y, z) -> (x, -z, y)), grey 0.5 `plastic`, under the CIE
standard overcast sky, L = L_z (1 + 2 Dz) / 3 above the horizon and 0
below (no ground), L_z = E_h / 179 / (7 pi / 9) with E_h = 10 000 lx (what
`gensky -c -B` computes), as a `brightfunc` of our own (cieovercast.cal,
written beside the octree); sensors on the 0.8 m work plane (the grid of
`--workplane 0.8`).

Two things made the first reference (gensky's sky, `-ab 8 -ad 8192`)
6-14 % low at the back of the room against twopass and Mitsuba 3
(bench/mitsuba/mitsuba_dayroom.py), each about half of it (DF % at the
back sensor x 5.22, z 0.8 / mid-room x 3, z 0.8):

- gensky's sky function, skybright.cal, fades the sky into the ground
  brightness near the horizon, `wmean((Dz+1.01)^10, sky, (Dz+1.01)^-10,
  ground)`, so with `-g 0` the sky is 45 % dark at the horizon, 29 % at
  2 degrees, 14 % at 5, 3 % at 10: the low sky that is all the back of a
  deep room sees through its window, and what lights its back wall.
  Converged, gensky's sky gives 0.598 / 1.428 (1 run), ours 0.631 / 1.480;
  Mitsuba with the same fade (`--radiance-horizon`) 0.594 / 1.435,
  without it 0.629 / 1.484. (Outdoors it costs only 0.23 % of E_h.)
- `-ad 8192` with `-aa 0` had not converged deep in the room: 0.584 /
  1.461 with our sky (4 runs), 0.507 at `-ad 2048`, 0.627 at 32 768,
  0.621 at 131 072 with `-ab 8` and 0.625 with `-ab 12`. Why rtrace's
  uncached ambient is biased low at few divisions was not looked into.

Two runs started within the same second gave identical numbers (`-u+`
seems to seed from the clock), so runs are spaced by a second.

    /work/venv/bin/python bench/radiance/dayroom.py

writes tests/data/lighting/radiance_dayroom.csv: x,y,z, the mean daylight
factor (%) over RUNS runs of `rtrace -I -ab 12 -ad 131072 -aa 0 -lw 1e-6
-u+` (about 5 minutes a run on the shared 2-core machine), and its
standard error. `--sky gensky`, `--ab`, `--ad`, `--lw`, `--runs`,
`--only` (sensor indices) and `--out` are for the checks above.
"""

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
import tomllib

import pyradiance

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from room import grid  # noqa: E402  the same work-plane grid

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENE = os.path.join(ROOT, "tests/data/lighting/dayroom.toml")
OUT = os.path.join(ROOT, "tests/data/lighting/radiance_dayroom.csv")
RUNS = 4
E_H = 10000.0


def rad(p):
    return (p[0], -p[2], p[1])


CIE_CAL = "{ CIE standard overcast sky, no ground: A1 the zenith radiance }\nskybr = if(Dz, A1 * (1 + 2 * Dz) / 3, 0);\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sky", choices=["cie", "gensky"], default="cie")
    ap.add_argument("--ab", type=int, default=12)
    ap.add_argument("--ad", type=int, default=131072)
    ap.add_argument("--lw", default="1e-6")
    ap.add_argument("--runs", type=int, default=RUNS)
    ap.add_argument("--only", type=int, nargs="*", help="sensor indices (default: all)")
    ap.add_argument("--out", default=OUT)
    args = ap.parse_args()
    pkg = os.path.dirname(pyradiance.__file__)
    env = dict(os.environ)
    env["PATH"] = os.path.join(pkg, "bin") + os.pathsep + env["PATH"]
    work = tempfile.mkdtemp()
    env["RAYPATH"] = work + os.pathsep + os.path.join(pkg, "lib")
    with open(SCENE, "rb") as f:
        scene = tomllib.load(f)
    lz = E_H / 179.0 / (7.0 * math.pi / 9.0)
    if args.sky == "cie":
        with open(os.path.join(work, "cieovercast.cal"), "w") as f:
            f.write(CIE_CAL)
        sky = ["void brightfunc skyfunc 2 skybr cieovercast.cal 0 1 %.9g" % lz]
    else:
        sky = [f"!gensky -ang 45 0 -c -B {E_H / 179.0} -g 0"]
    lines = sky + [
        "skyfunc glow sky_glow 0 0 4 1 1 1 0",
        "sky_glow source sky 0 0 4 0 0 1 180",
        "void plastic grey 0 0 5 0.5 0.5 0.5 0 0",
    ]
    for k, o in enumerate(scene["objects"]):
        q = o["quad"]
        c, u, v = q["corner"], q["u"], q["v"]
        pts = [c, [c[i] + u[i] for i in range(3)], [c[i] + u[i] + v[i] for i in range(3)], [c[i] + v[i] for i in range(3)]]
        flat = " ".join(f"{x} {y} {z}" for x, y, z in map(rad, pts))
        lines.append(f"grey polygon q{k} 0 0 12 {flat}")
    with open(os.path.join(work, "room.rad"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(work, "room.oct"), "wb") as f:
        subprocess.run(["oconv", "room.rad"], cwd=work, env=env, check=True, stdout=f)
    pts = grid()
    if args.only:
        pts = [pts[i] for i in args.only]
    text = "".join(f"{px} {-pz} {py} 0 0 1\n" for px, py, pz in pts)
    runs = []
    opts = ["-ab", str(args.ab), "-ad", str(args.ad), "-aa", "0", "-lw", args.lw]
    for run in range(args.runs):
        if run:
            time.sleep(1.1)  # `-u+` seeds from the clock's seconds: runs in one second repeat
        out = subprocess.run(
            ["rtrace", "-h", "-I", "-u+"] + opts + ["room.oct"],
            cwd=work, env=env, check=True, input=text.encode(), capture_output=True,
        ).stdout.decode()
        df = []
        for line in out.split("\n"):
            v = line.split()
            if len(v) == 3:
                r, g, b = map(float, v)
                df.append(100.0 * 179.0 * (0.265 * r + 0.670 * g + 0.065 * b) / E_H)
        assert len(df) == len(pts), out
        runs.append(df)
    runs_n = args.runs
    skytext = (f"CIE overcast brightfunc, L_z {lz:.4f}, no ground" if args.sky == "cie"
               else f"gensky -c -B {E_H / 179.0:.4f} -g 0")
    with open(args.out, "w") as f:
        f.write(f"# bench/radiance/dayroom.py: {skytext}; rtrace -I {' '.join(opts)} -u+, {runs_n} runs, pyradiance {pyradiance.__version__}\n")
        f.write("x,y,z,daylight_factor_percent,stderr\n")
        for k, (px, py, pz) in enumerate(pts):
            vals = [r[k] for r in runs]
            mean = sum(vals) / runs_n
            sd = math.sqrt(sum((x - mean) ** 2 for x in vals) / (runs_n - 1)) if runs_n > 1 else float("nan")
            f.write(f"{px:.6f},{py:.6f},{pz:.6f},{mean:.5f},{sd / math.sqrt(runs_n):.5f}\n")
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
