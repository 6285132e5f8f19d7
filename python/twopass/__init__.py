"""twopass: two-pass global illumination (a radiosity preprocess and a
specular postprocess, Wallace, Cohen & Greenberg 1987), from Python.

The module is a thin layer over the Rust library (the one implementation);
the same scene gives the same image here as from the ``twopass`` command.

    import twopass
    scene = twopass.load("examples/cornell-box/scene.toml")
    solution = scene.solve()                 # progress on stderr; quiet=True for none
    image = solution.render(spp=16)          # float32 (height, width, 3), linear radiance
    solution.save("cornell.tpsol")

Settings are keyword arguments named as the scene file's keys
(docs/scene-format.md): ``scene.solve(method="raycast", threshold=1e-4)``,
or a table as a dict: ``solution.render(render={"seed": 2})``. Errors are
``twopass.Error``, whose ``path`` and ``line`` name the file at fault.
``twopass.annual`` runs the annual daylight simulation of ``twopass annual``.
``twopass.dask`` spreads camera paths, sensor grids, the ray-cast gather,
annual sensors and view-factor rows over a Dask cluster or any
``concurrent.futures`` executor (``annual_basis``, ``view_factor_rows`` and
``view_factors_from_rows`` are the shares it computes).
"""

from ._twopass import (
    AnnualBasis,
    AnnualResult,
    Camera,
    Error,
    Scene,
    Solution,
    ViewFactors,
    __version__,
    annual,
    annual_basis,
    load,
    load_camera,
    load_camera_path,
    load_points,
    load_solution,
    view_factor_rows,
    view_factor_surfaces,
    view_factors,
    view_factors_from_rows,
)

__all__ = [
    "AnnualBasis",
    "AnnualResult",
    "Camera",
    "Error",
    "Scene",
    "Solution",
    "ViewFactors",
    "__version__",
    "annual",
    "annual_basis",
    "load",
    "load_camera",
    "load_camera_path",
    "load_points",
    "load_solution",
    "view_factor_rows",
    "view_factor_surfaces",
    "view_factors",
    "view_factors_from_rows",
]
