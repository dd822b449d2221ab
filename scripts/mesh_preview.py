#!/usr/bin/env python3
"""Renders a mesh file (PLY, OBJ, STL, GLB) to a PNG, to look at what `marcher mesh` made.

    python scripts/mesh_preview.py MESH OUT.png [--size 640] [--azimuth 30] [--elevation 25]

The mesh is read by trimesh (an independent reader) and drawn by a small z-buffer
rasteriser: each triangle flat, its colour the mean of its vertex colours, lit by one
light from the viewer's upper left (faces seen from behind are drawn dark red, so a wrong
orientation shows). Needs numpy, trimesh and the marcher package (for the PNG).
"""

import argparse
import math

import numpy as np
import trimesh

import marcher


def rotation(azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    a, e = math.radians(azimuth_deg), math.radians(elevation_deg)
    ry = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    rx = np.array([[1, 0, 0], [0, math.cos(e), -math.sin(e)], [0, math.sin(e), math.cos(e)]])
    return rx @ ry


def render(mesh: trimesh.Trimesh, size: int, azimuth: float, elevation: float) -> np.ndarray:
    v = np.asarray(mesh.vertices, dtype=np.float64)
    f = np.asarray(mesh.faces, dtype=np.int64)
    centre = (v.min(0) + v.max(0)) / 2
    scale = np.linalg.norm(v.max(0) - v.min(0)) / 2
    p = (v - centre) / scale @ rotation(azimuth, elevation).T
    x = (p[:, 0] * 0.9 + 1) * size / 2
    y = (1 - p[:, 1] * 0.9) * size / 2
    z = p[:, 2]
    try:
        colours = np.asarray(mesh.visual.vertex_colors, dtype=np.float64)[:, :3] / 255.0
    except Exception:
        colours = np.full((len(v), 3), 0.7)
    colours = colours**2.2
    tri = p[f]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-30)
    light = np.array([-0.4, 0.5, 0.77])
    light /= np.linalg.norm(light)
    facing = normals[:, 2] > 0
    shade = 0.15 + 0.85 * np.clip(normals @ light, 0, 1)
    face_colour = colours[f].mean(1) * shade[:, None]
    face_colour[~facing] = [0.3, 0.02, 0.02]
    image = np.full((size, size, 3), 0.02)
    depth = np.full((size, size), -np.inf)
    # Far to near, so nearer faces overwrite: a painter's pass refined by the z-buffer.
    order = np.argsort(z[f].mean(1))
    for t in order:
        (a, b, c) = f[t]
        xs, ys = np.array([x[a], x[b], x[c]]), np.array([y[a], y[b], y[c]])
        x0, x1 = max(int(xs.min()), 0), min(int(xs.max()) + 1, size)
        y0, y1 = max(int(ys.min()), 0), min(int(ys.max()) + 1, size)
        if x0 >= x1 or y0 >= y1:
            continue
        gx, gy = np.meshgrid(np.arange(x0, x1) + 0.5, np.arange(y0, y1) + 0.5)
        d = (xs[1] - xs[0]) * (ys[2] - ys[0]) - (xs[2] - xs[0]) * (ys[1] - ys[0])
        if abs(d) < 1e-12:
            continue
        w1 = ((gx - xs[0]) * (ys[2] - ys[0]) - (xs[2] - xs[0]) * (gy - ys[0])) / d
        w2 = ((xs[1] - xs[0]) * (gy - ys[0]) - (gx - xs[0]) * (ys[1] - ys[0])) / d
        w0 = 1 - w1 - w2
        inside = (w0 >= 0) & (w1 >= 0) & (w2 >= 0)
        zz = w0 * z[a] + w1 * z[b] + w2 * z[c]
        region = depth[y0:y1, x0:x1]
        nearer = inside & (zz > region)
        region[nearer] = zz[nearer]
        image[y0:y1, x0:x1][nearer] = face_colour[t]
    return image.astype(np.float32)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mesh")
    ap.add_argument("out")
    ap.add_argument("--size", type=int, default=640)
    ap.add_argument("--azimuth", type=float, default=30.0)
    ap.add_argument("--elevation", type=float, default=25.0)
    args = ap.parse_args()
    mesh = trimesh.load(args.mesh, process=False, force="mesh")
    marcher.save_png(args.out, render(mesh, args.size, args.azimuth, args.elevation))


if __name__ == "__main__":
    main()
