# Type hints of the compiled module (python/src/*.rs).
from os import PathLike
from typing import Any, Callable, Sequence

import numpy as np
import numpy.typing as npt

_Path = str | PathLike[str]

__version__: str

class Error(Exception):
    """A twopass error; ``path`` and ``line`` name the file at fault."""

    path: str | None
    line: int | None

class Camera:
    def __init__(
        self,
        eye: Sequence[float],
        target: Sequence[float],
        up: Sequence[float] = ...,
        vfov_deg: float = 40.0,
        width: int = 512,
        height: int = 512,
    ) -> None: ...
    @property
    def eye(self) -> list[float]: ...
    @property
    def target(self) -> list[float]: ...
    @property
    def up(self) -> list[float]: ...
    @property
    def vfov_deg(self) -> float: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> Camera: ...

class Scene:
    @property
    def settings(self) -> dict[str, dict[str, Any]]: ...
    @property
    def camera(self) -> Camera | None: ...
    @property
    def polygons(self) -> int: ...
    @property
    def objects(self) -> list[str]: ...
    def solve(
        self,
        quiet: bool = False,
        gather: Callable[[int, int], npt.NDArray[np.float32]] | None = None,
        **settings: Any,
    ) -> Solution: ...
    def gather_range(
        self, start: int, end: int, rays: int, **settings: Any
    ) -> npt.NDArray[np.float32]: ...

class Solution:
    def save(self, path: _Path) -> None: ...
    @property
    def camera(self) -> Camera | None: ...
    @property
    def settings(self) -> dict[str, dict[str, Any]]: ...
    @property
    def report(self) -> dict[str, Any]: ...
    @property
    def vertex_radiosity(self) -> npt.NDArray[np.float32]: ...
    def illuminance(
        self,
        points: npt.ArrayLike,
        normals: npt.ArrayLike,
        *,
        rays: int = 256,
        direct_estimates: int = 16,
        seed: int = 0,
        first: int = 0,
    ) -> npt.NDArray[np.float64]: ...
    def render(
        self,
        camera: Camera | _Path | None = None,
        *,
        spp: int | None = None,
        width: int | None = None,
        height: int | None = None,
        diffuse_only: bool = False,
        quiet: bool = False,
        **render: Any,
    ) -> npt.NDArray[np.float32]: ...

class ViewFactors:
    @property
    def names(self) -> list[str]: ...
    @property
    def areas(self) -> npt.NDArray[np.float64]: ...
    @property
    def matrix(self) -> npt.NDArray[np.float64]: ...
    @property
    def closure(self) -> npt.NDArray[np.float64]: ...
    def get(self, from_: str, to: str) -> float: ...
    def to_json(self) -> str: ...

class AnnualResult:
    @property
    def illuminance(self) -> npt.NDArray[np.float32]: ...
    @property
    def direct_sun(self) -> npt.NDArray[np.float32]: ...
    @property
    def hours(self) -> list[str]: ...
    @property
    def metrics(self) -> dict[str, Any]: ...
    @property
    def basis(self) -> dict[str, Any]: ...
    @staticmethod
    def from_year(
        illuminance: npt.NDArray[np.float32],
        direct_sun: npt.NDArray[np.float32],
        hours: list[str],
        basis: dict[str, Any],
    ) -> AnnualResult: ...

class AnnualBasis:
    """The part of ``annual`` every share of sensors needs (the sky basis
    and the year's sky vectors)."""
    @property
    def hours(self) -> list[str]: ...
    @property
    def basis(self) -> dict[str, Any]: ...
    def sensors(
        self,
        points: npt.ArrayLike | _Path,
        *,
        start: int = 0,
        end: int | None = None,
        rays: int = 1024,
        seed: int = 0,
        quiet: bool = True,
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]: ...

def load(path: _Path | Sequence[_Path]) -> Scene: ...
def load_solution(path: _Path) -> Solution: ...
def load_camera(path: _Path) -> Camera: ...
def load_camera_path(path: _Path) -> list[Camera]: ...
def load_points(path: _Path) -> npt.NDArray[np.float64]: ...
def view_factors(
    path: _Path | Sequence[_Path],
    *,
    accuracy: str = "hemicube",
    resolution: int = 256,
    subdivisions: int = 24,
    seed: int = 0,
    quiet: bool = True,
) -> ViewFactors: ...
def view_factor_rows(
    path: _Path | Sequence[_Path],
    start: int,
    end: int,
    *,
    accuracy: str = "hemicube",
    resolution: int = 256,
    subdivisions: int = 24,
    seed: int = 0,
    quiet: bool = True,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def view_factor_surfaces(path: _Path | Sequence[_Path]) -> list[str]: ...
def view_factors_from_rows(
    path: _Path | Sequence[_Path],
    parts: Sequence[tuple[int, int, npt.NDArray[np.float64], npt.NDArray[np.float64]]],
    *,
    accuracy: str = "hemicube",
    resolution: int = 256,
    subdivisions: int = 24,
    seed: int = 0,
) -> ViewFactors: ...
def annual(
    scene: Scene | _Path,
    weather: _Path,
    points: npt.ArrayLike | _Path,
    *,
    rays: int = 1024,
    seed: int = 0,
    sky_subdivision: int = 1,
    quiet: bool = False,
    **settings: Any,
) -> AnnualResult: ...
def annual_basis(
    scene: Scene | _Path,
    weather: _Path,
    *,
    sky_subdivision: int = 1,
    quiet: bool = False,
    **settings: Any,
) -> AnnualBasis: ...
