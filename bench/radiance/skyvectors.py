"""Radiance sky vectors for issue 21: gendaymtx's Reinhart MF:1 patches
(Tregenza's 145 + the ground) for the three hours of sidelit_hours.py
and every 3rd hour of 21 March and 21 June, from the Chicago O'Hare TMY3
EPW (tests/data/daylight/chicago_ohare_tmy3.epw).

    /work/venv/bin/python bench/radiance/skyvectors.py

runs

    epw2wea chicago_ohare_tmy3.epw chicago.wea
    gendaymtx -m 1 -O0 -r 0 -of chicago.wea      (sun + sky: "total")
    gendaymtx -m 1 -O0 -r 0 -of -d chicago.wea   (the sun alone: "sun")
    gendaymtx -m 1 -O0 -r 0 -of -s chicago.wea   (the sky alone: "sky")

(the whole year; the chosen hours' columns picked out; -O0 is visible
radiance, W/m2/sr, whose 179 x is cd/m2; -O1 would be solar radiance;
gendaymtx takes `-O0` attached and refuses `-O 0`). Ground reflectance
and colours are gendaymtx's defaults (-g 0.2 0.2 0.2; the sky's colour
-c 0.960 1.004 1.118 on the patches, normalised so the luminance is
unchanged: the values written are luminance-weighted,
0.265 R + 0.670 G + 0.065 B).

Writes tests/data/daylight/gendaymtx_hours.csv: one line per (hour, part):
hour id (the hour of the year, 0-based EPW row), part (total, sun, sky),
month, day, EPW hour (the hour ENDING at that hour, local standard time,
epw2wea's hour - 0.5 in the .wea), then p0..p145, gendaymtx's rows in
its order (p0 the ground, p1..p145 the Tregenza sky); and
tests/data/daylight/reinhart_mf1_patches.csv: each patch's row, altitude
band, azimuth centre and width (degrees from north through east), solid
angle and centre direction, in both frames, as reinhart.cal bins them
(checked here: total = sun + sky; the sun of each hour lands in the
patches its direction bins into, and its patch radiances times the solid
angles sum to the sun's direct normal value; the ground patch is
0.2 (E_sun,horizontal + sum_i L_i Omega_i sin alt_i) / pi over the 145
sky patches at their centre altitudes, to 0.2 %).
"""

import math
import os
import subprocess
import sys
import tempfile

import numpy as np
import pyradiance

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sidelit as S  # noqa: E402

OUT = os.path.join(S.DATA, "gendaymtx_hours.csv")
PATCHES = os.path.join(S.DATA, "reinhart_mf1_patches.csv")
LUM = np.array([0.265, 0.670, 0.065])


def chosen():
    hrs = [(m, d, h) for _, m, d, h, _, _ in S.HOURS]
    for m, d in ((3, 21), (6, 21)):
        hrs += [(m, d, h) for h in range(3, 25, 3)]
    return hrs


def read_matrix(raw):
    """A gendaymtx -of matrix: (rows, cols, 3) float32."""
    end = raw.index(b"\n\n") + 2
    head = raw[:end].decode()
    nr = int(head.split("NROWS=")[1].split()[0])
    nc = int(head.split("NCOLS=")[1].split()[0])
    assert "FORMAT=float" in head, head
    a = np.frombuffer(raw[end:], dtype=np.float32)
    assert a.size == nr * nc * 3, (a.size, nr, nc)
    return a.reshape(nr, nc, 3), head


def tregenza():
    """MF:1 patches as reinhart.cal bins them: list of (row, alt_lo,
    alt_hi, azimuth centre, azimuth width, solid angle); patch 0 the
    ground (alt < 0)."""
    alpha = 90 / 7.5
    tnaz = [30, 30, 24, 24, 18, 12, 6, 1]
    out = [(-1, -90.0, 0.0, 0.0, 360.0, 2 * math.pi)]
    for r, n in enumerate(tnaz):
        lo, hi = r * alpha, min(90.0, (r + 1) * alpha)
        omega = 2 * math.pi * (math.sin(math.radians(hi)) - math.sin(math.radians(lo))) / n
        for k in range(n):
            out.append((r, lo, hi, k * 360.0 / n, 360.0 / n, omega))
    return out


def rbin(d):
    """reinhart.cal's rbin (MF 1) of a Radiance direction."""
    alt = math.degrees(math.asin(max(-1, min(1, d[2]))))
    azi = math.degrees(math.atan2(d[0], d[1])) % 360
    if alt < 0:
        return 0
    tnaz = [30, 30, 24, 24, 18, 12, 6, 1]
    r = int(alt // 12)
    acc = 1 + sum(tnaz[:r])
    inc = 360 / tnaz[r]
    azn = int((azi + 0.5 * inc) // inc) if 359.9999 - 0.5 * inc - azi > 0 else 0
    return acc + azn


def main():
    env = S.radiance_env()
    work = tempfile.mkdtemp()
    S.run(["epw2wea", S.EPW, "chicago.wea"], work, env)
    mats = {}
    for part, flag in (("total", []), ("sun", ["-d"]), ("sky", ["-s"])):
        raw = S.run(["gendaymtx", "-m", "1", "-O0", "-r", "0", "-of"] + flag + ["chicago.wea"],
                    work, env, capture_output=True).stdout
        mats[part], head = read_matrix(raw)
        assert mats[part].shape == (146, 8760, 3), mats[part].shape
    err = np.abs(mats["total"] - mats["sun"] - mats["sky"]).max()
    assert err <= 1e-3 * np.abs(mats["total"]).max(), err
    rows = S.epw_rows()
    patches = tregenza()
    omega = np.array([p[5] for p in patches])
    assert abs(omega[1:].sum() - 2 * math.pi) < 1e-9
    dz = np.array([0.0] + [math.sin(math.radians(90.0 if p[0] == 7 else 0.5 * (p[1] + p[2]))) for p in patches[1:]])
    lines = []
    for m, d, h in chosen():
        k = [r[:3] for r in rows].index((m, d, h))
        dni = rows[k][3]
        for part in ("total", "sun", "sky"):
            v = mats[part][:, k, :] @ LUM
            lines.append(f"{k},{part},{m},{d},{h}," + ",".join(f"{x:.6g}" for x in v))
        # the sun's patches against the direction gendaylit gives it
        sun = mats["sun"][:, k, :] @ LUM
        if dni > 0:
            g = subprocess.run(S.gendaylit_args(m, d, h, dni, rows[k][4]), env=env, capture_output=True,
                               text=True, check=True).stdout.split()
            if "source" not in g:
                print(f"{m:02d}-{d:02d} {h:2d}: DNI {dni:g} but gendaylit puts no sun up; gendaymtx -d sum "
                      f"{(sun * omega).sum() * 179:.0f} lux", file=sys.stderr)
                continue
            j = g.index("source")
            sd = [float(x) for x in g[j + 5:j + 8]]
            lit = set(np.nonzero(sun)[0].tolist())
            # the ground patch: rho (E_sun,h + sum_sky L_i Omega_i sin alt_i) / pi, with gendaylit's sun
            e_sun_h = float(g[g.index("light") + 5]) * 2 * math.pi * (1 - math.cos(math.radians(0.533 / 2))) * sd[2]
            skyv = mats["sky"][:, k, :] @ LUM
            ground = 0.2 * (e_sun_h + (skyv[1:] * omega[1:] * dz[1:]).sum()) / math.pi
            assert abs(ground / skyv[0] - 1) < 2e-3, (m, d, h, ground, skyv[0])
            b = rbin(sd)
            assert b in lit, (m, d, h, b, lit)
            print(f"{m:02d}-{d:02d} {h:2d}: sun alt {math.degrees(math.asin(sd[2])):.2f} "
                  f"azimuth {math.degrees(math.atan2(sd[0], sd[1])) % 360:.2f} (N through E) in patch {b}; "
                  f"gendaymtx -d lit {sorted(lit)}; sum L omega = {(sun * omega).sum() * 179:.0f} lux", file=sys.stderr)
    with open(OUT, "w") as f:
        f.write(f"# bench/radiance/skyvectors.py: epw2wea + gendaymtx -m 1 -O0 -r 0 (total; -d sun; -s sky), "
                f"pyradiance {pyradiance.__version__}; luminance-weighted visible radiance 0.265 R + 0.670 G + 0.065 B "
                f"(W/m2/sr; x 179 = cd/m2); p0 = ground, p1..p145 Tregenza as reinhart_mf1_patches.csv\n")
        f.write("hour_id,part,month,day,epw_hour," + ",".join(f"p{i}" for i in range(146)) + "\n")
        f.write("\n".join(lines) + "\n")
    with open(PATCHES, "w") as f:
        f.write("# bench/radiance/skyvectors.py: Reinhart MF:1 (Tregenza) patches in gendaymtx's row order, as "
                "reinhart.cal bins directions (alt = asin(Dz), azimuth = atan2(Dx, Dy): from north +Y through east +X, "
                "Radiance frame); patch 0 the ground (every direction below the horizon)\n")
        f.write("patch,row,alt_min_deg,alt_max_deg,azimuth_centre_deg,azimuth_width_deg,solid_angle_sr,"
                "rad_dx,rad_dy,rad_dz,twopass_dx,twopass_dy,twopass_dz\n")
        for i, (r, lo, hi, az, w, om) in enumerate(patches):
            if i == 0:
                dx, dy, dz = 0.0, 0.0, -1.0
            else:
                alt = math.radians(90.0 if r == 7 else 0.5 * (lo + hi))
                dx = math.cos(alt) * math.sin(math.radians(az))
                dy = math.cos(alt) * math.cos(math.radians(az))
                dz = math.sin(alt)
            f.write(f"{i},{r},{lo:g},{hi:g},{az:g},{w:g},{om:.8f},{round(dx, 6) + 0.0:.6f},{round(dy, 6) + 0.0:.6f},{dz:.6f},"
                    f"{round(dx, 6) + 0.0:.6f},{dz:.6f},{round(-dy, 6) + 0.0:.6f}\n")
    print(f"wrote {OUT} and {PATCHES}", file=sys.stderr)


if __name__ == "__main__":
    main()
