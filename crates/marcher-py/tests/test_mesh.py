"""Meshes read back by an independent reader (trimesh): every format of `marcher mesh`
watertight and consistently oriented for a sphere, a Julia set, the Menger sponge and a
CSG scene; the sphere's volume and area; the Python API and its refusals."""

import math
import subprocess

import numpy as np
import pytest
import trimesh

import marcher

SCENES = ["sphere.toml", "julia.toml", "kifs_menger.toml", "difference.toml"]


def _check_clean(mesh: trimesh.Trimesh, what: str) -> None:
    assert mesh.is_watertight, f"{what}: not watertight"
    assert mesh.is_winding_consistent, f"{what}: inconsistent winding"
    assert mesh.volume > 0, f"{what}: faces point inward"
    assert mesh.nondegenerate_faces().all(), f"{what}: degenerate triangles"
    # Every edge is shared by exactly two faces: manifold.
    edges = np.sort(mesh.edges, axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert (counts == 2).all(), f"{what}: {np.count_nonzero(counts != 2)} edges not shared by two faces"


def _piece_sizes(mesh: trimesh.Trimesh) -> list[float]:
    """The bounding-box diagonal of each connected piece (union-find over the faces)."""
    parent = list(range(len(mesh.vertices)))

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for a, b, c in mesh.faces:
        for x, y in ((a, b), (b, c)):
            rx, ry = find(int(x)), find(int(y))
            if rx != ry:
                parent[max(rx, ry)] = min(rx, ry)
    roots = np.array([find(v) for v in range(len(mesh.vertices))])
    used = np.unique(mesh.faces)
    sizes = []
    for r in np.unique(roots[used]):
        p = mesh.vertices[roots == r]
        sizes.append(float(np.linalg.norm(p.max(0) - p.min(0))))
    return sizes


@pytest.mark.parametrize("name", SCENES)
def test_every_format_of_the_cli_is_a_closed_oriented_manifold(name, root, marcher_bin, tmp_path):
    counts = set()
    for ext in ["ply", "obj", "stl", "glb"]:
        out = tmp_path / f"m.{ext}"
        subprocess.run(
            [marcher_bin, "mesh", root / "scenes" / name, "-o", out, "-r", "48", "--quiet"], check=True
        )
        # STL has no shared vertices: trimesh merges them by position to see its topology.
        mesh = trimesh.load(out, force="mesh", process=(ext == "stl"))
        _check_clean(mesh, f"{name} as .{ext}")
        counts.add(len(mesh.faces))
    assert len(counts) == 1, f"{name}: the formats hold different meshes {counts}"


def test_the_ply_holds_the_scene_colours_and_outward_normals(root, marcher_bin, tmp_path):
    out = tmp_path / "s.ply"
    subprocess.run([marcher_bin, "mesh", root / "scenes" / "sphere.toml", "-o", out, "-r", "32"], check=True)
    mesh = trimesh.load(out, process=False)
    # The sphere's diffuse colour (0.7, 0.25, 0.2) in 8-bit sRGB.
    srgb = [round(255 * (1.055 * c ** (1 / 2.4) - 0.055)) for c in (0.7, 0.25, 0.2)]
    assert (mesh.visual.vertex_colors[:, :3] == srgb).all()
    unit = mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)
    assert (np.einsum("ij,ij->i", unit, mesh.vertex_normals) > 0.99).all()


def test_a_sphere_has_its_volume_and_area_and_they_converge(root):
    scene = marcher.Scene.load(root / "scenes" / "sphere.toml")
    errors = []
    for n in [32, 64, 128]:
        v, f, normals, colours = marcher.mesh(scene, n)
        assert v.dtype == np.float32 and f.dtype == np.uint32 and v.shape == normals.shape == colours.shape
        mesh = trimesh.Trimesh(v, f, process=False)
        _check_clean(mesh, f"sphere at {n}")
        errors.append((abs(mesh.volume / (4 / 3 * math.pi) - 1), abs(mesh.area / (4 * math.pi) - 1)))
    assert max(errors[1]) < 0.01, errors
    assert errors[0][0] > errors[1][0] > errors[2][0] and errors[0][1] > errors[1][1] > errors[2][1], errors


def test_python_cleaning_and_saving(root, tmp_path):
    scene = marcher.Scene.load(root / "scenes" / "kifs_menger.toml")
    v, f, n, c = marcher.mesh(scene, 64)
    whole = trimesh.Trimesh(v, f, process=False)
    v2, f2, _, _ = marcher.mesh(scene, 64, min_size=0.3, decimate=len(f) // 2)
    cleaned = trimesh.Trimesh(v2, f2, process=False)
    _check_clean(cleaned, "cleaned sponge")
    assert len(f2) <= len(f) // 2 < len(f)
    # No piece left is smaller than min_size, and the sponge had such pieces.
    assert min(_piece_sizes(cleaned)) >= 0.3 > min(_piece_sizes(whole))
    for ext in ["ply", "obj", "stl", "glb"]:
        path = tmp_path / f"saved.{ext}"
        marcher.save_mesh(path, v, f, n, c)
        back = trimesh.load(path, force="mesh", process=(ext == "stl"))
        assert len(back.faces) == len(f)
        _check_clean(back, f"saved .{ext}")


def test_bad_requests_raise_and_write_nothing(root, tmp_path):
    scene = marcher.Scene.load(root / "scenes" / "sphere.toml")
    with pytest.raises(ValueError, match="resolution"):
        marcher.mesh(scene, 1)
    with pytest.raises(ValueError, match="bounds"):
        marcher.mesh(scene, 16, bounds=(1, 0, 0, 0, 1, 1))
    with pytest.raises(ValueError, match="--bounds"):
        marcher.mesh(marcher.Scene.load(root / "scenes" / "spheres.toml"), 16)
    v = np.zeros((3, 3), np.float32)
    with pytest.raises(ValueError, match="vertex 3 of 3"):
        marcher.save_mesh(tmp_path / "m.ply", v, np.array([[0, 1, 3]], np.uint32))
    with pytest.raises(ValueError, match="no triangles"):
        marcher.save_mesh(tmp_path / "m.glb", v, np.zeros((0, 3), np.uint32))
    with pytest.raises(ValueError, match="finite"):
        marcher.save_mesh(tmp_path / "m.ply", np.full((3, 3), np.nan, np.float32), np.array([[0, 1, 2]], np.uint32))
    with pytest.raises(ValueError, match=".ply, .obj"):
        marcher.save_mesh(tmp_path / "m.txt", v, np.array([[0, 1, 2]], np.uint32))
    assert list(tmp_path.iterdir()) == []
