"""twopass.dask against one process on this machine (BENCHMARKS.md,
"Python and Dask"): Sibenik's solve with its final gather shared out over
a LocalCluster of 2 worker processes, a 60-frame camera path, the annual
study of the side-lit room (its 100 sensors and a 1000-sensor grid), the
view-factor matrix of a 100-surface room (both modes), and the per-task
overhead (a task that renders a 1 x 1 frame).

    pip install .[test]    # into a venv
    python bench/python/dask_bench.py [--gather-rays 256] [--rounds 2] [--only annual viewfactors ...]
"""

import argparse
import os
import pathlib
import tempfile
import time

import numpy as np
from dask.distributed import Client, LocalCluster

import twopass
import twopass.dask

ROOT = pathlib.Path(__file__).resolve().parents[2]


def best(f, rounds):
    times, out = [], None
    for _ in range(rounds):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return min(times), out


def room_obj(path):
    """benches/viewfactors.rs's room: a 5 x 4 x 3 room cut into 1 m squares
    (94 surfaces, inward) and a 1 x 1 x 0.8 box 0.1 above the floor (6,
    outward): 100 surfaces, obstruction by the box."""
    lines, n = [], 0

    def face(axis, at, a, b, up):
        def p(u, v):
            r = [0.0, 0.0, 0.0]
            r[axis], r[(axis + 1) % 3], r[(axis + 2) % 3] = at, u, v
            return r

        c = [p(a[0], b[0]), p(a[1], b[0]), p(a[1], b[1]), p(a[0], b[1])]
        return c if up else c[::-1]

    def quad(name, c):
        nonlocal n
        lines.append(f"o {name}")
        lines.extend(f"v {x} {y} {z}" for x, y, z in c)
        lines.append(f"f {n + 1} {n + 2} {n + 3} {n + 4}")
        n += 4

    size = [5.0, 4.0, 3.0]
    for axis in range(3):
        ua, va = (axis + 1) % 3, (axis + 2) % 3
        for side, at in [(0, 0.0), (1, size[axis])]:
            for i in range(int(size[ua])):
                for j in range(int(size[va])):
                    quad(f"w{axis}{side}_{i}_{j}", face(axis, at, (i, i + 1.0), (j, j + 1.0), side == 0))
    lo, hi = [2.0, 1.5, 0.1], [3.0, 2.5, 0.9]
    for axis in range(3):
        ua, va = (axis + 1) % 3, (axis + 2) % 3
        for side, at, up in [(0, lo[axis], False), (1, hi[axis], True)]:
            quad(f"box{axis}{side}", face(axis, at, (lo[ua], hi[ua]), (lo[va], hi[va]), up))
    path.write_text("\n".join(lines) + "\n")
    return path


def bench_annual(client, rounds, tmp):
    """The side-lit room's Chicago year (defaults: 1024 rays, Tregenza sky)
    at its 100 sensors and at a 1000-sensor grid (25 x 40 on the work
    plane), one process against the cluster in shares of sensors."""
    d = ROOT / "tests" / "data" / "daylight"
    scene, epw = d / "sidelit.toml", d / "chicago_ohare_tmy3.epw"
    xs, zs = np.linspace(0.08, 3.92, 25), np.linspace(-5.925, -0.075, 40)
    dense = np.array([[x, 0.8, z, 0.0, 1.0, 0.0] for z in zs for x in xs])
    for name, points, shares in [("100 sensors", d / "sidelit.pts", (2, 4)), ("1000 sensors", dense, (2, 8))]:
        t, single = best(lambda: twopass.annual(scene, epw, points, quiet=True), rounds)
        print(f"annual, {name}, one process: {t:.2f} s (basis {single.basis})")
        n = len(single.illuminance)
        for k in shares:
            client.restart()  # each round's workers make their sky basis afresh
            t, got = best(lambda: twopass.dask.annual(client, scene, epw, points, sensors_per_task=-(-n // k)), rounds)
            same = np.array_equal(got.illuminance, single.illuminance) and np.array_equal(got.direct_sun, single.direct_sun)
            print(f"annual, {name}, LocalCluster(2), {k} shares: {t:.2f} s (bitwise equal: {same})")
        t, _ = best(lambda: twopass.dask.annual(client, scene, epw, points, sensors_per_task=-(-n // 8)), rounds)
        print(f"annual, {name}, LocalCluster(2), 8 shares, basis already made on the workers: {t:.2f} s")
    t, basis = best(lambda: twopass.annual_basis(scene, epw, quiet=True), rounds)
    print(f"annual basis alone (sky vectors + daylight coefficients): {t:.2f} s ({basis.basis})")
    t, _ = best(lambda: basis.sensors(dense, rays=1024), rounds)
    print(f"1000 sensors' year on a made basis, one process: {t:.2f} s ({1e3 * t / 1000:.2f} ms a sensor)")


def bench_viewfactors(client, rounds, tmp):
    """The 100-surface room's matrix, exact and by hemi-cubes (8 elements
    across each 1 m square: 6400 hemi-cubes of 256), one process against
    the cluster in tasks of 10 and 25 rows."""
    room = room_obj(tmp / "room100.obj")
    for accuracy in ("hemicube", "exact"):
        opts = dict(accuracy=accuracy, subdivisions=8)
        t, single = best(lambda: twopass.view_factors(room, **opts), rounds)
        print(f"view factors, 100 surfaces, {accuracy}, one process: {t:.2f} s")
        for k in (10, 25):
            t, got = best(lambda: twopass.dask.viewfactors(client, room, rows_per_task=k, **opts), rounds)
            same = np.array_equal(got.matrix, single.matrix)
            print(f"view factors, 100 surfaces, {accuracy}, LocalCluster(2), {k} rows a task: {t:.2f} s (bitwise equal: {same})")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gather-rays", type=int, default=256)
    ap.add_argument("--rounds", type=int, default=2)
    parts = ["sibenik", "path", "annual", "viewfactors", "overhead"]
    ap.add_argument("--only", nargs="+", choices=parts, default=parts)
    a = ap.parse_args()
    sibenik = ROOT / "examples" / "sibenik" / "scene.toml"
    cornell = ROOT / "examples" / "cornell-box" / "scene.toml"
    path = ROOT / "examples" / "cornell-box" / "path.json"
    gather = dict(raycast={"gather_rays": a.gather_rays})
    tmp = pathlib.Path(tempfile.mkdtemp())
    tpsol = tmp / "cornell.tpsol"
    twopass.load(cornell).solve(quiet=True).save(tpsol)
    solution = twopass.load_solution(tpsol)
    cameras = twopass.load_camera_path(path)
    render = dict(spp=16)
    print(f"cpus {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")

    single = frames = None
    if "sibenik" in a.only:
        t, single = best(lambda: twopass.load(sibenik).solve(quiet=True, **gather), a.rounds)
        print(f"sibenik solve, one process: {t:.2f} s")
    if "path" in a.only:
        frames_t, frames = best(lambda: [solution.render(camera=c, quiet=True, **render) for c in cameras], a.rounds)
        print(f"60-frame path, one process: {frames_t:.2f} s")

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with Client(cluster) as client:
        if "sibenik" in a.only:
            for parts in (2, 8):
                t, shared = best(lambda: twopass.dask.solve(client, sibenik, parts=parts, quiet=True, **gather), a.rounds)
                same = np.array_equal(shared.vertex_radiosity, single.vertex_radiosity)
                print(f"sibenik solve, LocalCluster(2), {parts} parts: {t:.2f} s (bitwise equal: {same})")
        if "path" in a.only:
            for k in (1, 10):
                t, got = best(lambda: twopass.dask.render_path(client, tpsol, path, frames_per_task=k, **render), a.rounds)
                same = all(np.array_equal(x, y) for x, y in zip(got, frames))
                print(f"60-frame path, LocalCluster(2), {k} frames a task: {t:.2f} s (bitwise equal: {same})")
        if "annual" in a.only:
            bench_annual(client, a.rounds, tmp)
        if "viewfactors" in a.only:
            bench_viewfactors(client, a.rounds, tmp)
        if "overhead" in a.only:
            # Distinct cameras: Dask runs identical tasks once.
            n = 200
            tiny = [
                twopass.Camera(eye=[278 + 0.01 * i, 273, -800], target=[278, 273, 0], width=1, height=1)
                for i in range(n)
            ]
            twopass.dask.render_cameras(client, tpsol, tiny[:2], spp=1)  # warm: load once per worker
            t, _ = best(lambda: twopass.dask.render_cameras(client, tpsol, tiny, spp=1), a.rounds)
            alone, _ = best(lambda: [solution.render(camera=c, spp=1, quiet=True) for c in tiny], a.rounds)
            print(f"per task: {1e3 * t / n:.2f} ms on the cluster (2 workers), {1e3 * alone / n:.2f} ms for the 1 x 1 render alone in one process")
            t, _ = best(lambda: [f.result() for f in [client.submit(int, i) for i in range(n)]], a.rounds)
            print(f"per task, an empty task (int(i)): {1e3 * t / n:.2f} ms")
    cluster.close()
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
