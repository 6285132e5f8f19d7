"""Radiance annual two-phase (daylight coefficient) reference for issue 21:
the side-lit room of tests/data/daylight/sidelit.toml, its 100 sensors
(tests/data/daylight/sidelit.pts), the Chicago O'Hare TMY3 year.

    /work/venv/bin/python bench/radiance/sidelit_annual.py

Steps (each timed, wall clock; the machine is 2 shared cores, every
program single-process):

 1. epw2wea chicago_ohare_tmy3.epw chicago.wea
 2. gendaymtx -m 1 -O0 -r 0 -of chicago.wea > sky.mtx
    (146 rows: the ground, then Tregenza's 145; 8760 columns; -O0 visible
    radiance, the unit whose 179 x is lux)
 3. for each quality setting Q (SETTINGS):
        oconv room.rad > room.oct
        rfluxmtx -u+ -I+ -y 100 Q - sky.rad -i room.oct < sensors > dc.mtx
    where sky.rad is Honeybee's SkyDome receiver:
        #@rfluxmtx h=u u=Y          (the ground: one bin)
        void glow ground_glow 0 0 4 1 1 1 0
        ground_glow source ground 0 0 4 0 0 -1 180
        #@rfluxmtx h=r1 u=Y         (the sky: Reinhart MF 1)
        void glow sky_glow 0 0 4 1 1 1 0
        sky_glow source sky 0 0 4 0 0 1 180
    (rfluxmtx turns these into `rcontrib -bn 1 -b 0 -m ground_glow -f
    reinhartb.cal -p MF=1,rNx=0,rNy=0,rNz=-1,Ux=0,Uy=1,Uz=0,RHS=+1 -bn
    Nrbins -b rbin -m sky_glow`: columns in gendaymtx's row order)
 4.     dctimestep -of dc.mtx sky.mtx > ill.mtx   (100 x 8760, RGB)
 5. lux = 179 (0.265 R + 0.670 G + 0.065 B); the metrics below in Python.

Direct sun (ASE, direct_sun_hours): from the sun positions themselves,
not from gendaymtx -d (which spreads each sun over 4 patches some 12-20
degrees wide, too coarse for a sun patch on the floor): for every
hour of the year with DNI > 0 and the sun up, gendaylit's sun (the same command as
sidelit_hours.py: direction and visible radiance L_sun) as a `light`
source of radiance 1 and 0.533 degrees, all of them in one octree with
the room, and one run of
        rcontrib -I+ -h -ab 0 -dj 0 -dt 0 -dc 1 -M suns.mod sun.oct < sensors
(-ab 0: no interreflection, as LM-83 asks); lux = 179 L_sun x each sun's
contribution. (Hours where gendaymtx still puts a sun in the horizon
band though gendaylit finds it below the horizon, near sunrise and
sunset, get no direct sun here.)

Occupied hours: 08:00-18:00 local standard time every day, the EPW
records of hours 9..18 (hour h is the hour ENDING at h:00; the first
occupied record starts at 08:00, the last ends at 18:00), i.e. 0-based
data rows 24 d + 8 .. 24 d + 17 of each day d: 3650 hours. No blinds
(LM-83's blind operation is not modelled), no glass (the opening is a
hole).

    DA300       = % of occupied hours with E >= 300 lux
    UDI100_2000 = % of occupied hours with 100 <= E <= 2000 lux
    direct_sun_hours = occupied hours with direct-sun-only E >= 1000 lux
    sDA300_50   = % of sensors with DA300 >= 50
    ASE1000_250 = % of sensors with direct_sun_hours >= 250

Two ways to sum the hours, both written:
  two_phase: E = dctimestep(dc.mtx, sky.mtx), the plain two-phase
    method, where gendaymtx has spread each sun over the 4 patches
    nearest it (12-20 degrees wide): sun patches on the floor are smeared;
  sun_exact: E = two_phase - dctimestep(dc_direct.mtx, sun.mtx) +
    direct sun, with sun.mtx = gendaymtx -m 1 -O0 -r 0 -of -d (the suns
    alone) and dc_direct.mtx from the room made black (plastic 0 0 0,
    rfluxmtx -I+ -y 100 DIRECT): the smeared direct sun swapped for the
    exact one (Pollination's annual-daylight recipe: total sky - direct
    sky + direct sunlight); the interreflected sun stays smeared.

Each quality setting Q is run REPEATS times (-u+; rcontrib seeds from the
clock, hence a 1.1 s pause between runs), each run compared with the
point-in-time rtrace results of tests/data/daylight/radiance_hours.csv at
its three hours (RMS over the 100 sensors, lux and % of the rtrace mean;
the run-to-run noise as the RMS over sensors of the per-sensor standard
deviation). The per-sensor metrics file is from the first run of the
finest setting (the last of SETTINGS).

Writes tests/data/daylight/radiance_annual.csv and
tests/data/daylight/radiance_annual_summary.json.
"""

import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import pyradiance

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sidelit as S  # noqa: E402

OUT = os.path.join(S.DATA, "radiance_annual.csv")
SUMMARY = os.path.join(S.DATA, "radiance_annual_summary.json")
HOURS_CSV = os.path.join(S.DATA, "radiance_hours.csv")
REPEATS = 3
SETTINGS = {
    "ab3_ad512": ["-ab", "3", "-ad", "512", "-lw", "2e-4"],
    "ab5_ad1024": ["-ab", "5", "-ad", "1024", "-lw", "1e-4"],
    "ab7_ad8192": ["-ab", "7", "-ad", "8192", "-lw", "1e-5"],
}
DIRECT = ["-ab", "1", "-ad", "65536", "-lw", "1e-6"]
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


def occupied_rows():
    return [24 * d + h for d in range(365) for h in range(8, 18)]


def read_float(raw):
    end = raw.index(b"\n\n") + 2
    head = raw[:end].decode()
    nr = int(head.split("NROWS=")[1].split()[0])
    nc = int(head.split("NCOLS=")[1].split()[0])
    assert "FORMAT=float" in head, head
    return np.frombuffer(raw[end:], dtype=np.float32).reshape(nr, nc, 3)


def timed(steps, name, args, cwd, env, **kw):
    t0 = time.time()
    r = S.run(args, cwd, env, **kw)
    steps[name] = round(time.time() - t0, 2)
    print(f"{name}: {steps[name]} s", file=sys.stderr)
    return r


def metrics(E, Esun, occ):
    e = E[:, occ]
    da = 100.0 * (e >= 300).mean(axis=1)
    udi = 100.0 * ((e >= 100) & (e <= 2000)).mean(axis=1)
    dsh = (Esun[:, occ] >= 1000).sum(axis=1)
    return da, udi, dsh, float(100.0 * (da >= 50).mean()), float(100.0 * (dsh >= 250).mean())


def main():
    env = S.radiance_env()
    work = tempfile.mkdtemp()
    pts, text = S.sensors()
    n = len(pts)
    with open(os.path.join(work, "room.rad"), "w") as f:
        f.write(S.room_rad())
    with open(os.path.join(work, "sky.rad"), "w") as f:
        f.write(SKY_RECEIVER)
    steps = {}
    timed(steps, "epw2wea", ["epw2wea", S.EPW, "chicago.wea"], work, env)
    with open(os.path.join(work, "sky.mtx"), "wb") as f:
        timed(steps, "gendaymtx", ["gendaymtx", "-m", "1", "-O0", "-r", "0", "-of", "chicago.wea"], work, env, stdout=f)
    with open(os.path.join(work, "room.oct"), "wb") as f:
        S.run(["oconv", "room.rad"], work, env, stdout=f)
    occ = occupied_rows()
    assert len(occ) == 3650
    rows = S.epw_rows()
    assert all(9 <= rows[k][2] <= 18 for k in occ)

    # direct sun from the sun positions
    t0 = time.time()
    suns, mods = [], []
    sun_lum = {}
    for k in range(8760):
        m, d, h, dni, dhi = rows[k]
        if dni <= 0:
            continue
        g = subprocess.run(S.gendaylit_args(m, d, h, dni, dhi), env=env, capture_output=True,
                           text=True, check=True).stdout.split()
        if "source" not in g:
            continue
        j = g.index("source")
        sd = [float(x) for x in g[j + 5:j + 8]]
        L = float(g[g.index("light") + 5])
        if L <= 0:
            continue
        name = f"sol{k}"
        suns.append(f"void light {name} 0 0 3 1 1 1\n{name} source sun{k} 0 0 4 {sd[0]} {sd[1]} {sd[2]} 0.533\n")
        mods.append(name)
        sun_lum[k] = L
    steps["gendaylit_suns"] = round(time.time() - t0, 2)
    with open(os.path.join(work, "suns.rad"), "w") as f:
        f.write("".join(suns))
    with open(os.path.join(work, "suns.mod"), "w") as f:
        f.write("\n".join(mods) + "\n")
    with open(os.path.join(work, "sun.oct"), "wb") as f:
        S.run(["oconv", "suns.rad", "room.rad"], work, env, stdout=f)
    out = timed(steps, "rcontrib_suns",
                ["rcontrib", "-I+", "-h", "-fa", "-ab", "0", "-dj", "0", "-dt", "0", "-dc", "1", "-M", os.path.join(work, "suns.mod"), "sun.oct"],
                work, env, input=text.encode(), capture_output=True).stdout.decode()
    vals = np.array([[float(x) for x in l.split()] for l in out.strip().split("\n")])
    assert vals.shape == (n, 3 * len(mods)), vals.shape
    contrib = vals.reshape(n, len(mods), 3) @ LUM
    Esun = np.zeros((n, 8760))
    for c, name in enumerate(mods):
        k = int(name[3:])
        Esun[:, k] = 179.0 * sun_lum[k] * contrib[:, c]
    n_occ_sun = sum(1 for k in occ if k in sun_lum)
    print(f"{len(mods)} sun hours, {n_occ_sun} occupied", file=sys.stderr)

    sky_raw = open(os.path.join(work, "sky.mtx"), "rb").read()
    sky = read_float(sky_raw)
    assert sky.shape == (146, 8760, 3)
    # the "sun-exact" variant (as Pollination's annual-daylight recipe):
    # E_total - E_direct(smeared sun) + E_sun(exact), where E_direct is
    # the sun-only sky (gendaymtx -d) through a direct-only DC (the room
    # black, -ab 1)
    with open(os.path.join(work, "sun.mtx"), "wb") as f:
        timed(steps, "gendaymtx_d", ["gendaymtx", "-m", "1", "-O0", "-r", "0", "-of", "-d", "chicago.wea"], work, env,
              stdout=f, stderr=subprocess.DEVNULL)
    with open(os.path.join(work, "black.rad"), "w") as f:
        for line in S.room_rad().split("\n"):
            w = line.split()
            f.write((f"void plastic {w[2]} 0 0 5 0 0 0 0 0" if w[:2] == ["void", "plastic"] else line) + "\n")
    with open(os.path.join(work, "black.oct"), "wb") as f:
        S.run(["oconv", "black.rad"], work, env, stdout=f)
    with open(os.path.join(work, "dc_direct.mtx"), "wb") as f:
        timed(steps, "rfluxmtx_direct", ["rfluxmtx", "-I+", "-y", str(n)] + DIRECT + ["-", "sky.rad", "-i", "black.oct"],
              work, env, input=text.encode(), stdout=f)
    raw = timed(steps, "dctimestep_direct", ["dctimestep", "-of", "dc_direct.mtx", "sun.mtx"], work, env,
                capture_output=True).stdout
    Edir = 179.0 * (read_float(raw) @ LUM)

    # the point-in-time references
    ref = {}
    with open(HOURS_CSV) as f:
        for r in csv.DictReader(l for l in f if not l.startswith("#")):
            ref.setdefault((r["hour"], int(r["month"]), int(r["day"]), int(r["epw_hour"])), []).append(
                (float(r["lux"]), float(r["stderr"]), float(r["direct_sun_lux"])))
    results = {}
    hour_keys = sorted(ref)
    hour_rows = {key: [r[:3] for r in rows].index(key[1:]) for key in hour_keys}
    for sname, q in SETTINGS.items():
        cols = {"two_phase": [], "sun_exact": []}
        per_run = []
        for rep in range(REPEATS):
            dc = f"dc_{sname}_{rep}.mtx"
            time.sleep(1.1)  # rcontrib seeds its random numbers from the clock (seconds)
            with open(os.path.join(work, dc), "wb") as f:
                timed(steps, f"rfluxmtx_{sname}_run{rep}",
                      ["rfluxmtx", "-u+", "-I+", "-y", str(n)] + q + ["-", "sky.rad", "-i", "room.oct"],
                      work, env, input=text.encode(), stdout=f)
            raw = timed(steps, f"dctimestep_{sname}_run{rep}", ["dctimestep", "-of", dc, "sky.mtx"], work, env,
                        capture_output=True).stdout
            E2 = 179.0 * (read_float(raw) @ LUM)
            assert E2.shape == (n, 8760)
            Ex = E2 - Edir + Esun
            t0 = time.time()
            da, udi, dsh, sda, ase = metrics(E2, Esun, occ)
            dax, udix, _, sdax, _ = metrics(Ex, Esun, occ)
            steps[f"metrics_{sname}_run{rep}"] = round(time.time() - t0, 2)
            per_run.append({"sDA300_50": sda, "ASE1000_250": ase, "mean_DA300": round(float(da.mean()), 3),
                            "mean_UDI100_2000": round(float(udi.mean()), 3), "sun_exact_sDA300_50": sdax,
                            "sun_exact_mean_DA300": round(float(dax.mean()), 3),
                            "sun_exact_mean_UDI100_2000": round(float(udix.mean()), 3)})
            print(sname, rep, per_run[-1], file=sys.stderr)
            if rep == 0:
                first = (da, udi, dsh, dax, udix)
            for variant, E in (("two_phase", E2), ("sun_exact", Ex)):
                cols[variant].append(np.stack([E[:, hour_rows[key]] for key in hour_keys], axis=1))
        vs = {}
        for variant in cols:
            c = np.stack(cols[variant])  # repeat, sensor, hour
            vs[variant] = {}
            for j, key in enumerate(hour_keys):
                rv = ref[key]
                lux = np.array([r[0] for r in rv])
                se = np.array([r[1] for r in rv])
                sun = np.array([r[2] for r in rv])
                k = hour_rows[key]
                rms = [float(np.sqrt(((c[r, :, j] - lux) ** 2).mean())) for r in range(REPEATS)]
                mean = c[:, :, j].mean(axis=0)
                noise = float(np.sqrt((c[:, :, j].std(axis=0, ddof=1) ** 2).mean()))
                diff0 = c[0, :, j] - lux
                vs[variant][key[0]] = {
                    "epw_row": k,
                    "rtrace_mean_lux": round(float(lux.mean()), 2),
                    "rtrace_rms_stderr_lux": round(float(np.sqrt((se ** 2).mean())), 2),
                    "rms_lux_per_run": [round(x, 2) for x in rms],
                    "rms_percent_of_mean_per_run": [round(100 * x / float(lux.mean()), 3) for x in rms],
                    "rms_percent_of_mean": round(100 * float(np.mean(rms)) / float(lux.mean()), 3),
                    "rms_relative_percent_run0": round(float(100 * np.sqrt(((diff0 / lux) ** 2).mean())), 3),
                    "max_abs_relative_percent_run0": round(float(100 * np.abs(diff0 / lux).max()), 3),
                    "mean_bias_lux": round(float((mean - lux).mean()), 2),
                    "rms_of_mean_over_runs_lux": round(float(np.sqrt(((mean - lux) ** 2).mean())), 2),
                    "run_to_run_noise_rms_sd_lux": round(noise, 2),
                    "run_to_run_noise_percent_of_mean": round(100 * noise / float(lux.mean()), 3),
                    "direct_sun_max_abs_diff_lux": round(float(np.abs(Esun[:, k] - sun).max()), 3),
                }
                print(sname, variant, key[0], vs[variant][key[0]], file=sys.stderr)
        results[sname] = {
            "rfluxmtx_options": " ".join(["-u+"] + q),
            "runs": REPEATS,
            "rfluxmtx_wall_clock_s_per_run": [steps[f"rfluxmtx_{sname}_run{r}"] for r in range(REPEATS)],
            "dctimestep_wall_clock_s_per_run": [steps[f"dctimestep_{sname}_run{r}"] for r in range(REPEATS)],
            "per_run": per_run,
            "vs_point_in_time": vs,
        }
        final = first
    da, udi, dsh, dax, udix = final
    with open(OUT, "w") as f:
        f.write(f"# bench/radiance/sidelit_annual.py: two-phase (rfluxmtx {' '.join(SETTINGS[list(SETTINGS)[-1]])} -> Reinhart MF:1 "
                f"sky + ground, gendaymtx -m 1 -O0 -r 0, dctimestep); direct sun from gendaylit's suns, rcontrib -ab 0; "
                f"occupied EPW hours 9..18 (08:00-18:00 LST), 3650 h; no blinds; pyradiance {pyradiance.__version__}; "
                f"sensors in sidelit.pts order, twopass frame\n")
        f.write("sensor,x,y,z,DA300,UDI100_2000,direct_sun_hours,DA300_sun_exact,UDI100_2000_sun_exact\n")
        for k, p in enumerate(pts):
            f.write(f"{k},{p[0]:g},{p[1]:g},{p[2]:g},{da[k]:.3f},{udi[k]:.3f},{int(dsh[k])},{dax[k]:.3f},{udix[k]:.3f}\n")
    last = list(SETTINGS)[-1]
    summary = {
        "source": "bench/radiance/sidelit_annual.py",
        "pyradiance": pyradiance.__version__,
        "scene": "tests/data/daylight/sidelit.toml",
        "sensors": "tests/data/daylight/sidelit.pts",
        "weather": "tests/data/daylight/chicago_ohare_tmy3.epw",
        "metrics_from": last,
        "sDA300_50": results[last]["per_run"][0]["sDA300_50"],
        "ASE1000_250": results[last]["per_run"][0]["ASE1000_250"],
        "sun_exact_sDA300_50": results[last]["per_run"][0]["sun_exact_sDA300_50"],
        "occupied_hours": 3650,
        "occupied_rule": "EPW records with hour 9..18 (the hour ending at h:00 LST), every day: 08:00-18:00 local standard time",
        "sun_hours": len(mods),
        "occupied_sun_hours": n_occ_sun,
        "blinds": "not modelled (LM-83's blind operation left out)",
        "direct_sun": "sun positions directly: gendaylit's sun for every hour with DNI > 0 and the sun up (the command of sidelit_hours.py), all as light sources of radiance 1 in one octree, rcontrib -I+ -ab 0 -dj 0 -dt 0 -dc 1 -M suns.mod, 0.533 deg disc, times 179 L_sun; no interreflection",
        "two_phase": "E = dctimestep(DC, gendaymtx sun + sky): the plain two-phase method, each sun spread over 4 patches",
        "sun_exact": "E = two_phase - dctimestep(DC_direct, gendaymtx -d) + direct_sun, DC_direct from the room made black (plastic 0) with rfluxmtx " + " ".join(DIRECT) + " (the interreflected sun stays patch-smeared): as Pollination's annual-daylight recipe (total sky - direct sky + direct sunlight)",
        "sky": "gendaymtx -m 1 -O0 -r 0 (visible radiance, default sky and ground colours, ground 0.2)",
        "lux": "179 (0.265 R + 0.670 G + 0.065 B)",
        "settings": results,
        "wall_clock_s": steps,
        "machine": "2 shared cores (other jobs running), single process per program",
    }
    with open(SUMMARY, "w") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")
    print(f"wrote {OUT} and {SUMMARY}", file=sys.stderr)


if __name__ == "__main__":
    main()
