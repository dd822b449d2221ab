"""Marcher: deterministic 3D fractals by sphere tracing, from Python.

The package drives the same engine as the ``marcher`` command::

    import marcher
    scene = marcher.Scene.load("scenes/julia.toml")
    image = marcher.render(scene, width=320, height=240)   # float32 (H, W, 3), linear
    marcher.save_png("julia.png", image, scene)           # sRGB, scene embedded

``marcher.distributed`` spreads tiles and animation frames over a Dask cluster.
"""

from ._marcher import Scene, SceneError, __version__, fractals, render, save_png

__all__ = ["Scene", "SceneError", "__version__", "fractals", "render", "save_png"]
