"""Type stubs of the native module (re-exported by ``marcher``)."""

import os
from typing import Any, Literal, Optional, overload

import numpy as np
import numpy.typing as npt

__version__: str

class SceneError(ValueError):
    """A scene that could not be read or is not valid; the message names the file, line
    and field, as the ``marcher`` command prints it."""

class Scene:
    """A Marcher scene: fractal, camera, lights, colouring and image settings."""

    @staticmethod
    def load(path: str | os.PathLike[str]) -> Scene:
        """Reads TOML, a PNG rendered by Marcher, or the seed's configuration files."""
    @staticmethod
    def from_toml(text: str, name: str = "<string>") -> Scene: ...
    @staticmethod
    def from_dict(d: dict[str, Any]) -> Scene:
        """Same schema as the TOML files; every key optional."""
    def to_toml(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    def save(self, path: str | os.PathLike[str]) -> None: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def samples(self) -> int: ...
    @property
    def fractal(self) -> str: ...
    @property
    def animated(self) -> bool: ...
    @property
    def frames(self) -> int: ...
    @property
    def fps(self) -> float | None: ...
    def frame(self, n: int) -> Scene:
        """The still scene of frame ``n`` of the animation."""
    def _frame_toml(self, n: int) -> str: ...
    def _repr_png_(self) -> bytes: ...
    def __eq__(self, other: object) -> bool: ...

@overload
def render(
    scene: Scene,
    width: int | None = None,
    height: int | None = None,
    samples: int | None = None,
    threads: int | None = None,
    aovs: Literal[False] = False,
    region: tuple[int, int, int, int] | None = None,
    device: Literal["cpu", "gpu", "auto"] = "cpu",
) -> npt.NDArray[np.float32]: ...
@overload
def render(
    scene: Scene,
    width: int | None = None,
    height: int | None = None,
    samples: int | None = None,
    threads: int | None = None,
    *,
    aovs: Literal[True],
    region: tuple[int, int, int, int] | None = None,
    device: Literal["cpu", "gpu", "auto"] = "cpu",
) -> dict[str, npt.NDArray[Any]]: ...
def save_png(
    path: str | os.PathLike[str],
    image: npt.NDArray[np.float32],
    scene: Scene | None = None,
) -> None:
    """The native writer; ``marcher.save_png`` also takes any float array or an AOV dict."""
def render_frame(
    scene: Scene,
    frame: int,
    path: str | os.PathLike[str],
    threads: int | None = None,
    library: str | None = None,
) -> None:
    """Frame ``frame`` of an animated scene to a PNG, as ``marcher animate`` writes it."""
def embedded_scene(path: str | os.PathLike[str]) -> str | None: ...
def fractals() -> list[dict[str, Any]]: ...
def denoise(
    color: np.ndarray,
    albedo: np.ndarray,
    normal: np.ndarray,
    library: Optional[str] = ...,
) -> np.ndarray: ...
def mesh(
    scene: Scene,
    resolution: int = 256,
    bounds: tuple[float, float, float, float, float, float] | None = None,
    level: float | None = None,
    min_size: float | None = None,
    decimate: int | None = None,
    threads: int | None = None,
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32], npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    """The scene's surface as (vertices, faces, normals, colours): float32 (V, 3) positions,
    uint32 (F, 3) triangles (counter-clockwise from outside), float32 unit normals and
    float32 linear colours."""
def mesh_layers(
    scene: Scene,
    resolution: int = 256,
    bounds: tuple[float, float, float, float, float, float] | None = None,
    level: float | None = None,
) -> tuple[int, float]:
    """The layers (cells along z) of the scene's mesh grid, and the iso level used."""
def _mesh_part(
    scene: Scene,
    resolution: int,
    start: int,
    end: int,
    bounds: tuple[float, float, float, float, float, float] | None = None,
    level: float | None = None,
    threads: int | None = None,
) -> tuple[
    npt.NDArray[np.float32], npt.NDArray[np.uint32], npt.NDArray[np.float32], npt.NDArray[np.float32], int, int
]: ...
def save_mesh(
    path: str | os.PathLike[str],
    vertices: npt.NDArray[np.float32],
    faces: npt.NDArray[np.uint32],
    normals: npt.NDArray[np.float32] | None = None,
    colours: npt.NDArray[np.float32] | None = None,
) -> None:
    """Writes a mesh atomically as .ply, .obj, .stl or .glb (by the extension)."""
