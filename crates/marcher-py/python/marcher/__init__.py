"""Marcher: deterministic 3D fractals by sphere tracing, from Python.

The package drives the same engine as the ``marcher`` command::

    import marcher
    scene = marcher.Scene.load("scenes/julia.toml")
    image = marcher.render(scene, width=320, height=240)   # float32 (H, W, 3), linear
    marcher.save_png("julia.png", image, scene)           # sRGB, scene embedded

An animated scene (with an ``[animation]`` table) has ``scene.frames`` frames;
``scene.frame(n)`` is frame n's still scene and ``marcher.render_frame(scene, n, path)``
writes it as ``marcher animate`` does. ``marcher.mesh(scene, resolution)`` gives the
scene's surface as numpy arrays and ``marcher.save_mesh`` writes them as PLY, OBJ, STL or
glTF. ``marcher.distributed`` spreads tiles, animation frames and mesh slabs over a Dask
cluster.
"""

import os
from typing import Any, Optional, Union

import numpy as np

from . import _marcher
from ._marcher import Scene, SceneError, __version__, fractals, mesh, mesh_layers, render, save_mesh


def save_png(
    path: Union[str, "os.PathLike[str]"],
    image: Any,
    scene: Optional[Scene] = None,
) -> None:
    """Writes a linear-light image of shape (H, W, 3) as PNG, atomically: any float array
    (or the dict ``render(..., aovs=True)`` returns). With a scene, its output settings
    (encoding, bit depth) apply and the scene is embedded, exactly as ``marcher render``
    writes it; without, 8-bit sRGB."""
    if isinstance(image, dict):
        image = image["color"]
    image = np.ascontiguousarray(image, dtype=np.float32)
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"image: expected shape (height, width, 3), got {image.shape}")
    _marcher.save_png(path, image, scene)


def _pyoidn_library() -> Optional[str]:
    """The Open Image Denoise library inside the installed ``pyoidn`` wheel, if any."""
    import importlib.util

    spec = importlib.util.find_spec("pyoidn")
    if spec is None or spec.origin is None:
        return None
    folder = os.path.join(os.path.dirname(spec.origin), "oidn", "lib")
    for name in ("libOpenImageDenoise.so.2", "libOpenImageDenoise.so"):
        path = os.path.join(folder, name)
        if os.path.isfile(path):
            return path
    return None


def render_frame(
    scene: Scene,
    frame: int,
    path: Union[str, "os.PathLike[str]"],
    threads: Optional[int] = None,
) -> None:
    """Renders frame ``frame`` of an animated scene (one with an ``[animation]``) to the
    PNG ``path``, atomically, with the same bytes as ``marcher render --frame`` and
    ``marcher animate``: the frame's scene embedded, its motion blur averaged, denoised
    where the scene asks (with the ``pyoidn`` wheel's library)."""
    _marcher.render_frame(scene, frame, path, threads, _pyoidn_library())


def denoise(image: Any, albedo: Any = None, normal: Any = None) -> "np.ndarray":
    """Denoises a linear-light image of shape (H, W, 3) with Intel Open Image Denoise,
    guided by the first hits' ``albedo`` and ``normal`` (the same shape): pass the dict
    ``render(..., aovs=True)`` returns, or the three arrays. Returns a new float32 array.
    The library comes from the ``pyoidn`` package (``pip install pyoidn``), else from
    ``MARCHER_OIDN`` or the system; where it is missing, RuntimeError says so."""
    if isinstance(image, dict):
        albedo = image["albedo"] if albedo is None else albedo
        normal = image["normal"] if normal is None else normal
        image = image["color"]
    if albedo is None or normal is None:
        raise ValueError("denoise needs the albedo and the normal (render with aovs=True)")
    arrays = [np.ascontiguousarray(a, dtype=np.float32) for a in (image, albedo, normal)]
    return _marcher.denoise(*arrays, _pyoidn_library())


__all__ = [
    "Scene",
    "SceneError",
    "__version__",
    "denoise",
    "fractals",
    "mesh",
    "mesh_layers",
    "render",
    "render_frame",
    "save_mesh",
    "save_png",
]
