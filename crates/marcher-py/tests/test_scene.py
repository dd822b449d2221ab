"""Scenes from files, TOML and dicts, round trips, errors and metadata."""

import os
import pickle
import subprocess
from pathlib import Path

import pytest

import marcher


def all_scene_files(root: Path) -> list[Path]:
    return sorted((root / "scenes").rglob("*.toml"))


def test_every_shipped_scene_round_trips_through_dict_and_toml(root):
    files = all_scene_files(root)
    assert len(files) > 10
    for f in files:
        s = marcher.Scene.load(f)
        assert marcher.Scene.from_dict(s.to_dict()) == s, f
        assert marcher.Scene.from_toml(s.to_toml()) == s, f


def test_the_seed_configuration_files_load(root):
    for f in sorted((root / "scenes" / "legacy").glob("Configuration_*.txt")):
        s = marcher.Scene.load(f)
        assert marcher.Scene.from_dict(s.to_dict()) == s, f


def test_save_then_load_gives_the_same_scene(tmp_path, julia_path):
    s = marcher.Scene.load(julia_path)
    s.save(tmp_path / "copy.toml")
    assert marcher.Scene.load(tmp_path / "copy.toml") == s


def test_a_dict_edit_changes_the_scene(julia_path):
    s = marcher.Scene.load(julia_path)
    d = s.to_dict()
    assert d["fractal"]["type"] == "quat_julia"
    d["image"]["width"] = 123
    d["fractal"]["c"][0] = 0.25
    t = marcher.Scene.from_dict(d)
    assert t != s
    assert t.width == 123
    assert t.to_dict()["fractal"]["c"][0] == 0.25


def test_a_sparse_dict_takes_defaults():
    s = marcher.Scene.from_dict({"fractal": {"type": "sphere"}, "image": {"width": 32, "height": 16}})
    assert (s.fractal, s.width, s.height) == ("sphere", 32, 16)


def test_scenes_pickle(julia_path):
    s = marcher.Scene.load(julia_path)
    assert pickle.loads(pickle.dumps(s)) == s


def test_file_errors_carry_the_command_line_message(tmp_path, marcher_bin):
    bad = tmp_path / "bad.toml"
    bad.write_text('version = 1\n[camera]\nfov_y_deg = 500.0\n')
    with pytest.raises(marcher.SceneError) as e:
        marcher.Scene.load(bad)
    cli = subprocess.run(
        [marcher_bin, "render", bad, "-o", tmp_path / "x.png"], capture_output=True, text=True
    )
    assert cli.returncode == 2
    assert cli.stderr.strip() == f"marcher: {e.value}"
    assert "bad.toml:3:" in str(e.value) and "camera.fov_y_deg" in str(e.value)
    assert not (tmp_path / "x.png").exists()


def test_missing_files_and_unknown_keys_are_scene_errors(tmp_path):
    with pytest.raises(marcher.SceneError, match="nope.toml"):
        marcher.Scene.load(tmp_path / "nope.toml")
    with pytest.raises(marcher.SceneError, match="colour"):
        marcher.Scene.from_toml("version = 1\ncolour = 3\n", "typo.toml")


def test_dict_errors_name_the_field():
    with pytest.raises(marcher.SceneError, match=r"^scene dict: camera\.fov_y_deg: "):
        marcher.Scene.from_dict({"camera": {"fov_y_deg": -4.0}})
    with pytest.raises(marcher.SceneError, match="bogus"):
        marcher.Scene.from_dict({"fractal": {"type": "bogus"}})
    with pytest.raises(TypeError, match=r"image\.width: cannot hold a object"):
        marcher.Scene.from_dict({"image": {"width": object()}})
    assert issubclass(marcher.SceneError, ValueError)


def test_fractals_lists_every_formula_with_parameter_metadata():
    fs = {f["name"]: f for f in marcher.fractals()}
    assert {"quat_julia", "sierpinski", "kifs", "sphere", "mandelbrot2d", "julia2d"} <= set(fs)
    julia = fs["quat_julia"]
    names = [p["name"] for p in julia["params"]]
    assert "c" in names
    for f in fs.values():
        for p in f["params"]:
            assert p["doc"], (f["name"], p["name"])
            d = p["default"]
            values = d if isinstance(d, list) else [d]
            for v in values:
                assert p["min"] <= float(v) <= p["max"], (f["name"], p["name"], v)
    assert fs["sphere"]["exact"] is True
    new = {"mandelbulb", "mandelbox", "quat_mandelbrot", "quat_cubic_julia", "hypercomplex_julia", "hybrid"}
    assert new <= set(fs)
    steps = {s["name"]: s for s in fs["hybrid"]["steps"]}
    assert {"box_fold", "sphere_fold", "mandelbulb", "quat_square", "menger", "add_point"} <= set(steps)
    assert [p["name"] for p in steps["mandelbulb"]["params"]][0] == "power"
    assert steps["mandelbulb"]["params"][0]["default"] == 8.0


def test_a_hybrid_scene_round_trips_through_its_dict():
    chain = [
        {"type": "mandelbulb", "power": 6.0, "last": 2},
        {"type": "add_point", "last": 2},
        {"type": "box_fold", "first": 3},
        {"type": "scale", "scale": -1.5, "first": 3, "repeat": 2},
        {"type": "add_point", "first": 3},
    ]
    scene = marcher.Scene.from_dict({"fractal": {"type": "hybrid", "bound": 3.0, "step": chain}})
    d = scene.to_dict()
    assert d["fractal"]["bound"] == 3.0
    assert [s["type"] for s in d["fractal"]["step"]] == [s["type"] for s in chain]
    assert d["fractal"]["step"][3]["repeat"] == 2
    assert marcher.Scene.from_dict(d).to_dict() == d
    with pytest.raises(marcher.SceneError, match=r"fractal\.step\[1\]\.type: unknown step `nope`"):
        marcher.Scene.from_dict({"fractal": {"type": "hybrid", "step": [chain[0], {"type": "nope"}]}})


def test_the_package_ships_type_information():
    pkg = Path(marcher.__file__).parent
    assert (pkg / "py.typed").exists()
    assert (pkg / "_marcher.pyi").exists()
    assert marcher.__version__


def test_special_files_are_refused_at_once(tmp_path):
    fifo = tmp_path / "scene.fifo"
    os.mkfifo(fifo)
    with pytest.raises(marcher.SceneError, match="not a regular file"):
        marcher.Scene.load(str(fifo))
    with pytest.raises(marcher.SceneError, match="is a directory"):
        marcher.Scene.load(str(tmp_path))
