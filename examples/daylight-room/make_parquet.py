#!/usr/bin/env python3
"""Writes parquet.png, the floor texture of this example: 256 x 256 sRGB
texels, one tile of a herringbone-free plank floor (8 planks of 32 texels
across, staggered joints), with a little deterministic grain. Python's
standard library only; running it again writes the same bytes.

    python3 examples/daylight-room/make_parquet.py
"""
import random
import struct
import zlib
from pathlib import Path

N = 256
rng = random.Random(7)
plank_tone = [rng.uniform(0.75, 1.1) for _ in range(64)]
rows = []
for y in range(N):
    row = bytearray()
    for x in range(N):
        plank = x // 32
        # Staggered joints: each plank is cut every 128 texels, offset.
        offset = (plank * 53) % 128
        piece = (y + offset) // 128
        tone = plank_tone[(plank * 3 + piece) % 64]
        grain = 0.92 + 0.08 * ((x * 7 + (y // 3) * 13 + plank * 29) % 11) / 10.0
        edge = x % 32 in (0, 31) or (y + offset) % 128 in (0, 127)
        k = 0.35 if edge else tone * grain
        r, g, b = 150 * k, 98 * k, 58 * k
        row += bytes(max(0, min(255, int(v))) for v in (r, g, b))
    rows.append(bytes([0]) + bytes(row))


def chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))


png = b"\x89PNG\r\n\x1a\n"
png += chunk(b"IHDR", struct.pack(">IIBBBBB", N, N, 8, 2, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(b"".join(rows), 9))
png += chunk(b"IEND", b"")
Path(__file__).with_name("parquet.png").write_bytes(png)
