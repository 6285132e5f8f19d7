"""Issue 20's benchmark: 10 000 sensors in Sibenik, twopass against Radiance
`rtrace -I`, side by side at equal error against a converged Radiance
reference.

The model is `examples/sibenik/scene.toml`'s: the shared OBJ's 75 284
triangles (13 of zero area skipped, as twopass skips them), one white
diffuse material (Kd 0.7), the 30 x 6 m nave quad at y = 8 emitting
radiance 20 W sr^-1 m^-2 per band downwards. Written as Radiance polygons
in twopass's own frame (y up; no sky, so Radiance needs no z up), metres:

    void plastic white 0 0 5 0.7 0.7 0.7 0 0       (no specular)
    void plastic black 0 0 5 0 0 0 0 0
    void mixfunc front 4 white black onesided.cal:front 0 0
    void light emit 0 0 3 20 20 20

Twopass's surfaces are one-sided (SPEC: a polygon's back is black and
opaque, a gather ray meeting it brings back nothing), so every Radiance
triangle is `front` = white where Rdot > 0 (the ray meets its front, the
side its vertices run counter-clockwise about) and black behind. The
light is one-sided in both programs (Radiance's `light` back is black;
twopass's emitter has Kd 0 and emits from its front). Radiance's
irradiance W m^-2 x 683 is twopass's lux (grey light, 683 lm/W,
luminance weights summing to 1).

Sensors: `bench/radiance/sibenik.pts`, a 200 x 50 grid at cell centres
over the nave floor (y = -15.3) at 0.8 m, x in [-18.5, 0.5], z in [-3, 3]
(clear of the pillars at z = +-4 and the steps at x > 1), facing up.

The reference: the mean of RUNS runs of
`rtrace -h -I -u+ -ab 16 -ad 2048 -aa 0 -lw 1e-7 -dj 0.7 -ds 0.05`
(`-aa 0`: no ambient cache, random sampling; `-n 2`), on every
REF_STEP-th column and row (50 sensors); the runs' standard error is
written per sensor. The ladders then run over
all 10 000 sensors and are scored on the reference's sensors: Radiance
at cheaper settings with the ambient cache on (how users run it), and
twopass `illuminance sibenik.tpsol --points sibenik.pts --rays N` from a
saved solution (`twopass solve examples/sibenik/scene.toml`). Error:
per-sensor RMS of (value - reference) as % of the reference's mean, and
the median |difference| in %. Both programs get the same thread count
(THREADS, 1: rtrace -n, twopass --threads) and are timed by their CPU
seconds (user + system), which a shared machine stretches far less than
the wall clock (both are printed).

    /work/venv/bin/python bench/radiance/sibenik.py pts         # writes bench/radiance/sibenik.pts
    /work/venv/bin/python bench/radiance/sibenik.py reference   # writes tests/data/lighting/radiance_sibenik.csv
    /work/venv/bin/python bench/radiance/sibenik.py ladder      # prints the side-by-side table

The twopass binary is target/release/twopass; the solution is solved
into a temporary folder unless SIBENIK_TPSOL names one.
"""

import math
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np
import pyradiance

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENE = os.path.join(ROOT, "examples/sibenik")
PTS = os.path.join(ROOT, "bench/radiance/sibenik.pts")
REF = os.path.join(ROOT, "tests/data/lighting/radiance_sibenik.csv")
TWOPASS = os.path.join(ROOT, "target/release/twopass")
RUNS = 4
# The reference's sensors: every 20th column and 10th row (10 x 5 = 50).
REF_STEP = (20, 10)
REF_ARGS = "-ab 16 -ad 2048 -aa 0 -lw 1e-7 -dj 0.7 -ds 0.05"
THREADS = 1
# Radiance with the ambient cache on (-aa > 0), cheap to dear.
RAD_LADDER = [
    "-ab 2 -ad 256 -as 128 -aa 0.3 -ar 64",
    "-ab 3 -ad 512 -as 256 -aa 0.2 -ar 128",
    "-ab 4 -ad 1024 -as 512 -aa 0.15 -ar 256",
    "-ab 5 -ad 2048 -as 1024 -aa 0.1 -ar 512",
    "-ab 6 -ad 4096 -as 2048 -aa 0.05 -ar 1024",
]
TWOPASS_RAYS = [64, 256, 1024, 4096]
GRID = (200, 50, (-18.5, 0.5), (-3.0, 3.0), -15.3 + 0.8)


def grid():
    """The sensors: (x, y, z) at cell centres, all facing +y."""
    nx, nz, (x0, x1), (z0, z1), y = GRID
    return [
        (x0 + (i + 0.5) * (x1 - x0) / nx, y, z0 + (j + 0.5) * (z1 - z0) / nz)
        for j in range(nz)
        for i in range(nx)
    ]


def write_pts():
    with open(PTS, "w") as f:
        f.write("# bench/radiance/sibenik.py: 200 x 50 over the nave floor at 0.8 m, facing up\n")
        for x, y, z in grid():
            f.write(f"{x:.4f} {y:.4f} {z:.4f} 0 1 0\n")


def read_obj(path):
    verts, faces = [], []
    with open(path) as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            if w[0] == "v":
                verts.append(tuple(float(c) for c in w[1:4]))
            elif w[0] == "f":
                faces.append([int(c.split("/")[0]) - 1 for c in w[1:]])
    return verts, faces


def polygon(mat, name, pts):
    coords = " ".join(f"{c:.6g}" for p in pts for c in p)
    return f"{mat} polygon {name} 0 0 {3 * len(pts)} {coords}\n"


def area(pts):
    a = np.array(pts[0])
    s = np.zeros(3)
    for b, c in zip(pts[1:-1], pts[2:]):
        s += np.cross(np.array(b) - a, np.array(c) - a)
    return 0.5 * np.linalg.norm(s)


def tools(work):
    """Radiance's programs on the PATH, `work` (the .cal file) and the
    library on RAYPATH."""
    pkg = os.path.dirname(pyradiance.__file__)
    env = dict(os.environ)
    env["PATH"] = os.path.join(pkg, "bin") + os.pathsep + env["PATH"]
    env["RAYPATH"] = work + os.pathsep + os.path.join(pkg, "lib")
    return env


def build(work, env):
    """sibenik.oct in `work`; returns the triangle count written."""
    with open(os.path.join(work, "onesided.cal"), "w") as f:
        f.write("front = if(Rdot, 1, 0);\n")
    out = [
        "void plastic white 0 0 5 0.7 0.7 0.7 0 0\n",
        "void plastic black 0 0 5 0 0 0 0 0\n",
        "void mixfunc front 4 white black front onesided.cal 0 0\n",
        "void light emit 0 0 3 20 20 20\n",
    ]
    n = 0
    verts, faces = read_obj(os.path.join(SCENE, "sibenik.obj"))
    for k, f in enumerate(faces):
        pts = [verts[i] for i in f]
        if area(pts) <= 1e-12:
            continue
        out.append(polygon("front", f"t{k}", pts))
        n += 1
    lv, lf = read_obj(os.path.join(SCENE, "light.obj"))
    for k, f in enumerate(lf):
        out.append(polygon("emit", f"light{k}", [lv[i] for i in f]))
    with open(os.path.join(work, "sibenik.rad"), "w") as f:
        f.writelines(out)
    with open(os.path.join(work, "sibenik.oct"), "wb") as f:
        subprocess.run(["oconv", "sibenik.rad"], cwd=work, env=env, check=True, stdout=f)
    return n


def sensors_text(idx):
    pts = grid()
    return "".join(f"{pts[i][0]} {pts[i][1]} {pts[i][2]} 0 1 0\n" for i in idx).encode()


def cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(cmd, **kw):
    """Run `cmd`; its stdout, wall clock and CPU seconds (the children's
    user + system time, which a loaded machine stretches far less than
    the wall clock)."""
    t, c = time.perf_counter(), cpu()
    out = subprocess.run(cmd, check=True, capture_output=True, **kw).stdout
    return out, time.perf_counter() - t, cpu() - c


def rtrace(work, env, args, idx, threads=THREADS):
    """Irradiance (grey, W m^-2) at sensors `idx`, the wall clock and
    the CPU seconds."""
    cmd = ["rtrace", "-h", "-I", "-n", str(threads)] + args.split() + ["sibenik.oct"]
    out, wall, secs = timed(cmd, cwd=work, env=env, input=sensors_text(idx))
    out = out.decode()
    rgb = np.array([[float(v) for v in line.split()[:3]] for line in out.splitlines() if line.strip()])
    assert len(rgb) == len(idx), (len(rgb), len(idx))
    return rgb.mean(axis=1), wall, secs


def ref_index():
    (nx, nz), (si, sj) = GRID[:2], REF_STEP
    return [j * nx + i for j in range(sj // 2, nz, sj) for i in range(si // 2, nx, si)]


def reference():
    work = tempfile.mkdtemp()
    env = tools(work)
    n = build(work, env)
    idx = ref_index()
    runs = []
    for r in range(RUNS):
        e, wall, _ = rtrace(work, env, "-u+ " + REF_ARGS, idx, threads=2)
        print(f"run {r}: {len(idx)} sensors, {wall:.0f} s, mean {683 * e.mean():.2f} lx", flush=True)
        runs.append(683.0 * e)
    runs = np.array(runs)
    mean = runs.mean(axis=0)
    se = runs.std(axis=0, ddof=1) / math.sqrt(RUNS)
    seed_rms = 100 * np.sqrt(((runs - mean) ** 2).mean()) / mean.mean()
    print(f"{n} triangles; run-to-run RMS {seed_rms:.2f} % of the mean, standard error of the mean {100 * np.sqrt((se**2).mean()) / mean.mean():.2f} %")
    pts = grid()
    with open(REF, "w") as f:
        f.write(f"# bench/radiance/sibenik.py: rtrace -h -I -u+ {REF_ARGS}, {RUNS} runs, every {REF_STEP[0]}th column and {REF_STEP[1]}th row of bench/radiance/sibenik.pts; lux = 683 x W/m2\n")
        f.write("index,x,y,z,lux,stderr\n")
        for k, i in enumerate(idx):
            x, y, z = pts[i]
            f.write(f"{i},{x:.4f},{y:.4f},{z:.4f},{mean[k]:.4f},{se[k]:.4f}\n")


def load_reference():
    rows = np.loadtxt(REF, delimiter=",", comments="#", skiprows=2)
    return rows[:, 0].astype(int), rows[:, 4], rows[:, 5]


def score(values, idx, ref, se):
    """RMS of (value - reference) as % of the reference's mean, the same
    with the reference's own noise (its standard error) taken out in
    quadrature, and the median |difference| in %."""
    d = values[idx] - ref
    ms, noise = (d**2).mean(), (se**2).mean()
    return (
        100 * math.sqrt(ms) / ref.mean(),
        100 * math.sqrt(max(ms - noise, 0.0)) / ref.mean(),
        100 * np.median(np.abs(d) / ref),
    )


def twopass(tpsol, rays, out):
    """Lux at every sensor from the saved solution, the wall clock and the
    CPU seconds (the whole command: reading the solution included)."""
    cmd = [TWOPASS, "-q", "--threads", str(THREADS), "illuminance", tpsol, "--points", PTS, "--rays", str(rays), "-o", out]
    _, wall, secs = timed(cmd)
    return np.loadtxt(out, delimiter=",", skiprows=1, usecols=6), wall, secs


def at_error(ladder_rows, err):
    """The CPU seconds a ladder needs for RMS error `err`: log-log
    interpolation between its neighbouring rungs (None outside it)."""
    pts = sorted((r[3], r[2]) for r in ladder_rows if r[3] > 0)
    for (e0, t0), (e1, t1) in zip(pts, pts[1:]):
        if e0 <= err <= e1:
            f = math.log(err / e0) / math.log(e1 / e0) if e1 > e0 else 0.0
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
    return None


def ladder():
    idx, ref, se = load_reference()
    work = tempfile.mkdtemp()
    env = tools(work)
    build(work, env)
    everyone = list(range(GRID[0] * GRID[1]))
    print(f"load average {os.getloadavg()}; {len(idx)} reference sensors, their noise {100 * math.sqrt((se**2).mean()) / ref.mean():.2f} % of the mean")
    print("| settings (10 000 sensors, 1 thread) | wall s | CPU s | RMS % of mean | RMS less the reference's noise | median % |")
    print("|---|---|---|---|---|---|")
    rad, tp = [], []
    tpsol = os.environ.get("SIBENIK_TPSOL")
    if not tpsol:
        tpsol = os.path.join(work, "sibenik.tpsol")
        subprocess.run([TWOPASS, "-q", "solve", os.path.join(SCENE, "scene.toml"), "-o", tpsol], check=True)
    for rays in TWOPASS_RAYS:
        lux, wall, secs = twopass(tpsol, rays, os.path.join(work, f"tp{rays}.csv"))
        row = (f"twopass illuminance --rays {rays}", wall, secs) + score(lux, idx, ref, se)
        tp.append(row)
        print("| {} | {:.1f} | {:.1f} | {:.2f} | {:.2f} | {:.2f} |".format(*row), flush=True)
    for args in RAD_LADDER:
        e, wall, secs = rtrace(work, env, args, everyone)
        row = ("rtrace -I " + args, wall, secs) + score(683.0 * e, idx, ref, se)
        rad.append(row)
        print("| {} | {:.1f} | {:.1f} | {:.2f} | {:.2f} | {:.2f} |".format(*row), flush=True)
    print(f"load average {os.getloadavg()}")
    print("\n| twopass | its RMS % | its CPU s | Radiance's CPU s at that RMS | ratio |")
    print("|---|---|---|---|---|")
    for name, _, secs, rms, _, _ in tp:
        t = at_error(rad, rms)
        cell = f"{t:.1f} | {t / secs:.1f}x" if t else "outside Radiance's ladder | -"
        print(f"| {name} | {rms:.2f} | {secs:.1f} | {cell} |")


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else "ladder"
    if what == "pts":
        write_pts()
    elif what == "reference":
        reference()
    elif what == "ladder":
        ladder()
    else:
        sys.exit(f"unknown step {what!r}: pts, reference or ladder")
