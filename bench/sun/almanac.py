"""An independent almanac for the sun's position (issue 21): astropy's
`get_body('sun')` (the JPL-grade built-in ephemeris, ERFA's
IAU 2006/2000A precession-nutation, annual and diurnal aberration, light
time, the observer's topocentric place and elevation) in an `AltAz` frame
at a dozen sites and times (both hemispheres, the tropics with the sun
near the zenith, high latitudes with the midnight sun and a low winter
sun, near sunrise and sunset), and the sunrise and sunset of a few days.

    /tmp/radsib-venv/bin/python bench/sun/almanac.py   # any venv with astropy 8 (pip install astropy)

writes tests/data/sun/almanac.csv and tests/data/sun/sunrise.csv. No
randomness and no download: UT1 - UTC and TT - UT1 come from the IERS
tables astropy ships (astropy-iers-data); times are given to astropy as
UT1, the UT SPA takes, and each row carries its TT - UT1 (SPA's Delta T).

almanac.csv: per row the site, its local standard time, Delta T, and
  - zenith_geometric, azimuth: the airless topocentric position
    (AltAz pressure = 0), which twopass's SPA is compared with at
    pressure 0 (SPA's refraction term is proportional to pressure);
  - zenith_refracted: AltAz at 1013.25 hPa, 12 C, 0 % humidity,
    0.55 um (ERFA's refco model). ERFA's model holds above about 15
    degrees of altitude and SPA's (Saemundsson / Bennett) formula
    differs from it nearer the horizon, so the refracted zenith is
    compared only where the altitude is above 15 degrees.
Azimuth from north through east, degrees.

sunrise.csv: local standard hours at which the sun's centre stands at
SPA's -0.8333 degrees (its radius 0.26667 and horizon refraction 0.5667,
airless altitude), found by bisection to 0.01 s on astropy's airless
topocentric altitude.
"""

import os

import astropy.units as u
import numpy as np
from astropy.coordinates import AltAz, EarthLocation, get_body
from astropy.time import Time
from astropy.utils import iers

iers.conf.auto_download = False
iers.conf.auto_max_age = None

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, "tests/data/sun")

# name, latitude, longitude (east +), elevation m, time zone h
SITES = {
    "golden": (39.742476, -105.1786, 1830.14, -7.0),
    "chicago": (41.98, -87.92, 201.0, -6.0),
    "sydney": (-33.8688, 151.2093, 40.0, 10.0),
    "quito": (-0.1807, -78.4678, 2850.0, -5.0),
    "singapore": (1.3521, 103.8198, 15.0, 8.0),
    "tromso": (69.6492, 18.9553, 10.0, 1.0),
    "reykjavik": (64.1466, -21.9426, 20.0, 0.0),
    "cape_town": (-33.9249, 18.4241, 10.0, 2.0),
    "ushuaia": (-54.8019, -68.3030, 20.0, -3.0),
    "london": (51.4779, -0.0015, 45.0, 0.0),
    "honolulu": (21.3069, -157.8583, 5.0, -10.0),
    "mcmurdo": (-77.85, 166.67, 10.0, 12.0),
    "tokyo": (35.6762, 139.6503, 40.0, 9.0),
}

# site, local standard time (the site's zone, no daylight saving)
TIMES = [
    ("golden", "2003-10-17 12:30:30"),
    ("chicago", "2019-06-21 12:00:00"),
    ("sydney", "2021-12-21 09:00:00"),
    ("quito", "2020-03-20 12:15:00"),
    ("singapore", "2022-09-23 15:30:00"),
    ("tromso", "2021-06-21 00:30:00"),
    ("tromso", "2021-03-01 10:00:00"),
    ("reykjavik", "2020-12-21 12:30:00"),
    ("cape_town", "2023-06-21 07:50:00"),
    ("ushuaia", "2019-01-15 18:00:00"),
    ("london", "2024-03-20 06:10:00"),
    ("honolulu", "2018-05-27 12:30:00"),
    ("mcmurdo", "2022-12-21 12:00:00"),
    ("tokyo", "2020-08-01 17:45:00"),
    ("chicago", "2019-12-21 16:10:00"),
]

# site, local date: sunrise and sunset
DAYS = [
    ("golden", "2003-10-17"),
    ("chicago", "2019-06-21"),
    ("chicago", "2019-12-21"),
    ("sydney", "2021-12-21"),
    ("quito", "2020-03-20"),
    ("singapore", "2022-09-23"),
    ("reykjavik", "2020-12-21"),
    ("cape_town", "2023-06-21"),
    ("ushuaia", "2019-01-15"),
    ("london", "2024-03-20"),
    ("tromso", "2021-03-01"),
]

H0 = -0.8333  # SPA: -(0.26667 + 0.5667)


def location(site):
    lat, lon, h, _ = SITES[site]
    return EarthLocation(lat=lat * u.deg, lon=lon * u.deg, height=h * u.m)


def ut1(site, local):
    """The UT1 time of a local standard time string."""
    tz = SITES[site][3]
    return Time(local, scale="ut1") - tz * u.hour


def altaz(site, t, pressure):
    frame = AltAz(
        obstime=t,
        location=location(site),
        pressure=pressure * u.hPa,
        temperature=12 * u.deg_C,
        relative_humidity=0.0,
        obswl=0.55 * u.micron,
    )
    return get_body("sun", t, location(site)).transform_to(frame)


def positions():
    rows = []
    for site, local in TIMES:
        t = ut1(site, local)
        geo = altaz(site, t, 0.0)
        ref = altaz(site, t, 1013.25)
        delta_t = (t.tt.jd1 - t.ut1.jd1 + t.tt.jd2 - t.ut1.jd2) * 86400.0
        lat, lon, h, tz = SITES[site]
        rows.append(
            f"{site},{lat},{lon},{h},{tz},{local},{delta_t:.3f},"
            f"{90 - geo.alt.deg:.6f},{geo.az.deg:.6f},{90 - ref.alt.deg:.6f}\n"
        )
    with open(os.path.join(OUT, "almanac.csv"), "w") as f:
        f.write("# bench/sun/almanac.py: astropy get_body('sun') -> AltAz (pressure 0; and 1013.25 hPa, 12 C, 0 %, 0.55 um), times as UT1\n")
        f.write("site,latitude,longitude,elevation,timezone,local_time,delta_t,zenith_geometric,azimuth,zenith_refracted\n")
        f.writelines(rows)


def crossing(site, a, b, rising):
    """The UT1 Time in [a, b] where the airless altitude crosses H0."""
    for _ in range(40):
        m = a + (b - a) / 2
        above = altaz(site, m, 0.0).alt.deg > H0
        if above == rising:
            b = m
        else:
            a = m
        if (b - a).sec < 0.01:
            break
    return a + (b - a) / 2


def rise_set(site, day):
    """Sunrise and sunset, local standard hours, of the local `day`."""
    tz = SITES[site][3]
    start = ut1(site, day + " 00:00:00")
    grid = start + np.arange(0, 24 * 60 + 1, 10) * u.min
    alt = altaz(site, grid, 0.0).alt.deg
    up = alt > H0
    out = []
    for rising in (True, False):
        k = next(i for i in range(len(up) - 1) if up[i] != up[i + 1] and up[i + 1] == rising)
        t = crossing(site, grid[k], grid[k + 1], rising)
        out.append((t - start).sec / 3600.0)
    del tz
    return out


def sunrises():
    rows = []
    for site, day in DAYS:
        lat, lon, h, tz = SITES[site]
        t = ut1(site, day + " 12:00:00")
        delta_t = (t.tt.jd1 - t.ut1.jd1 + t.tt.jd2 - t.ut1.jd2) * 86400.0
        rise, set_ = rise_set(site, day)
        rows.append(f"{site},{lat},{lon},{h},{tz},{day},{delta_t:.3f},{rise:.6f},{set_:.6f}\n")
    with open(os.path.join(OUT, "sunrise.csv"), "w") as f:
        f.write(f"# bench/sun/almanac.py: astropy airless topocentric altitude of the sun's centre = {H0} deg, bisected to 0.01 s; local standard hours\n")
        f.write("site,latitude,longitude,elevation,timezone,date,delta_t,sunrise,sunset\n")
        f.writelines(rows)


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    positions()
    sunrises()
