"""Work spread over a Dask cluster (or any ``concurrent.futures`` executor):
camera-path frames (``render_path``), sensor grids (``illuminance``), the
ray-cast preprocess's final gather (``solve``), the annual daylight
simulation's sensors (``annual``) and view-factor rows (``viewfactors``).

The parts of twopass that are embarrassingly parallel are split into
tasks that each load the saved solution once per worker process (a small
cache keyed by the file's path, size and modification time) and do their
share with the library's own code. Results are seeded by sample, not by
worker, so they equal the single-process results bitwise, whatever the
split and however often a task is retried (Dask reschedules the tasks of
a worker that dies).

    from dask.distributed import Client, LocalCluster
    import twopass.dask
    with Client(LocalCluster(n_workers=2, processes=True)) as client:
        frames = twopass.dask.render_path(client, "cornell.tpsol", "path.json", spp=16)

``executor`` is a ``dask.distributed.Client`` or any object with
``submit(fn, *args) -> future`` whose futures have ``result()``
(``concurrent.futures.ProcessPoolExecutor``, ``ThreadPoolExecutor``).
"""

from __future__ import annotations

import functools
import json
import os
from typing import Any, Sequence

import numpy as np

import twopass

__all__ = ["render_path", "render_cameras", "solve", "illuminance", "annual", "viewfactors"]


@functools.lru_cache(maxsize=4)
def _cached_solution(path: str, size: int, mtime_ns: int) -> twopass.Solution:
    return twopass.load_solution(path)


def _solution(path: str) -> twopass.Solution:
    """The solution saved at ``path``, loaded once per process (again if
    the file changes)."""
    st = os.stat(path)
    return _cached_solution(path, st.st_size, st.st_mtime_ns)


@functools.lru_cache(maxsize=2)
def _cached_scene(path: str, size: int, mtime_ns: int) -> twopass.Scene:
    return twopass.load(path)


def _scene(path: str) -> twopass.Scene:
    """The scene file at ``path``, loaded once per process (again if it
    changes; the files it names are not watched)."""
    st = os.stat(path)
    return _cached_scene(path, st.st_size, st.st_mtime_ns)


def _gather_part(path: str, start: int, end: int, rays: int, settings: dict) -> np.ndarray:
    """One task of a shared-out gather: receivers ``start..end``."""
    return _scene(path).gather_range(start, end, rays, **settings)


def solve(
    executor: Any,
    scene: str | os.PathLike,
    *,
    parts: int = 8,
    quiet: bool = False,
    **settings: Any,
) -> twopass.Solution:
    """Solves the scene file ``scene`` here, its ray-cast final gather (the
    stage that dominates a big scene) split into ``parts`` ranges of
    receivers run on ``executor``; bitwise ``twopass.load(scene).solve(**settings)``.

    Each task loads the scene once per worker process and runs the stages
    before the gather itself (deterministic, so every process gets the
    same; on Sibenik about a fifth of the single-process time) before
    gathering its range. A scene the settings give the hemi-cube
    preprocess has no gather and is solved here alone. With a thread pool
    executor, use processes instead: the parts would queue on the thread
    pool the solve itself is waiting on."""
    if parts < 1:
        raise ValueError(f"parts {parts}: give 1 or more")
    path = os.path.abspath(os.fspath(scene))
    local = twopass.load(path)

    def share_out(n: int, rays: int) -> np.ndarray:
        bounds = [n * i // parts for i in range(parts + 1)]
        futures = [
            executor.submit(_gather_part, path, a, b, rays, dict(settings))
            for a, b in zip(bounds, bounds[1:])
            if b > a
        ]
        if not futures:
            return np.zeros((0, 4), dtype=np.float32)
        return np.concatenate([f.result() for f in futures])

    return local.solve(quiet=quiet, gather=share_out, **settings)


def _render_frames(path: str, cameras: Sequence[str], render: dict) -> list[np.ndarray]:
    """One task: the frames of ``cameras`` (camera JSON) of the solution
    at ``path``."""
    solution = _solution(path)
    return [
        solution.render(camera=twopass.Camera.from_json(c), quiet=True, **render)
        for c in cameras
    ]


def render_cameras(
    executor: Any,
    solution: str | os.PathLike,
    cameras: Sequence[twopass.Camera],
    *,
    frames_per_task: int = 1,
    **render: Any,
) -> list[np.ndarray]:
    """Renders ``cameras`` of the saved ``solution`` on ``executor``,
    ``frames_per_task`` frames a task; the frames in order, each equal to
    ``twopass.load_solution(solution).render(camera=c, **render)``."""
    if frames_per_task < 1:
        raise ValueError(f"frames_per_task {frames_per_task}: give 1 or more")
    path = os.path.abspath(os.fspath(solution))
    if not os.path.isfile(path):
        raise twopass.Error(f"{path}: no such solution file")
    jsons = [c.to_json() for c in cameras]
    chunks = [jsons[i : i + frames_per_task] for i in range(0, len(jsons), frames_per_task)]
    futures = [executor.submit(_render_frames, path, chunk, dict(render)) for chunk in chunks]
    frames: list[np.ndarray] = []
    for f in futures:
        frames.extend(f.result())
    return frames


def render_path(
    executor: Any,
    solution: str | os.PathLike,
    camera_path: str | os.PathLike,
    *,
    frames_per_task: int = 1,
    **render: Any,
) -> list[np.ndarray]:
    """The frames of the camera path file ``camera_path`` (as ``twopass
    render --camera-path`` reads it) of the saved ``solution``, rendered on
    ``executor``; equal to ``[s.render(camera=c, **render) for c in
    twopass.load_camera_path(camera_path)]``."""
    cameras = twopass.load_camera_path(camera_path)
    return render_cameras(
        executor, solution, cameras, frames_per_task=frames_per_task, **render
    )


def _illuminance_part(path: str, points: np.ndarray, normals: np.ndarray, first: int, kw: dict) -> np.ndarray:
    """One task: the lux of a chunk of sensors starting at sensor ``first``."""
    return _solution(path).illuminance(points, normals, first=first, **kw)


def illuminance(
    executor: Any,
    solution: str | os.PathLike,
    points: Any,
    normals: Any,
    *,
    sensors_per_task: int = 1000,
    **kw: Any,
) -> np.ndarray:
    """Lux at the sensors ``points`` facing ``normals`` (both (n, 3)) of the
    saved ``solution``, in chunks of ``sensors_per_task`` on ``executor``;
    bitwise ``twopass.load_solution(solution).illuminance(points, normals,
    **kw)`` (each sensor is seeded by its index in the whole grid)."""
    if sensors_per_task < 1:
        raise ValueError(f"sensors_per_task {sensors_per_task}: give 1 or more")
    path = os.path.abspath(os.fspath(solution))
    points = np.ascontiguousarray(points, dtype=np.float64)
    normals = np.ascontiguousarray(normals, dtype=np.float64)
    if points.shape != normals.shape or points.ndim != 2 or points.shape[1] != 3:
        raise ValueError(f"points and normals must both be (n, 3), not {points.shape} and {normals.shape}")
    n = len(points)
    futures = [
        executor.submit(_illuminance_part, path, points[a : a + sensors_per_task], normals[a : a + sensors_per_task], a, dict(kw))
        for a in range(0, n, sensors_per_task)
    ]
    if not futures:
        return np.zeros(0, dtype=np.float64)
    return np.concatenate([f.result() for f in futures])


def _stamp(path: str) -> tuple[str, int, int]:
    st = os.stat(path)
    return (path, st.st_size, st.st_mtime_ns)


@functools.lru_cache(maxsize=2)
def _cached_basis(scene: tuple, weather: tuple, sky_subdivision: int, settings: str) -> twopass.AnnualBasis:
    return twopass.annual_basis(
        scene[0], weather[0], sky_subdivision=sky_subdivision, quiet=True, **json.loads(settings)
    )


def _annual_part(
    scene: str, weather: str, points: Any, start: int, end: int, options: dict, settings: str
) -> tuple[np.ndarray, np.ndarray, list[str], dict]:
    """One task: the year at sensors ``start..end`` of the grid ``points``,
    the sky basis made once per worker process (again if a file changes)."""
    basis = _cached_basis(_stamp(scene), _stamp(weather), options["sky_subdivision"], settings)
    lux, sun = basis.sensors(points, start=start, end=end, rays=options["rays"], seed=options["seed"])
    return lux, sun, basis.hours, basis.basis


def annual(
    executor: Any,
    scene: str | os.PathLike,
    weather: str | os.PathLike,
    points: Any,
    *,
    sensors_per_task: int = 250,
    rays: int = 1024,
    seed: int = 0,
    sky_subdivision: int = 1,
    quiet: bool = False,
    **settings: Any,
) -> twopass.AnnualResult:
    """The annual daylight simulation of the scene file ``scene`` under the
    year of ``weather`` at the sensors ``points`` (a ``.pts`` file or an
    (n, 6) array), in shares of ``sensors_per_task`` sensors on
    ``executor``; bitwise ``twopass.annual(scene, weather, points, rays=,
    seed=, sky_subdivision=, **settings)`` (each sensor is seeded by its
    index in the whole grid).

    The shares are sensors, not hours or sky patches: a sensor's year (its
    gather over the sky basis, the product with the 8760 sky vectors, its
    shadow rays to the sun) needs no other sensor, while an hour needs
    every sensor's coefficients and a patch's solve every element's form
    factors. Each worker process makes the sky basis and the sky vectors
    once (cached by the files' path, size and modification time and the
    settings): on the side-lit room about 2 s of basis and 2 s of sky
    vectors, against about 2 ms a sensor (BENCHMARKS.md). The metrics are
    computed here from the rows put together. ``quiet`` is accepted for
    ``twopass.annual``'s signature; the workers are always quiet."""
    if sensors_per_task < 1:
        raise ValueError(f"sensors_per_task {sensors_per_task}: give 1 or more")
    scene = os.path.abspath(os.fspath(scene))
    weather = os.path.abspath(os.fspath(weather))
    for p in (scene, weather):
        if not os.path.isfile(p):
            raise twopass.Error(f"{p}: no such file")
    if isinstance(points, (str, os.PathLike)):
        points = os.path.abspath(os.fspath(points))
        n = len(twopass.load_points(points))  # errors name the file and line here
    else:
        points = np.ascontiguousarray(points, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 6:
            raise ValueError(f"points must be (n, 6) (x y z dx dy dz), not {points.shape}")
        n = len(points)
    if n == 0:
        raise twopass.Error("points: no sensors")
    options = dict(rays=rays, seed=seed, sky_subdivision=sky_subdivision)
    key = json.dumps(settings, sort_keys=True)
    futures = [
        executor.submit(_annual_part, scene, weather, points, a, min(a + sensors_per_task, n), options, key)
        for a in range(0, n, sensors_per_task)
    ]
    parts = [f.result() for f in futures]
    lux = np.concatenate([p[0] for p in parts])
    sun = np.concatenate([p[1] for p in parts])
    return twopass.AnnualResult.from_year(lux, sun, parts[0][2], parts[0][3])


def _viewfactor_part(model: Any, start: int, end: int, options: dict) -> tuple[int, int, np.ndarray, np.ndarray]:
    """One task: the share of rows ``start..end`` of the view factors."""
    area, values = twopass.view_factor_rows(model, start, end, **options)
    return start, end, area, values


def viewfactors(
    executor: Any,
    model: str | os.PathLike | Sequence[str | os.PathLike],
    *,
    rows_per_task: int = 8,
    accuracy: str = "hemicube",
    resolution: int = 256,
    subdivisions: int = 24,
    seed: int = 0,
) -> twopass.ViewFactors:
    """The view factors between the objects of ``model`` (an OBJ or glTF
    file, or a list of OBJ files), ``rows_per_task`` surfaces' rows a task
    on ``executor``; bitwise ``twopass.view_factors(model, ...)`` with the
    same options (matrix, names, areas, closure), in either accuracy.

    A task returns what its rows computed (the hemi-cubes of the rows'
    elements, or the exact integrals of the pairs whose first polygon is
    the rows'), and the matrix is put together here: the rows are coupled
    by reciprocity (hemi-cube mode) and by integrating each pair once
    (exact mode). Each task loads the model (the hemi-cube mode also
    meshes it), which is small next to its share."""
    if rows_per_task < 1:
        raise ValueError(f"rows_per_task {rows_per_task}: give 1 or more")
    if isinstance(model, (str, os.PathLike)):
        model = os.path.abspath(os.fspath(model))
    else:
        model = [os.path.abspath(os.fspath(p)) for p in model]
    n = len(twopass.view_factor_surfaces(model))
    options = dict(accuracy=accuracy, resolution=resolution, subdivisions=subdivisions, seed=seed)
    futures = [
        executor.submit(_viewfactor_part, model, a, min(a + rows_per_task, n), options)
        for a in range(0, n, rows_per_task)
    ]
    parts = [f.result() for f in futures]
    return twopass.view_factors_from_rows(model, parts, **options)
