"""An independent atlas of Sibenik's triangles for issue 24's fill ratio.

Charts and packs `examples/sibenik/{sibenik,light}.obj` (the triangles
twopass charts, faces fanned) with xatlas (PyPI `xatlas`, the Python
bindings of current xatlas) at one 2048 x 2048 page with 1 texel of
padding, and counts the fill ratio twopass's way: a texel is covered when
one of its 3 x 3 sub-points lies inside a triangle; fill = covered texels /
all texels of every page made.

    python -m venv /tmp/venv-lm && /tmp/venv-lm/bin/pip install xatlas numpy
    /tmp/venv-lm/bin/python bench/xatlas/sibenik_fill.py [SIDE]
"""

import sys
import time
from pathlib import Path

import numpy as np
import xatlas

ROOT = Path(__file__).resolve().parents[2]


def read_obj(path, offset):
    vs, fs = [], []
    for line in path.read_text().splitlines():
        w = line.split()
        if not w:
            continue
        if w[0] == "v":
            vs.append([float(x) for x in w[1:4]])
        elif w[0] == "f":
            idx = [int(t.split("/")[0]) for t in w[1:]]
            idx = [i - 1 if i > 0 else len(vs) + i for i in idx]
            for k in range(1, len(idx) - 1):
                fs.append([idx[0] + offset, idx[k] + offset, idx[k + 1] + offset])
    return vs, fs


def covered_texels(uv, faces, side, pages, atlas_of_vertex, s=3):
    """Texels of each page with at least one of s x s sub-points inside a
    triangle (uv in texels)."""
    cov = np.zeros((pages, side, side), dtype=bool)
    sub = (np.arange(s) + 0.5) / s
    for f in faces:
        t = uv[f]
        g = atlas_of_vertex[f[0]]
        x0, y0 = np.floor(t.min(axis=0)).astype(int)
        x1, y1 = np.ceil(t.max(axis=0)).astype(int)
        x0, y0 = max(x0, 0), max(y0, 0)
        x1, y1 = min(x1, side), min(y1, side)
        if x1 <= x0 or y1 <= y0:
            continue
        xs = (np.arange(x0, x1)[:, None] + sub[None, :]).ravel()
        ys = (np.arange(y0, y1)[:, None] + sub[None, :]).ravel()
        px, py = np.meshgrid(xs, ys)
        a, b, c = t
        d = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
        if d == 0:
            continue
        b1 = ((px - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (py - a[1])) / d
        b2 = ((b[0] - a[0]) * (py - a[1]) - (px - a[0]) * (b[1] - a[1])) / d
        inside = (b1 >= -1e-5) & (b2 >= -1e-5) & (1 - b1 - b2 >= -1e-5)
        iy, ix = np.nonzero(inside)
        cov[g, y0 + iy // s, x0 + ix // s] = True
    return cov


def main():
    side = int(sys.argv[1]) if len(sys.argv) > 1 else 2048
    vs, fs = read_obj(ROOT / "examples/sibenik/sibenik.obj", 0)
    lv, lf = read_obj(ROOT / "examples/sibenik/light.obj", len(vs))
    v = np.array(vs + lv, dtype=np.float32)
    f = np.array(fs + lf, dtype=np.uint32)
    # xatlas estimates a density from `resolution` but may make a larger
    # page; the density is lowered until one page of SIDE holds every chart.
    tpu, secs = 0.0, 0.0
    for _ in range(6):
        atlas = xatlas.Atlas()
        atlas.add_mesh(v, f)
        pack = xatlas.PackOptions()
        pack.resolution = side
        pack.padding = 1
        pack.bilinear = True
        pack.rotate_charts = True
        pack.texels_per_unit = tpu
        t = time.time()
        atlas.generate(xatlas.ChartOptions(), pack)
        secs = time.time() - t
        w, h, pages = atlas.width, atlas.height, atlas.atlas_count
        print(f"texels per unit {atlas.texels_per_unit:.3f}: {atlas.chart_count} charts, "
              f"{pages} page(s) of {w} x {h}, generate {secs:.1f} s", flush=True)
        if pages == 1 and w <= side and h <= side:
            break
        tpu = atlas.texels_per_unit * 0.985 * (side / max(w, h) if pages == 1 else 1 / pages ** 0.5)
    vmap, indices, uvs = atlas[0]
    uv = uvs * np.array([w, h], dtype=np.float32)
    cov = covered_texels(uv, indices, max(w, h), 1, np.zeros(len(uv), dtype=int))
    fill = cov.sum() / (side * side)
    print(
        f"xatlas {getattr(xatlas, '__version__', '?')}: {len(f)} triangles, "
        f"{atlas.chart_count} charts, {pages} page(s) of {w} x {h} within {side} x {side}, "
        f"{atlas.texels_per_unit:.2f} texels per unit, generate {secs:.1f} s; "
        f"utilization (xatlas, of its {w} x {h}) {np.round(atlas.utilization, 3)}; "
        f"fill of {side} x {side} (3x3 sub-points) {fill:.3f}"
    )


if __name__ == "__main__":
    main()
