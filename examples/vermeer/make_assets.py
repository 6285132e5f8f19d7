#!/usr/bin/env python3
"""Writes the textured parts of this example: marble.png (the floor's black
and white marble, a diagonal checker with faint veins), carpet.png (the
table's Turkish carpet: a red field of diamonds in a dark blue border),
floor.obj / cloth.obj (the floor and the carpet-covered table, with texture
coordinates) and their materials.mtl. Python's standard library only;
running it again writes the same bytes.

    python3 examples/vermeer/make_assets.py
"""
import math
import random
import struct
import zlib
from pathlib import Path

HERE = Path(__file__).parent


def png(name, n, texel):
    rows = []
    for y in range(n):
        row = bytearray()
        for x in range(n):
            row += bytes(max(0, min(255, int(v))) for v in texel(x, y))
        rows.append(bytes([0]) + bytes(row))

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    out = b"\x89PNG\r\n\x1a\n"
    out += chunk(b"IHDR", struct.pack(">IIBBBBB", n, n, 8, 2, 0, 0, 0))
    out += chunk(b"IDAT", zlib.compress(b"".join(rows), 9))
    out += chunk(b"IEND", b"")
    (HERE / name).write_bytes(out)


# Marble: one texture tile is 1.4 m of floor; the checker's squares stand
# on a corner (diagonals along the room's axes), 0.5 of the tile across
# their diagonal, so 0.49 m a side.
N = 512
rng = random.Random(11)
waves = [(rng.uniform(2, 9), rng.uniform(0, 6.3), rng.uniform(0, 6.3)) for _ in range(6)]


def marble(x, y):
    u, v = (x + 0.5) / N, (y + 0.5) / N
    a, b = u + v, u - v
    black = (math.floor(a / 0.5) + math.floor(b / 0.5)) % 2 == 1
    # Veins: a thin dark line where a sum of integer-frequency waves (so the
    # tile repeats seamlessly) crosses zero.
    s = sum(math.sin(2 * math.pi * (round(f) * u + k * v) + p) for f, p, k in
            ((w[0], w[1], round(w[2])) for w in waves))
    vein = math.exp(-(s * 4.0) ** 2)
    joint = min(abs(a / 0.5 - round(a / 0.5)), abs(b / 0.5 - round(b / 0.5))) < 0.006
    if joint:
        return (90, 88, 84)
    if black:
        k = 40 + 18 * vein
        return (k, k * 0.97, k * 0.95)
    k = 236 - 40 * vein
    return (k, k * 0.98, k * 0.94)


png("marble.png", N, marble)

# Carpet: 256 texels over each face of the table's cloth.
M = 256


def carpet(x, y):
    u, v = (x + 0.5) / M, (y + 0.5) / M
    edge = min(u, v, 1 - u, 1 - v)
    if edge < 0.04:
        return (60, 20, 15)
    if edge < 0.12:
        # The border: dark blue with a row of small yellow lozenges.
        t = (u + v) * 24 if abs(u - 0.5) > abs(v - 0.5) else (u - v) * 24
        if abs(edge - 0.08) + 0.02 * abs(math.sin(math.pi * t)) < 0.02:
            return (210, 160, 50)
        return (30, 40, 95)
    # The field: red, a lattice of diamonds outlined in yellow and blue.
    a, b = (u + v) * 6, (u - v) * 6
    da, db = abs(a - round(a)), abs(b - round(b))
    d = min(da, db)
    if d < 0.04:
        return (220, 170, 60)
    if d < 0.09:
        return (35, 50, 110)
    if max(da, db) > 0.42:
        return (235, 220, 190)
    return (165, 35, 28)


png("carpet.png", M, carpet)

# The floor: 5 m x 7 m, facing up, texture coordinates in tiles of 1.4 m.
T = 1.4
(HERE / "floor.obj").write_text(
    "# The floor, 5 m x 7 m, facing up; one marble.png tile every 1.4 m.\n"
    "# Written by make_assets.py.\n"
    "mtllib materials.mtl\no floor\nusemtl marble\n"
    "v 0 0 0\nv 0 0 7\nv 5 0 7\nv 5 0 0\n"
    f"vt 0 0\nvt 0 {7 / T:.6g}\nvt {5 / T:.6g} {7 / T:.6g}\nvt {5 / T:.6g} 0\n"
    "vn 0 1 0\nf 1/1/1 2/2/1 3/3/1 4/4/1\n"
)

# The table under its carpet: a box from the floor to the top (no bottom
# face), each face showing the whole carpet.
x0, x1, y0, y1, z0, z1 = 0.3, 1.5, 0.0, 0.78, 1.9, 3.0
faces = [  # counter-clockwise from outside
    [(x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0)],  # top
    [(x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0)],  # front (-z)
    [(x1, y0, z1), (x1, y1, z1), (x0, y1, z1), (x0, y0, z1)],  # back (+z)
    [(x0, y0, z1), (x0, y1, z1), (x0, y1, z0), (x0, y0, z0)],  # left (-x)
    [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)],  # right (+x)
]
lines = ["# The table under its carpet; written by make_assets.py.",
         "mtllib materials.mtl", "o table", "usemtl carpet"]
for f in faces:
    for p in f:
        lines.append("v %g %g %g" % p)
lines += ["vt 0 0", "vt 0 1", "vt 1 1", "vt 1 0"]
for k in range(len(faces)):
    i = 4 * k
    lines.append(f"f {i + 1}/1 {i + 2}/2 {i + 3}/3 {i + 4}/4")
(HERE / "cloth.obj").write_text("\n".join(lines) + "\n")

(HERE / "materials.mtl").write_text(
    "# Written by make_assets.py. The marble's Kd times marble.png's texels;\n"
    "# scene.toml keeps it ideal diffuse (11a), polished.toml adds a gloss.\n"
    "newmtl marble\nKd 0.75 0.75 0.75\nmap_Kd marble.png\n"
    "newmtl carpet\nKd 1 1 1\nmap_Kd carpet.png\n"
)
