"""Radiance reference for the luminaire room (issue 20): two RAB downlights
(tests/data/lighting/rab_dled6r8y_downlight.ies, through `ies2rad`) in a
6 x 3 x 4 m room (twopass: x 0..6, y 0..3 up, z 0..4; Radiance, z up:
(x, y, z) -> (x, -z, y)), every surface grey 0.5 (Radiance `plastic`,
no specular), sensors on the EN 12464-1 work plane at 0.8 m facing up
(the grid twopass's `--workplane 0.8` makes: 9 x 5 at cell centres inside
a 0.5 m border).

    /work/venv/bin/python bench/radiance/room.py

writes tests/data/lighting/radiance_room.csv: x,y,z (twopass frame), the
mean lux over RUNS runs of `rtrace -I -ab 8 -ad 8192 -aa 0 -lw 1e-6 -u+`
(random sampling, no ambient cache), and the runs' standard error.
Radiance's lux: 179 lm/W x (0.265 R + 0.670 G + 0.065 B) of `rtrace -I`'s
irradiance, the same 179 ies2rad divided the candela by, so white light
gives candela-true lux.
"""

import math
import os
import shutil
import subprocess
import sys
import tempfile

import pyradiance

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
IES = os.path.join(ROOT, "tests/data/lighting/rab_dled6r8y_downlight.ies")
OUT = os.path.join(ROOT, "tests/data/lighting/radiance_room.csv")
RUNS = 4
LUMINAIRES = [(2.0, 2.0), (4.0, 2.0)]  # (x, z) on the ceiling, twopass frame
SIZE = (6.0, 3.0, 4.0)


def grid():
    """The EN 12464-1 grid at 0.8 m (as analysis::workplane_grid)."""
    border = 0.5
    ax, az = SIZE[0] - 2 * border, SIZE[2] - 2 * border
    d = max(ax, az)
    p = 0.2 * 5 ** math.log10(d)
    nx, nz = math.ceil(ax / p), math.ceil(az / p)
    return [
        (border + (i + 0.5) * ax / nx, 0.8, border + (j + 0.5) * az / nz)
        for j in range(nz)
        for i in range(nx)
    ]


def main():
    pkg = os.path.dirname(pyradiance.__file__)
    env = dict(os.environ)
    env["PATH"] = os.path.join(pkg, "bin") + os.pathsep + env["PATH"]
    work = tempfile.mkdtemp()
    env["RAYPATH"] = work + os.pathsep + os.path.join(pkg, "lib")
    shutil.copy(IES, os.path.join(work, "rab.ies"))
    run = lambda args, **kw: subprocess.run(args, cwd=work, env=env, check=True, **kw)
    # Metres, white, the luminaire's own units converted (-dm).
    run(["ies2rad", "-dm", "-c", "1", "1", "1", "-o", "rab", "rab.ies"])
    x, y, z = SIZE
    scene = ["void plastic grey 0 0 5 0.5 0.5 0.5 0 0"]
    # The room: genbox -i (inward), Radiance y = -twopass z.
    scene.append(f"!genbox grey room {x} {z} {y} -i | xform -t 0 {-z} 0")
    for lx, lz in LUMINAIRES:
        scene.append(f"!xform -t {lx} {-lz} {y - 0.001} rab.rad")
    with open(os.path.join(work, "room.rad"), "w") as f:
        f.write("\n".join(scene) + "\n")
    with open(os.path.join(work, "room.oct"), "wb") as f:
        run(["oconv", "room.rad"], stdout=f)
    pts = grid()
    text = "".join(f"{px} {-pz} {py} 0 0 1\n" for px, py, pz in pts)
    runs = []
    for _ in range(RUNS):
        out = run(
            ["rtrace", "-h", "-I", "-u+", "-ab", "8", "-ad", "8192", "-aa", "0", "-lw", "1e-6", "room.oct"],
            input=text.encode(),
            capture_output=True,
        ).stdout.decode()
        lux = []
        for line in out.split("\n"):
            v = line.split()
            if len(v) == 3:
                r, g, b = map(float, v)
                lux.append(179.0 * (0.265 * r + 0.670 * g + 0.065 * b))
        assert len(lux) == len(pts), out
        runs.append(lux)
    with open(OUT, "w") as f:
        f.write(f"# bench/radiance/room.py: rtrace -I -ab 8 -ad 8192 -aa 0 -lw 1e-6 -u+, {RUNS} runs, pyradiance {pyradiance.__version__}\n")
        f.write("x,y,z,lux,stderr\n")
        for k, (px, py, pz) in enumerate(pts):
            vals = [r[k] for r in runs]
            mean = sum(vals) / RUNS
            sd = math.sqrt(sum((v - mean) ** 2 for v in vals) / (RUNS - 1))
            f.write(f"{px:.6f},{py:.6f},{pz:.6f},{mean:.4f},{sd / math.sqrt(RUNS):.4f}\n")
    print(f"wrote {OUT}", file=sys.stderr)


if __name__ == "__main__":
    main()
