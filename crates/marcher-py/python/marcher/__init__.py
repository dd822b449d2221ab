"""Marcher: deterministic 3D fractals by sphere tracing, from Python.

The package drives the same engine as the ``marcher`` command::

    import marcher
    scene = marcher.Scene.load("scenes/julia.toml")
    image = marcher.render(scene, width=320, height=240)   # float32 (H, W, 3), linear
    marcher.save_png("julia.png", image, scene)           # sRGB, scene embedded

``marcher.distributed`` spreads tiles and animation frames over a Dask cluster.
"""

import os
from typing import Any, Optional, Union

import numpy as np

from . import _marcher
from ._marcher import Scene, SceneError, __version__, fractals, render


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


__all__ = ["Scene", "SceneError", "__version__", "fractals", "render", "save_png"]
