"""twopass.dask on this machine: a LocalCluster of 2 worker processes
(and a plain ProcessPoolExecutor) renders a 16-frame camera path bitwise
as one process does, also when a worker is killed mid-run (Dask reruns
its tasks on the restarted worker)."""

import concurrent.futures
import json
import os
import signal
import time

import numpy as np
import pytest

import twopass
import twopass.dask
from conftest import CORNELL, ROOT

distributed = pytest.importorskip("dask.distributed")

RENDER = dict(spp=4, width=40, height=32)


@pytest.fixture(scope="module")
def path16(tmp_path_factory):
    """A 16-frame keyframed path through the Cornell box."""
    path = tmp_path_factory.mktemp("paths") / "path16.json"
    cam = {"up": [0, 1, 0], "vfov_deg": 45, "width": 40, "height": 32}
    path.write_text(
        json.dumps(
            {
                "keyframes": [
                    {"frame": 0, "camera": {**cam, "eye": [278, 273, -800], "target": [278, 273, 0]}},
                    {"frame": 15, "camera": {**cam, "eye": [400, 350, -200], "target": [250, 200, 300]}},
                ],
                "frames": 16,
                "interpolation": "linear",
            }
        )
    )
    return path


@pytest.fixture(scope="module")
def single(cornell_tpsol, path16):
    solution = twopass.load_solution(cornell_tpsol)
    return [solution.render(camera=c, quiet=True, **RENDER) for c in twopass.load_camera_path(path16)]


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def same(a, b):
    return len(a) == len(b) and all(x.dtype == y.dtype and np.array_equal(x, y) for x, y in zip(a, b))


def test_a_camera_path_on_a_local_cluster_is_the_single_process_render(client, cornell_tpsol, path16, single):
    assert len(single) == 16 and single[0].shape == (32, 40, 3)
    frames = twopass.dask.render_path(client, cornell_tpsol, path16, **RENDER)
    assert same(frames, single)
    frames = twopass.dask.render_path(client, cornell_tpsol, path16, frames_per_task=5, **RENDER)
    assert same(frames, single)


def test_any_concurrent_futures_executor_does_the_same(cornell_tpsol, path16, single):
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as ex:
        frames = twopass.dask.render_path(ex, cornell_tpsol, path16, frames_per_task=3, **RENDER)
    assert same(frames, single)


def test_a_worker_killed_mid_run_is_retried_and_the_result_is_unchanged(client, cornell_tpsol, path16, single):
    before = client.run(os.getpid)
    with concurrent.futures.ThreadPoolExecutor(1) as t:
        # Larger frames, so that the run is still going when the worker dies.
        big = dict(RENDER, width=160, height=128)
        job = t.submit(twopass.dask.render_path, client, cornell_tpsol, path16, **big)
        deadline = time.time() + 60
        while not any(client.processing().values()) and time.time() < deadline:
            time.sleep(0.01)
        victim = next(a for a, tasks in client.processing().items() if tasks)
        os.kill(before[victim], signal.SIGKILL)
        frames = job.result(timeout=300)
    solution = twopass.load_solution(cornell_tpsol)
    want = [solution.render(camera=c, quiet=True, **big) for c in twopass.load_camera_path(path16)]
    assert same(frames, want)
    client.wait_for_workers(2, timeout=60)
    after = client.run(os.getpid)
    assert set(after.values()) != set(before.values()), "the killed worker was restarted"


SIBENIK = ROOT / "examples" / "sibenik" / "scene.toml"
# Fewer rays than the defaults (gather 256, transport 1024, light 64): the
# split is what is tested, and each part reruns the stages before the gather.
GATHER = dict(raycast={"gather_rays": 16, "transport_rays": 128, "light_samples": 4})


def test_sibeniks_gather_split_by_receiver_ranges_is_the_single_process_solution(client):
    single = twopass.load(SIBENIK).solve(quiet=True, **GATHER)
    assert single.report["method"]["raycast"]["gather_rays_per_vertex"] == 16
    shared = twopass.dask.solve(client, SIBENIK, parts=3, quiet=True, **GATHER)
    assert np.array_equal(shared.vertex_radiosity, single.vertex_radiosity)
    camera = twopass.Camera(eye=[-17, -9, 0], target=[10, -6, 0], width=32, height=32)
    assert np.array_equal(
        shared.render(camera=camera, spp=1, quiet=True),
        single.render(camera=camera, spp=1, quiet=True),
    )


def test_a_gather_that_fails_raises_its_own_exception():
    def broken(n, rays):
        raise RuntimeError(f"no workers for {n} receivers")

    with pytest.raises(RuntimeError, match="no workers for"):
        twopass.load(CORNELL).solve(quiet=True, gather=broken, method="raycast", **GATHER)

    def short(n, rays):
        return np.zeros((n - 1, 4), dtype=np.float32)

    with pytest.raises(twopass.Error, match="receivers"):
        twopass.load(CORNELL).solve(quiet=True, gather=short, method="raycast", **GATHER)


def grid(n=20):
    """An n x n grid of sensors facing up, 10 cm over the Cornell box's floor."""
    xs = np.linspace(30.0, 520.0, n)
    points = np.array([[x, 100.0, z] for z in xs for x in xs])
    return points, np.tile([0.0, 1.0, 0.0], (len(points), 1))


def test_a_sensor_grid_split_in_chunks_is_the_single_process_result(client, cornell_tpsol):
    points, normals = grid()
    single = twopass.load_solution(cornell_tpsol).illuminance(points, normals, rays=64)
    assert single.shape == (400,) and single.dtype == np.float64
    # Sensors inside the two blocks see nothing; the rest are lit.
    assert np.all(single >= 0) and np.mean(single > 0) > 0.8
    for per_task in (37, 400):
        lux = twopass.dask.illuminance(client, cornell_tpsol, points, normals, sensors_per_task=per_task, rays=64)
        assert np.array_equal(lux, single)


DAYLIGHT = ROOT / "tests" / "data" / "daylight"
# The side-lit room with larger elements and fewer rays than the defaults:
# the split is what is tested (each worker makes the sky basis once).
ANNUAL = dict(rays=64, seed=5, mesh={"max_element_size": 0.5})


@pytest.fixture(scope="module")
def annual_single():
    scene, epw, pts = DAYLIGHT / "sidelit.toml", DAYLIGHT / "chicago_ohare_tmy3.epw", DAYLIGHT / "sidelit.pts"
    return twopass.annual(scene, epw, pts, quiet=True, **ANNUAL)


def same_year(got, want):
    assert got.illuminance.shape == want.illuminance.shape == (100, 8760)
    assert got.illuminance.dtype == got.direct_sun.dtype == np.float32
    assert np.array_equal(got.illuminance, want.illuminance)
    assert np.array_equal(got.direct_sun, want.direct_sun)
    assert got.metrics == want.metrics
    assert got.hours == want.hours
    assert got.basis["n_elements"] == want.basis["n_elements"]


def test_the_annual_study_split_in_sensor_shares_is_twopass_annual(client, annual_single):
    scene, epw, pts = DAYLIGHT / "sidelit.toml", DAYLIGHT / "chicago_ohare_tmy3.epw", DAYLIGHT / "sidelit.pts"
    assert annual_single.metrics["occupied_hours"] == 3650
    # The sun reaches some sensors for more than 250 occupied hours, not all.
    assert 0 < annual_single.metrics["ASE1000_250"] < 100
    for per_task in (37, 100):
        got = twopass.dask.annual(client, scene, epw, pts, sensors_per_task=per_task, **ANNUAL)
        same_year(got, annual_single)
    # The sensors as an array, shares in another size: the same year.
    got = twopass.dask.annual(client, scene, epw, twopass.load_points(pts), sensors_per_task=9, **ANNUAL)
    same_year(got, annual_single)
    bad = twopass.dask.annual
    with pytest.raises(twopass.Error) as e:
        bad(client, scene, epw, DAYLIGHT / "sidelit.toml", **ANNUAL)
    assert e.value.path.endswith("sidelit.toml") and e.value.line is not None


CORNELL_OBJS = sorted((ROOT / "examples" / "cornell-box").glob("*.obj"))
VF = dict(subdivisions=8, resolution=64, seed=2)


def same_factors(got, want):
    assert got.names == want.names
    assert np.array_equal(got.matrix, want.matrix) and got.matrix.dtype == np.float64
    assert np.array_equal(got.areas, want.areas)
    assert np.array_equal(got.closure, want.closure)
    assert got.to_json() == want.to_json()


def test_a_view_factor_matrix_split_in_rows_is_the_single_process_one(client):
    want = twopass.view_factors(CORNELL_OBJS, **VF)
    assert len(want.names) == 6
    # The box is closed but for its open front: rows sum to under 1.
    assert np.all(want.closure < 1) and np.all(want.closure > 0.5)
    for per_task in (1, 4):
        got = twopass.dask.viewfactors(client, CORNELL_OBJS, rows_per_task=per_task, **VF)
        same_factors(got, want)


def test_an_exact_view_factor_matrix_split_in_rows_is_the_single_process_one(client):
    # The box without its blocks (9 polygons, one surface of 6 of them:
    # its row adds several polygons' integrals), so exact mode is quick.
    objs = [p for p in CORNELL_OBJS if "block" not in p.name]
    want = twopass.view_factors(objs, accuracy="exact")
    assert len(want.names) == 4
    # Reciprocity holds by construction: A_i F_ij = A_j F_ji.
    g = want.areas[:, None] * want.matrix
    assert np.allclose(g, g.T, rtol=1e-12, atol=0)
    for per_task in (1, 3):
        got = twopass.dask.viewfactors(client, objs, rows_per_task=per_task, accuracy="exact")
        same_factors(got, want)


def test_annual_and_view_factors_on_a_process_pool_are_the_same(annual_single):
    scene, epw, pts = DAYLIGHT / "sidelit.toml", DAYLIGHT / "chicago_ohare_tmy3.epw", DAYLIGHT / "sidelit.pts"
    want = twopass.view_factors(CORNELL_OBJS, **VF)
    with concurrent.futures.ProcessPoolExecutor(max_workers=2) as ex:
        same_year(twopass.dask.annual(ex, scene, epw, pts, sensors_per_task=50, **ANNUAL), annual_single)
        same_factors(twopass.dask.viewfactors(ex, CORNELL_OBJS, rows_per_task=3, **VF), want)
