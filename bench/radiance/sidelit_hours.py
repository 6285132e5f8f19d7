"""Radiance point-in-time reference for issue 21: the side-lit room of
tests/data/daylight/sidelit.toml (bench/radiance/sidelit.py builds its
polygons) under the Perez all-weather sky of three hours of the Chicago
O'Hare TMY3 year (tests/data/daylight/chicago_ohare_tmy3.epw), at the
100 sensors of tests/data/daylight/sidelit.pts.

    /work/venv/bin/python bench/radiance/sidelit_hours.py

For each hour (sidelit.HOURS: EPW record MM-DD h, the hour ENDING at h:00
local standard time, so the sky of h - 0.5, as epw2wea):

    gendaylit MM DD h-0.5 -a 41.98 -o 87.92 -m 90 -W DNI DHI -g 0.2 -O 0

(-O 0: visible radiance, W/m2/sr, whose 179 x is cd/m2; -O 1 would be
SOLAR radiance, whose horizontal integral is the DHI in W/m2, and 179 x
it is not lux), followed by the sky and ground glow of gendaylit's
manual page:

    skyfunc glow sky_glow 0 0 4 1 1 1 0
    sky_glow source sky 0 0 4 0 0 1 180
    skyfunc glow ground_glow 0 0 4 1 1 1 0
    ground_glow source ground 0 0 4 0 0 -1 180

then `oconv sky.rad room.rad` and RUNS runs of

    rtrace -I -h -u+ -ab 7 -ad 4096 -aa 0 -lw 1e-5 sky.oct < sensors

(no ambient cache, uncorrelated sampling: independent runs). Lux =
179 (0.265 R + 0.670 G + 0.065 B). The direct sun alone: the gendaylit
`light`/`source` sun only (no sky, no glow) in its own octree and

    rtrace -I -h -ab 0 -dj 0 -dt 0 -dc 1 sun.oct < sensors

(deterministic; checked against the geometric answer E_n cos(theta) if
the ray to the sun's centre leaves through the opening, else 0).

Writes tests/data/daylight/radiance_hours.csv (per hour and sensor: the
total lux, its standard error over the runs, the direct-sun lux) and
tests/data/daylight/gendaylit_hours.txt (what gendaylit printed at -O 0,
1 and 2, and the terms read out of it).
"""

import math
import os
import subprocess
import sys
import tempfile
import time

import pyradiance

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sidelit as S  # noqa: E402

OUT = os.path.join(S.DATA, "radiance_hours.csv")
TXT = os.path.join(S.DATA, "gendaylit_hours.txt")
RUNS = 8
RTRACE = ["rtrace", "-I", "-h", "-u+", "-ab", "7", "-ad", "4096", "-aa", "0", "-lw", "1e-5"]
SUN_OMEGA = 2 * math.pi * (1 - math.cos(math.radians(0.533 / 2)))


def parse_gendaylit(text):
    """Sun radiance (r), direction, cone angle, and the 10 skyfunc reals."""
    tok = [l for l in text.split("\n") if not l.startswith("#")]
    words = " ".join(tok).split()
    i = words.index("solar") if "solar" in words else None
    out = {"comments": [l for l in text.split("\n") if l.startswith("#")]}
    k = words.index("light")
    out["sun_radiance"] = float(words[k + 5])  # 'light solar 0 0 3 r g b'
    k = words.index("source")
    out["sun_dir"] = [float(w) for w in words[k + 5:k + 8]]
    out["sun_angle"] = float(words[k + 8])
    k = words.index("perezlum.cal")
    n = int(words[k + 2])
    out["skyfunc"] = [float(w) for w in words[k + 3:k + 3 + n]]
    return out


def perez_integrals(args, n=400):
    """perezlum.cal's skybright over the sphere, by the midpoint rule in
    (cos theta, phi), n x 2n per hemisphere: (the cos-weighted integral of
    the Perez term alone over the upper hemisphere, A1 (1 + A3 e^(A4/Dz))
    (1 + A5 e^(A6 gamma) + A7 cos^2 gamma), Dz clamped at 0.01 as there;
    the same of skybright itself, which blends the sky into the ground
    brightness A2 near the horizon, wmean((Dz+1.01)^10, sky,
    (Dz+1.01)^-10, A2); and skybright's cos-weighted integral over the
    LOWER hemisphere, what a downward-facing plane receives)."""
    a1, a2, a3, a4, a5, a6, a7, sx, sy, sz = args

    def sky(dx, dy, dz):
        cg = max(-1.0, min(1.0, dx * sx + dy * sy + dz * sz))
        dzz = max(dz, 0.01)
        return a1 * (1 + a3 * math.exp(a4 / dzz)) * (1 + a5 * math.exp(a6 * math.acos(cg)) + a7 * cg * cg)

    def bright(dx, dy, dz):
        wa, wb = (dz + 1.01) ** 10, (dz + 1.01) ** -10
        return (wa * sky(dx, dy, dz) + wb * a2) / (wa + wb)

    perez = up = down = 0.0
    for i in range(n):
        c = (i + 0.5) / n
        s = math.sqrt(1 - c * c)
        for j in range(2 * n):
            ph = 2 * math.pi * (j + 0.5) / (2 * n)
            dx, dy = s * math.cos(ph), s * math.sin(ph)
            p = sky(dx, dy, c)
            wa, wb = (c + 1.01) ** 10, (c + 1.01) ** -10
            perez += p * c
            up += (wa * p + wb * a2) / (wa + wb) * c
            down += bright(dx, dy, -c) * c
    w = (1.0 / n) * (math.pi / n)
    return perez * w, up * w, down * w


def geometric_sun(p, d, e_n):
    """Direct sun on an up-facing sensor at p (Radiance frame): E_n cos if
    the ray p + t d crosses the window plane y = 0 inside the opening."""
    if d[2] <= 0 or d[1] >= 0:
        return 0.0
    t = -p[1] / d[1]
    x, z = p[0] + t * d[0], p[2] + t * d[2]
    if 0.5 < x < 3.5 and 0.9 < z < 2.4:
        return e_n * d[2]
    return 0.0


def lux_lines(out, n):
    vals = []
    for line in out.split("\n"):
        v = line.split()
        if len(v) == 3:
            vals.append(S.lux(*map(float, v)))
    assert len(vals) == n, out
    return vals


def main():
    env = S.radiance_env()
    work = tempfile.mkdtemp()
    with open(os.path.join(work, "room.rad"), "w") as f:
        f.write(S.room_rad())
    pts, text = S.sensors()
    rpts = [S.rad(p[:3]) for p in pts]
    rows, report = [], []
    timings = {}
    for name, mo, dy, hr, dni, dhi in S.HOURS:
        rec = S.epw_record(mo, dy, hr)
        assert rec[3:] == (dni, dhi), rec
        outs = {}
        for o in (0, 1, 2):
            args = S.gendaylit_args(mo, dy, hr, dni, dhi, out=o)
            outs[o] = subprocess.run(args, env=env, check=True, capture_output=True, text=True).stdout
        g = parse_gendaylit(outs[0])
        g1 = parse_gendaylit(outs[1])
        g2 = parse_gendaylit(outs[2])
        with open(os.path.join(work, "sky.rad"), "w") as f:
            f.write(outs[0] + S.SKY_GLOW)
        sun_only = "\n".join(
            l for l in outs[0].split("void brightfunc")[0].split("\n") if not l.startswith("#")
        )
        with open(os.path.join(work, "sun.rad"), "w") as f:
            f.write(sun_only + "\n")
        for oct_, src in (("sky.oct", "sky.rad"), ("sun.oct", "sun.rad")):
            with open(os.path.join(work, oct_), "wb") as f:
                S.run(["oconv", src, "room.rad"], work, env, stdout=f)
        t0 = time.time()
        runs = []
        for _ in range(RUNS):
            out = S.run(RTRACE + ["sky.oct"], work, env, input=text.encode(), capture_output=True).stdout.decode()
            runs.append(lux_lines(out, len(pts)))
        timings[name] = (time.time() - t0) / RUNS
        out = S.run(["rtrace", "-I", "-h", "-ab", "0", "-dj", "0", "-dt", "0", "-dc", "1", "sun.oct"],
                    work, env, input=text.encode(), capture_output=True).stdout.decode()
        sun = lux_lines(out, len(pts))
        e_n = 179.0 * g["sun_radiance"] * SUN_OMEGA  # direct normal illuminance, lux
        for k, p in enumerate(rpts):
            geo = geometric_sun(p, g["sun_dir"], e_n)
            assert abs(geo - sun[k]) <= 1e-3 * e_n, (name, k, geo, sun[k])
        for k, p in enumerate(pts):
            vals = [r[k] for r in runs]
            mean = sum(vals) / RUNS
            sd = math.sqrt(sum((x - mean) ** 2 for x in vals) / (RUNS - 1))
            rows.append((name, mo, dy, hr, k, p, mean, sd / math.sqrt(RUNS), sun[k]))
        # gendaylit's terms
        a = g["skyfunc"]
        hz, hz_up, hz_down = perez_integrals(a)
        hz1 = perez_integrals(g1["skyfunc"], n=200)[0]
        report.append(f"=== {name}: EPW record {mo:02d}-{dy:02d} hour {hr} (the hour ending {hr}:00 LST), "
                      f"DNI {dni:g} W/m2, DHI {dhi:g} W/m2; sky of {hr - 0.5} LST ===")
        for o in (0, 1, 2):
            report.append(f"--- gendaylit output, -O {o} "
                          f"({['visible radiance W/m2/sr (x 179 = cd/m2)', 'solar radiance W/m2/sr', 'luminance cd/m2'][o]}):")
            report.append(outs[o].rstrip("\n"))
        sd_ = g["sun_dir"]
        alt = math.degrees(math.asin(sd_[2]))
        az_n = math.degrees(math.atan2(sd_[0], sd_[1])) % 360
        report.append("--- terms (read from the -O 0 output unless marked):")
        report.append(f"sun direction (Radiance frame: x east, y north, z up): {sd_[0]:.6f} {sd_[1]:.6f} {sd_[2]:.6f}")
        report.append(f"  twopass frame (x east, y up, z south): {sd_[0]:.6f} {sd_[2]:.6f} {-sd_[1]:.6f}")
        report.append(f"sun altitude {alt:.4f} deg; azimuth {az_n:.4f} deg from north through east "
                      f"(gendaylit's printed azimuth is from SOUTH, positive WEST: {az_n - 180:.4f})")
        report.append(f"sun: source angle {g['sun_angle']} deg (solid angle {SUN_OMEGA:.6e} sr); radiance "
                      f"{g['sun_radiance']:.4e} W/m2/sr visible (-O 0), {g1['sun_radiance']:.4e} W/m2/sr solar (-O 1), "
                      f"{g2['sun_radiance']:.4e} cd/m2 (-O 2)")
        report.append(f"  direct normal: {g1['sun_radiance'] * SUN_OMEGA:.2f} W/m2 solar (EPW {dni:g}), "
                      f"{e_n:.1f} lux (luminous efficacy {e_n / dni if dni else float('nan'):.2f} lm/W)")
        report.append(f"  direct horizontal illuminance: {e_n * sd_[2]:.1f} lux")
        report.append("skyfunc args (perezlum.cal A1..A10): " + " ".join(f"{x:g}" for x in a))
        report.append(f"  A1 diffuse normalisation {a[0]:g} W/m2/sr visible (-O 1: {g1['skyfunc'][0]:g} solar, "
                      f"-O 2: {g2['skyfunc'][0]:g} cd/m2)")
        report.append(f"  A2 ground brightness {a[1]:g} W/m2/sr visible (-O 1: {g1['skyfunc'][1]:g}, -O 2: {g2['skyfunc'][1]:g})")
        report.append(f"  A3..A7 Perez a b c d e: {' '.join(f'{x:.6f}' for x in a[2:7])}")
        eps = [l for l in g["comments"] if "epsilon" in l]
        report.append(f"  Perez parameters (gendaylit's comment): {eps[0] if eps else '?'}")
        report.append(f"the Perez term over the sky hemisphere, cos-weighted (midpoint rule, 400 x 800): "
                      f"{hz:.4f} W/m2 visible = {179 * hz:.1f} lux diffuse horizontal; -O 1: {hz1:.3f} W/m2 solar (EPW DHI {dhi:g})")
        report.append(f"  skybright as rendered (with perezlum.cal's horizon blend into A2): upper hemisphere "
                      f"{179 * hz_up:.1f} lux on an upward plane; lower hemisphere {179 * hz_down:.1f} lux on a downward "
                      f"plane (A2 pi = {179 * math.pi * a[1]:.1f} lux)")
        report.append(f"  ground glow check: A2 pi = {a[1] * math.pi * 179:.1f} lux = ground reflectance x global horizontal "
                      f"({(179 * hz + e_n * sd_[2]) * S.GROUND:.1f} lux from the two lines above)")
        report.append("")
    with open(OUT, "w") as f:
        f.write(f"# bench/radiance/sidelit_hours.py: gendaylit MM DD h-0.5 -a {S.LAT} -o {S.LON_WEST} -m {S.MERIDIAN_WEST:g} "
                f"-W DNI DHI -g {S.GROUND} -O 0 + sky/ground glow; {' '.join(RTRACE)}, {RUNS} runs (stderr = sd/sqrt(runs)); "
                f"direct_sun_lux: the sun alone, rtrace -I -ab 0 -dj 0 -dt 0 -dc 1; lux = 179 (0.265 R + 0.670 G + 0.065 B); "
                f"pyradiance {pyradiance.__version__}; sensors in sidelit.pts order, twopass frame\n")
        f.write("hour,month,day,epw_hour,sensor,x,y,z,lux,stderr,direct_sun_lux\n")
        for name, mo, dy, hr, k, p, mean, se, sun in rows:
            f.write(f"{name},{mo},{dy},{hr},{k},{p[0]:g},{p[1]:g},{p[2]:g},{mean:.3f},{se:.3f},{sun:.3f}\n")
    with open(TXT, "w") as f:
        f.write("# bench/radiance/sidelit_hours.py: what gendaylit printed for the three hours of radiance_hours.csv, "
                f"pyradiance {pyradiance.__version__}; site 41.98 N 87.92 W, meridian 90 W, ground reflectance 0.2\n\n")
        f.write("\n".join(report) + "\n")
    for name, t in timings.items():
        print(f"{name}: {t:.1f} s per rtrace run", file=sys.stderr)
    print(f"wrote {OUT} and {TXT}", file=sys.stderr)



if __name__ == "__main__":
    main()
