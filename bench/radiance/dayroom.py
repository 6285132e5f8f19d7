"""Radiance reference for the daylight factor of a side-lit room (issue 20):
the quads of tests/data/lighting/dayroom.toml (twopass frame, +y up;
Radiance (x, y, z) -> (x, -z, y)), grey 0.5 `plastic`, under a CIE
overcast sky of `gensky -c -B` (horizontal diffuse irradiance E_h / 179,
E_h = 10 000 lx) with no ground (`-g 0`), sensors on the 0.8 m work plane
(the grid of `--workplane 0.8`).

    /work/venv/bin/python bench/radiance/dayroom.py

writes tests/data/lighting/radiance_dayroom.csv: x,y,z, the mean daylight
factor (%) over RUNS runs of `rtrace -I -ab 8 -ad 8192 -aa 0 -lw 1e-6 -u+`,
and its standard error.
"""

import math
import os
import subprocess
import sys
import tempfile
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


def main():
    pkg = os.path.dirname(pyradiance.__file__)
    env = dict(os.environ)
    env["PATH"] = os.path.join(pkg, "bin") + os.pathsep + env["PATH"]
    env["RAYPATH"] = os.path.join(pkg, "lib")
    work = tempfile.mkdtemp()
    with open(SCENE, "rb") as f:
        scene = tomllib.load(f)
    lines = [
        f"!gensky -ang 45 0 -c -B {E_H / 179.0} -g 0",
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
    text = "".join(f"{px} {-pz} {py} 0 0 1\n" for px, py, pz in pts)
    runs = []
    for _ in range(RUNS):
        out = subprocess.run(
            ["rtrace", "-h", "-I", "-u+", "-ab", "8", "-ad", "8192", "-aa", "0", "-lw", "1e-6", "room.oct"],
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
    with open(OUT, "w") as f:
        f.write(f"# bench/radiance/dayroom.py: gensky -c -B {E_H / 179.0:.4f} -g 0; rtrace -I -ab 8 -ad 8192 -aa 0 -lw 1e-6 -u+, {RUNS} runs, pyradiance {pyradiance.__version__}\n")
        f.write("x,y,z,daylight_factor_percent,stderr\n")
        for k, (px, py, pz) in enumerate(pts):
            vals = [r[k] for r in runs]
            mean = sum(vals) / RUNS
            sd = math.sqrt(sum((x - mean) ** 2 for x in vals) / (RUNS - 1))
            f.write(f"{px:.6f},{py:.6f},{pz:.6f},{mean:.5f},{sd / math.sqrt(RUNS):.5f}\n")
    print(f"wrote {OUT}", file=sys.stderr)


if __name__ == "__main__":
    main()
