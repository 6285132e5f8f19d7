"""Shared by the issue 21 Radiance references (sidelit_hours.py,
skyvectors.py, sidelit_annual.py): the side-lit room of
tests/data/daylight/sidelit.toml as Radiance polygons, its sensors, the
three chosen hours, the weather file, and a Radiance environment from the
pyradiance wheel.

Frames: twopass is +y up, Radiance z up; Radiance (x, y, z) =
(x_t, -z_t, y_t), a proper rotation (normals keep their sense), so
Radiance north +Y is twopass -z (the site's default north = [0, 0, -1])
and east is +x in both. The window (twopass z = 0) faces Radiance -Y:
south.
"""

import os
import subprocess
import tomllib

import pyradiance

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(ROOT, "tests/data/daylight")
SCENE = os.path.join(DATA, "sidelit.toml")
POINTS = os.path.join(DATA, "sidelit.pts")
EPW = os.path.join(DATA, "chicago_ohare_tmy3.epw")

# Chicago O'Hare, from the EPW header: 41.98 N, 87.92 W, UTC-6.
# Radiance's -o and -m are degrees WEST positive.
LAT, LON_WEST, MERIDIAN_WEST = 41.98, 87.92, 90.0
GROUND = 0.2

# The three hours (EPW month, day, hour: the hour ENDING at hour:00 local
# standard time, so the sky of hour - 0.5) and their EPW irradiances
# (direct normal, diffuse horizontal, W/m2), checked against the file by
# epw_record().
HOURS = [
    ("clear", 3, 15, 12, 942.0, 89.0),
    ("intermediate", 3, 14, 13, 365.0, 283.0),
    ("overcast", 3, 31, 12, 0.0, 370.0),
]


def lux(r, g, b):
    """Radiance's photopic lux from visible irradiance (W/m2)."""
    return 179.0 * (0.265 * r + 0.670 * g + 0.065 * b)


def radiance_env():
    pkg = os.path.dirname(pyradiance.__file__)
    env = dict(os.environ)
    env["PATH"] = os.path.join(pkg, "bin") + os.pathsep + env["PATH"]
    env["RAYPATH"] = os.path.join(pkg, "lib")
    return env


def rad(p):
    return (p[0], -p[2], p[1])


def room_rad():
    """The room's materials and polygons (Radiance text)."""
    with open(SCENE, "rb") as f:
        scene = tomllib.load(f)
    lines = []
    for name, m in scene["materials"].items():
        r = m["kd"]
        lines.append(f"void plastic {name} 0 0 5 {r} {r} {r} 0 0")
    for o in scene["objects"]:
        q = o["quad"]
        c, u, v = q["corner"], q["u"], q["v"]
        pts = [c, [c[i] + u[i] for i in range(3)], [c[i] + u[i] + v[i] for i in range(3)], [c[i] + v[i] for i in range(3)]]
        flat = " ".join(f"{x:g} {y:g} {z:g}" for x, y, z in map(rad, pts))
        lines.append(f"{o['material']} polygon {o['name']} 0 0 12 {flat}")
    return "\n".join(lines) + "\n"


def sensors():
    """(twopass points, Radiance rtrace input text)."""
    pts = []
    with open(POINTS) as f:
        for line in f:
            v = line.split()
            if len(v) == 6:
                pts.append(tuple(map(float, v)))
    text = "".join(
        "{:g} {:g} {:g} {:g} {:g} {:g}\n".format(*(c + 0.0 for c in rad(p[:3]) + rad(p[3:]))) for p in pts
    )
    return pts, text


def epw_rows():
    """The 8760 EPW records as (month, day, hour, DNI, DHI)."""
    out = []
    with open(EPW, encoding="latin-1") as f:
        for k, line in enumerate(f):
            if k < 8:
                continue
            v = line.split(",")
            out.append((int(v[1]), int(v[2]), int(v[3]), float(v[14]), float(v[15])))
    assert len(out) == 8760
    return out


def epw_record(month, day, hour):
    for r in epw_rows():
        if r[:3] == (month, day, hour):
            return r
    raise KeyError((month, day, hour))


def gendaylit_args(month, day, hour, dni, dhi, out=0):
    """gendaylit for the EPW record (month, day, hour): the sun at hour - 0.5."""
    return [
        "gendaylit", str(month), str(day), f"{hour - 0.5}",
        "-a", f"{LAT}", "-o", f"{LON_WEST}", "-m", f"{MERIDIAN_WEST:g}",
        "-W", f"{dni:g}", f"{dhi:g}", "-g", f"{GROUND}", "-O", str(out),
    ]


SKY_GLOW = """skyfunc glow sky_glow 0 0 4 1 1 1 0
sky_glow source sky 0 0 4 0 0 1 180
skyfunc glow ground_glow 0 0 4 1 1 1 0
ground_glow source ground 0 0 4 0 0 -1 180
"""


def run(args, cwd, env, **kw):
    return subprocess.run(args, cwd=cwd, env=env, check=True, **kw)
