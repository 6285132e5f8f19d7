"""twopass.dask against one process on this machine (BENCHMARKS.md,
"Python and Dask"): Sibenik's solve with its final gather shared out over
a LocalCluster of 2 worker processes, a 60-frame camera path, and the
per-task overhead (a task that renders a 1 x 1 frame).

    pip install .[test]    # into a venv
    python bench/python/dask_bench.py [--gather-rays 256] [--rounds 2]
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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gather-rays", type=int, default=256)
    ap.add_argument("--rounds", type=int, default=2)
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

    t, single = best(lambda: twopass.load(sibenik).solve(quiet=True, **gather), a.rounds)
    print(f"sibenik solve, one process: {t:.2f} s")
    frames_t, frames = best(lambda: [solution.render(camera=c, quiet=True, **render) for c in cameras], a.rounds)
    print(f"60-frame path, one process: {frames_t:.2f} s")

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with Client(cluster) as client:
        for parts in (2, 8):
            t, shared = best(lambda: twopass.dask.solve(client, sibenik, parts=parts, quiet=True, **gather), a.rounds)
            same = np.array_equal(shared.vertex_radiosity, single.vertex_radiosity)
            print(f"sibenik solve, LocalCluster(2), {parts} parts: {t:.2f} s (bitwise equal: {same})")
        for k in (1, 10):
            t, got = best(lambda: twopass.dask.render_path(client, tpsol, path, frames_per_task=k, **render), a.rounds)
            same = all(np.array_equal(x, y) for x, y in zip(got, frames))
            print(f"60-frame path, LocalCluster(2), {k} frames a task: {t:.2f} s (bitwise equal: {same})")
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
    cluster.close()


if __name__ == "__main__":
    main()
