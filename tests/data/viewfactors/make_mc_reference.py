#!/usr/bin/env python3
"""Independent Monte Carlo references for `tests/viewfactors_mc.rs` (issue 22).

Writes, next to this script:
- `cornell_room.obj`: the Cornell box of tests/data/cornell with its white
  room split into named surfaces (floor, ceiling = the four pieces around
  the light, back) and the light, the two walls and the two blocks, each
  its own object;
- `mc_reference.json`: view factors F(i -> j) estimated by area-to-area
  Monte Carlo with obstruction, and each estimate's standard error.

Estimator: x uniform on A_i, y uniform on A_j (each polygon chosen with
probability proportional to its area), w = cos_i cos_j / (pi r^2) V(x, y)
(cosines clamped at 0: one-sided surfaces), F_ij = A_j E[w]; the standard
error is A_j std(w) / sqrt(N). V is an any-hit test of the segment x-y
(parameter in (1e-9, 1 - 1e-9)) against every triangle of every other
object (Moller-Trumbore, float64). Pairs are chosen so the integrand is
bounded (no shared edges). Seeded (numpy PCG64, seed 22), so the file is
reproducible: `/work/venv/bin/python make_mc_reference.py` (about ten
minutes on two cores; `--only-small`: the small pairs alone).

The parallel strips (Howell C-11, 20 x 1 at distance 1) are estimated by the
same code and compared with the closed form, to check the estimator itself.

Smaller obstructed pairs (added for issue 22's exact mode everywhere; F
from 0.03 to 0.12, each partly hidden by the other block): each from its
own generator (PCG64, seed 22 * 1000 + its index), after the others, so
the values above are unchanged and `--only-small` recomputes just these
(merging them into the existing file; 2e7 samples a pair, standard errors
5e-4 relative). `floor -> tall_block` is the exception to "no shared
edges": the block stands on the floor, the integrand is unbounded along
its base, and its standard error is 6e-3 relative (a weak check, kept as
such).
"""

import json
import math
import pathlib

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
CORNELL = HERE.parent / "cornell"
SAMPLES = 20_000_000
CHUNK = 1_000_000
SEED = 22


def read_obj(path):
    """Polygons (lists of vertex arrays) of an OBJ file, in file order."""
    verts, faces = [], []
    for line in path.read_text().splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            verts.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            idx = [int(p.split("/")[0]) - 1 for p in parts[1:]]
            faces.append(np.array([verts[i] for i in idx]))
    return faces


def normal(poly):
    n = np.zeros(3)
    for k in range(len(poly)):
        a, b = poly[k], poly[(k + 1) % len(poly)]
        n += np.cross(a, b)
    return n / np.linalg.norm(n), np.linalg.norm(n) / 2.0


def cornell_surfaces():
    white = read_obj(CORNELL / "floor_ceiling_back_white.obj")
    s = {"floor": [], "ceiling": [], "back": []}
    for p in white:
        n, _ = normal(p)
        key = "floor" if n[1] > 0.5 else "ceiling" if n[1] < -0.5 else "back"
        s[key].append(p)
    s["light"] = read_obj(CORNELL / "light.obj")
    s["left"] = read_obj(CORNELL / "left_wall_red.obj")
    s["right"] = read_obj(CORNELL / "right_wall_green.obj")
    s["short_block"] = read_obj(CORNELL / "short_block_white.obj")
    s["tall_block"] = read_obj(CORNELL / "tall_block_white.obj")
    return s


def write_obj(surfaces, path):
    lines = [
        "# The Cornell box of tests/data/cornell (millimetres), each surface its own",
        "# object; written by make_mc_reference.py. Front faces as in the originals.",
        "mtllib cornell_room.mtl",
        "usemtl white",
    ]
    n = 0
    for name, polys in surfaces.items():
        lines.append(f"o {name}")
        for p in polys:
            for v in p:
                lines.append("v {:g} {:g} {:g}".format(*v))
            lines.append("f " + " ".join(str(n + k + 1) for k in range(len(p))))
            n += len(p)
    path.write_text("\n".join(lines) + "\n")
    (path.parent / "cornell_room.mtl").write_text("newmtl white\nKd 0.5 0.5 0.5\n")


def triangles(polys):
    return [(p[0], p[k], p[k + 1]) for p in polys for k in range(1, len(p) - 1)]


def sample(polys, rng, n):
    """n points uniform by area over the polygons, and their normals."""
    tris = []
    for p in polys:
        nn, _ = normal(p)
        for t in triangles([p]):
            a = np.linalg.norm(np.cross(t[1] - t[0], t[2] - t[0])) / 2.0
            tris.append((t, a, nn))
    areas = np.array([t[1] for t in tris])
    k = rng.choice(len(tris), size=n, p=areas / areas.sum())
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1.0
    u[flip], v[flip] = 1.0 - u[flip], 1.0 - v[flip]
    a0 = np.array([t[0][0] for t in tris])[k]
    e1 = np.array([t[0][1] - t[0][0] for t in tris])[k]
    e2 = np.array([t[0][2] - t[0][0] for t in tris])[k]
    nrm = np.array([t[2] for t in tris])[k]
    return a0 + u[:, None] * e1 + v[:, None] * e2, nrm, areas.sum()


def blocked(o, d, tris):
    """Any-hit of segments o + t d, t in (1e-9, 1 - 1e-9), against triangles."""
    hit = np.zeros(len(o), dtype=bool)
    for a, b, c in tris:
        e1, e2 = b - a, c - a
        p = np.cross(d, e2)
        det = p @ e1
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
        s = o - a
        u = np.einsum("ij,ij->i", s, p) * inv
        q = np.cross(s, e1)
        v = np.einsum("ij,ij->i", d, q) * inv
        t = (q @ e2) * inv
        hit |= ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-9) & (t < 1 - 1e-9)
    return hit


def estimate(src, dst, blockers, rng):
    total, total2, n_done = 0.0, 0.0, 0
    area_dst = None
    while n_done < SAMPLES:
        n = min(CHUNK, SAMPLES - n_done)
        x, nx, _ = sample(src, rng, n)
        y, ny, area_dst = sample(dst, rng, n)
        d = y - x
        r2 = np.einsum("ij,ij->i", d, d)
        ci = np.maximum(np.einsum("ij,ij->i", d, nx), 0.0) / np.sqrt(r2)
        cj = np.maximum(-np.einsum("ij,ij->i", d, ny), 0.0) / np.sqrt(r2)
        w = ci * cj / (math.pi * r2)
        live = w > 0
        if blockers:
            vis = np.ones(n, dtype=bool)
            vis[live] = ~blocked(x[live], d[live], blockers)
            w = w * vis
        total += w.sum()
        total2 += (w * w).sum()
        n_done += n
    mean = total / n_done
    var = max(total2 / n_done - mean * mean, 0.0)
    return area_dst * mean, area_dst * math.sqrt(var / n_done)


def c11(a, b, c):
    x, y = a / c, b / c
    x1, y1 = math.sqrt(1 + x * x), math.sqrt(1 + y * y)
    return 2 / (math.pi * x * y) * (
        math.log(math.sqrt((1 + x * x) * (1 + y * y) / (1 + x * x + y * y)))
        + x * y1 * math.atan(x / y1)
        + y * x1 * math.atan(y / x1)
        - x * math.atan(x)
        - y * math.atan(y)
    )


SMALL_PAIRS = [
    ("left", "short_block"),
    ("right", "tall_block"),
    ("back", "short_block"),
    ("floor", "tall_block"),
]


def blockers_of(surfaces, i, j):
    return [t for name, polys in surfaces.items() if name not in (i, j) for t in triangles(polys)]


def small_pairs(surfaces):
    out = []
    for k, (i, j) in enumerate(SMALL_PAIRS):
        rng = np.random.Generator(np.random.PCG64(SEED * 1000 + k))
        f, se = estimate(surfaces[i], surfaces[j], blockers_of(surfaces, i, j), rng)
        print(f"{i} -> {j}: F = {f:.6f} +- {se:.2e} ({se / f:.2e} relative)", flush=True)
        out.append({"from": i, "to": j, "F": f, "standard_error": se, "seed": SEED * 1000 + k})
    return out


def main():
    import sys

    surfaces = cornell_surfaces()
    if "--only-small" in sys.argv:
        path = HERE / "mc_reference.json"
        out = json.loads(path.read_text())
        out["cornell_room_small"] = small_pairs(surfaces)
        path.write_text(json.dumps(out, indent=2) + "\n")
        return
    rng = np.random.Generator(np.random.PCG64(SEED))
    write_obj(surfaces, HERE / "cornell_room.obj")
    pairs = [
        ("floor", "ceiling"),
        ("floor", "light"),
        ("left", "right"),
        ("short_block", "ceiling"),
    ]
    out = {
        "about": "Monte Carlo view factors with obstruction; see make_mc_reference.py",
        "samples": SAMPLES,
        "seed": SEED,
        "cornell_room": [],
    }
    for i, j in pairs:
        blockers = blockers_of(surfaces, i, j)
        f, se = estimate(surfaces[i], surfaces[j], blockers, rng)
        print(f"{i} -> {j}: F = {f:.6f} +- {se:.2e} ({se / f:.2e} relative)", flush=True)
        out["cornell_room"].append({"from": i, "to": j, "F": f, "standard_error": se})
    # The estimator checked on a closed form: strips 20 x 1 at distance 1.
    a = [np.array([[0, 0, 0], [20, 0, 0], [20, 1, 0], [0, 1, 0]], float)]
    b = [np.array([[0, 0, 1], [0, 1, 1], [20, 1, 1], [20, 0, 1]], float)]
    f, se = estimate(a, b, [], rng)
    exact = c11(20, 1, 1)
    print(f"strips: F = {f:.6f} +- {se:.2e}, closed form {exact:.6f} ({(f - exact) / se:+.2f} sigma)")
    out["strips_20x1_d1"] = {"F": f, "standard_error": se, "closed_form_c11": exact}
    out["cornell_room_small"] = small_pairs(surfaces)
    (HERE / "mc_reference.json").write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
