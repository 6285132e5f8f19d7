"""Issue 21's real-scene annual benchmark: Sibenik (examples/sibenik's
75 284 triangles, Kd 0.7, one-sided) lit by the sky of the Chicago O'Hare
TMY3 year through its own openings, 1 000 sensors over the nave floor
(bench/radiance/sibenik_annual.pts: 100 x 10 at 0.8 m, facing up).
twopass `annual` (the ray-cast sky basis) against Radiance.

    /work/venv/bin/python bench/radiance/sibenik_annual.py reference
        # rtrace -I at three hours -> tests/data/daylight/radiance_sibenik_hours.csv
    /work/venv/bin/python bench/radiance/sibenik_annual.py twophase
        # rfluxmtx + gendaymtx + dctimestep on the 1 000 sensors, timed, scored
    /work/venv/bin/python bench/radiance/sibenik_annual.py score DIR
        # a `twopass annual` folder's three hours against the reference

The model as bench/radiance/sibenik.py (branch w8-radsib) writes it,
copied here: every triangle a `front` mixfunc of white (Kd 0.7 plastic)
where the ray meets its front and black behind (twopass's surfaces are
one-sided), zero-area triangles skipped, but without the nave's light
quad (daylight only, as `twopass annual examples/sibenik/sibenik.obj`
sees it), and turned into Radiance's z-up frame, (x, y, z) -> (x, -z, y)
(bench/radiance/sidelit.py: north is twopass -z, the site's default).
The sky of each hour as bench/radiance/sidelit_hours.py makes it:
gendaylit -W DNI DHI -g 0.2 -O 0, its sun, and the sky and ground glow.

Reference: the mean of RUNS runs of `rtrace -I -h -u+ REF_ARGS` at every
REF_STEP-th sensor (20, at rtrace -n THREADS), the standard error of that mean per sensor
written beside it. Lux = 179 (0.265 R + 0.670 G + 0.065 B).

Two-phase: `gendaymtx -m 1 -O0 -r 0 -of chicago.wea`, then
`rfluxmtx -I+ -y 1000 Q - sky.rad -i sibenik.oct` (Honeybee's sky
receiver, as sidelit_annual.py), `dctimestep -of dc.mtx sky.mtx`; the
three hours' columns scored against the reference (RMS as % of the
reference's mean).

STATUS (2026-12-20): not validated. The first reference hour (clear)
gave a mean of 3.2 lx where twopass annual has 1732 lx; the cause is
not verified; the likely one is REF_ARGS's `-aa 0`, which cuts each
bounce's divisions by the ray weight, so light needing several bounces
to reach the floor is lost (one sensor, overcast: 0 / 0 / 0.54 lx at
-ab 1 / 3 / 6 against twopass's 986 lx; BENCHMARKS.md, "A real scene:
Sibenik"). Use the ambient cache or Mitsuba 3 for the reference. No
reference file is committed and the two-phase step has not been run.
"""

import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sidelit as S  # noqa: E402
from sibenik import area, read_obj  # noqa: E402  (the same OBJ reading as the sensor benchmark)

ROOT = S.ROOT
OBJ = os.path.join(ROOT, "examples/sibenik/sibenik.obj")
PTS = os.path.join(ROOT, "bench/radiance/sibenik_annual.pts")
REF = os.path.join(S.DATA, "radiance_sibenik_hours.csv")
RUNS = 2
THREADS = 2
REF_STEP = 50
REF_ARGS = "-ab 7 -ad 4096 -aa 0 -lw 1e-5"
TWO_PHASE = {
    "ab5_ad1024": ["-ab", "5", "-ad", "1024", "-lw", "1e-4"],
    "ab7_ad4096": ["-ab", "7", "-ad", "4096", "-lw", "1e-5"],
}
LUM = np.array([0.265, 0.670, 0.065])
SKY_RECEIVER = """#@rfluxmtx h=u u=Y
void glow ground_glow
0
0
4 1 1 1 0

ground_glow source ground
0
0
4 0 0 -1 180

#@rfluxmtx h=r1 u=Y
void glow sky_glow
0
0
4 1 1 1 0

sky_glow source sky
0
0
4 0 0 1 180
"""


def build(work, env):
    """sibenik.rad (the model, Radiance frame) and onesided.cal in `work`;
    the triangle count."""
    with open(os.path.join(work, "onesided.cal"), "w") as f:
        f.write("front = if(Rdot, 1, 0);\n")
    out = [
        "void plastic white 0 0 5 0.7 0.7 0.7 0 0\n",
        "void plastic black 0 0 5 0 0 0 0 0\n",
        "void mixfunc front 4 white black front onesided.cal 0 0\n",
    ]
    verts, faces = read_obj(OBJ)
    n = 0
    for k, f in enumerate(faces):
        pts = [verts[i] for i in f]
        if area(pts) <= 1e-12:
            continue
        coords = " ".join(f"{c:.6g}" for p in pts for c in S.rad(p))
        out.append(f"front polygon t{k} 0 0 {3 * len(pts)} {coords}\n")
        n += 1
    with open(os.path.join(work, "sibenik.rad"), "w") as f:
        f.writelines(out)
    return n


def sensors():
    pts = []
    with open(PTS) as f:
        for line in f:
            v = line.split()
            if len(v) == 6 and not line.startswith("#"):
                pts.append(tuple(map(float, v)))
    return pts


def rtrace_text(pts):
    return "".join(
        "{:g} {:g} {:g} {:g} {:g} {:g}\n".format(*(c + 0.0 for c in S.rad(p[:3]) + S.rad(p[3:])))
        for p in pts
    ).encode()


def env_with(work):
    env = S.radiance_env()
    env["RAYPATH"] = work + os.pathsep + env["RAYPATH"]
    return env


def ref_index():
    return list(range(REF_STEP // 2, 1000, REF_STEP))


def hour_column(month, day, hour):
    days = [31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31]
    return 24 * (sum(days[: month - 1]) + day - 1) + hour - 1


def reference():
    work = tempfile.mkdtemp()
    env = env_with(work)
    n = build(work, env)
    pts = sensors()
    idx = ref_index()
    text = rtrace_text([pts[i] for i in idx])
    rows = []
    for name, mo, dy, hr, dni, dhi in S.HOURS:
        assert S.epw_record(mo, dy, hr)[3:] == (dni, dhi)
        sky = subprocess.run(S.gendaylit_args(mo, dy, hr, dni, dhi), env=env, check=True, capture_output=True).stdout
        with open(os.path.join(work, "sky.rad"), "wb") as f:
            f.write(sky + S.SKY_GLOW.encode())
        with open(os.path.join(work, "sky.oct"), "wb") as f:
            S.run(["oconv", "sky.rad", "sibenik.rad"], work, env, stdout=f)
        runs = []
        for r in range(RUNS):
            t = time.time()
            out = S.run(["rtrace", "-n", str(THREADS), "-I", "-h", "-u+"] + REF_ARGS.split() + ["sky.oct"], work, env,
                        input=text, capture_output=True).stdout.decode()
            rgb = np.array([[float(v) for v in l.split()[:3]] for l in out.splitlines() if l.strip()])
            runs.append(179.0 * rgb @ LUM)
            print(f"{name} run {r}: {time.time() - t:.0f} s, mean {runs[-1].mean():.1f} lx", flush=True)
        runs = np.array(runs)
        mean, se = runs.mean(axis=0), runs.std(axis=0, ddof=1) / math.sqrt(RUNS)
        print(f"{name}: mean {mean.mean():.1f} lx, standard error {100 * np.sqrt((se**2).mean()) / mean.mean():.2f} % of the mean")
        for k, i in enumerate(idx):
            rows.append(f"{name},{i},{mean[k]:.4f},{se[k]:.4f}\n")
    with open(REF, "w") as f:
        f.write(f"# bench/radiance/sibenik_annual.py reference: {n} triangles, rtrace -I -h -u+ {REF_ARGS}, {RUNS} runs, "
                f"every {REF_STEP}th sensor of bench/radiance/sibenik_annual.pts; gendaylit -W -g 0.2 -O 0 + glow\n")
        f.write("hour,sensor,lux,stderr\n")
        f.writelines(rows)


def load_reference():
    out = {}
    with open(REF) as f:
        for line in f:
            if line.startswith("#") or line.startswith("hour,"):
                continue
            h, i, lux, se = line.strip().split(",")
            out.setdefault(h, []).append((int(i), float(lux), float(se)))
    return out


def score(values_by_hour):
    """Per hour: RMS of (value - reference) as % of the reference's mean,
    the bias in %, and the reference's own noise in % (its standard
    error, RMS over the sensors)."""
    ref = load_reference()
    out = {}
    for name, rows in ref.items():
        idx = np.array([r[0] for r in rows])
        lux = np.array([r[1] for r in rows])
        se = np.array([r[2] for r in rows])
        v = values_by_hour[name][idx]
        d = v - lux
        out[name] = (100 * math.sqrt((d**2).mean()) / lux.mean(), 100 * d.sum() / lux.sum(),
                     100 * math.sqrt((se**2).mean()) / lux.mean(), lux.mean())
    return out


def print_score(label, s):
    for name, (rms, bias, noise, mean) in s.items():
        print(f"{label} {name}: RMS {rms:.2f} % of the mean {mean:.1f} lx, bias {bias:+.2f} %, reference noise {noise:.2f} %")


def score_dir(folder):
    cols = {}
    with open(os.path.join(folder, "illuminance.csv")) as f:
        head = f.readline().strip().split(",")
        data = np.array([[float(v) for v in line.split(",")[4:]] for line in f])
    for name, mo, dy, hr, _, _ in S.HOURS:
        c = head.index(f"{mo:02}-{dy:02} {hr:02}") - 4
        cols[name] = data[:, c]
    print_score("twopass", score(cols))


def read_float(raw):
    end = raw.index(b"\n\n") + 2
    head = raw[:end].decode()
    nr = int(head.split("NROWS=")[1].split()[0])
    nc = int(head.split("NCOLS=")[1].split()[0])
    assert "FORMAT=float" in head, head
    return np.frombuffer(raw[end:], dtype=np.float32).reshape(nr, nc, 3)


def twophase():
    work = tempfile.mkdtemp()
    env = env_with(work)
    build(work, env)
    with open(os.path.join(work, "sibenik.oct"), "wb") as f:
        S.run(["oconv", "sibenik.rad"], work, env, stdout=f)
    with open(os.path.join(work, "sky.rad"), "w") as f:
        f.write(SKY_RECEIVER)
    pts = sensors()
    t = time.time()
    S.run(["epw2wea", S.EPW, "chicago.wea"], work, env)
    with open(os.path.join(work, "sky.mtx"), "wb") as f:
        S.run(["gendaymtx", "-m", "1", "-O0", "-r", "0", "-of", "chicago.wea"], work, env, stdout=f)
    t_sky = time.time() - t
    print(f"load average {os.getloadavg()}; epw2wea + gendaymtx {t_sky:.1f} s", flush=True)
    for name, q in TWO_PHASE.items():
        t = time.time()
        with open(os.path.join(work, "dc.mtx"), "wb") as f:
            S.run(["rfluxmtx", "-u+", "-I+", "-y", str(len(pts))] + q + ["-", "sky.rad", "-i", "sibenik.oct"],
                  work, env, input=rtrace_text(pts), stdout=f)
        t_dc = time.time() - t
        t = time.time()
        raw = S.run(["dctimestep", "-of", "dc.mtx", "sky.mtx"], work, env, capture_output=True).stdout
        t_step = time.time() - t
        E = 179.0 * read_float(raw) @ LUM
        cols = {h[0]: E[:, hour_column(*h[1:4])] for h in S.HOURS}
        print(f"two-phase {name} ({' '.join(q)}): rfluxmtx {t_dc:.1f} s, dctimestep {t_step:.1f} s, "
              f"total with the sky {t_dc + t_step + t_sky:.1f} s; load average {os.getloadavg()}", flush=True)
        print_score(f"two-phase {name}", score(cols))


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else ""
    if what == "reference":
        reference()
    elif what == "twophase":
        twophase()
    elif what == "score":
        score_dir(sys.argv[2])
    else:
        sys.exit("give reference, twophase or score DIR")
