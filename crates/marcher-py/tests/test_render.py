"""Rendering into numpy: the CLI's pixels, AOVs, regions, threads, the GIL and Ctrl-C."""

import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import marcher


@pytest.fixture(scope="module")
def julia(julia_path):
    return marcher.Scene.load(julia_path)


def sized(scene, **image):
    d = scene.to_dict()
    d["image"].update(image)
    return marcher.Scene.from_dict(d)


def test_render_is_a_linear_float_image_of_the_fractal(julia):
    im = marcher.render(julia, width=96, height=72)
    assert im.shape == (72, 96, 3) and im.dtype == np.float32
    assert np.isfinite(im).all()
    # The fractal is there: not one colour, the centre differs from the corner.
    assert im.std() > 0.02
    assert not np.allclose(im[36, 48], im[0, 0])


@pytest.mark.parametrize("bits", [8, 16])
def test_render_and_save_png_write_the_bytes_of_the_command_line(tmp_path, julia, julia_path, marcher_bin, bits):
    d = julia.to_dict()
    d["output"]["bit_depth"] = bits
    src = tmp_path / "scene.toml"
    scene = marcher.Scene.from_dict(d)
    scene.save(src)
    cli_png = tmp_path / "cli.png"
    subprocess.run(
        [marcher_bin, "render", src, "--width", "80", "--height", "60", "-o", cli_png, "--quiet"],
        check=True,
    )
    small = sized(scene, width=80, height=60)
    py_png = tmp_path / "py.png"
    marcher.save_png(py_png, marcher.render(small), small)
    assert py_png.read_bytes() == cli_png.read_bytes()
    # The PNG carries its scene.
    assert marcher.Scene.load(py_png) == small


def test_save_png_without_a_scene_writes_plain_srgb(tmp_path):
    im = np.zeros((4, 5, 3), dtype=np.float32)
    im[..., 0] = 1.0
    marcher.save_png(tmp_path / "red.png", im)
    data = (tmp_path / "red.png").read_bytes()
    assert data.startswith(b"\x89PNG")
    with pytest.raises(marcher.SceneError, match="carries no Marcher scene"):
        marcher.Scene.load(tmp_path / "red.png")
    with pytest.raises(ValueError, match=r"shape \(height, width, 3\)"):
        marcher.save_png(tmp_path / "bad.png", np.zeros((4, 5, 4), dtype=np.float32))
    with pytest.raises(ValueError, match=r"shape \(height, width, 3\)"):
        marcher.save_png(tmp_path / "bad.png", np.zeros((4, 5)))
    with pytest.raises(OSError, match="cannot write"):
        marcher.save_png(tmp_path / "no" / "such" / "dir.png", im)


def test_aovs_add_depth_normal_steps_ao_and_albedo(julia):
    r = marcher.render(julia, width=64, height=48, samples=1, aovs=True)
    assert set(r) == {"color", "depth", "normal", "steps", "ao", "albedo"}
    assert r["ao"].shape == (48, 64) and (r["ao"] == 1).all()  # occlusion is off
    assert r["albedo"].shape == (48, 64, 3)
    assert r["color"].shape == (48, 64, 3)
    assert r["depth"].shape == (48, 64) and r["depth"].dtype == np.float32
    assert r["normal"].shape == (48, 64, 3)
    assert r["steps"].shape == (48, 64) and r["steps"].dtype == np.uint32
    hit = np.isfinite(r["depth"])
    assert hit.any() and not hit.all()
    lengths = np.linalg.norm(r["normal"][hit], axis=1)
    assert np.allclose(lengths, 1.0, atol=1e-3)
    assert (r["normal"][~hit] == 0).all()
    assert np.array_equal(r["color"], marcher.render(julia, width=64, height=48, samples=1))


def test_a_region_is_the_matching_slice_of_the_whole_render(julia):
    whole = marcher.render(julia, width=70, height=50)
    part = marcher.render(julia, width=70, height=50, region=(13, 7, 40, 30))
    assert np.array_equal(part.view(np.uint32), whole[7:37, 13:53].view(np.uint32))
    with pytest.raises(ValueError, match="does not fit"):
        marcher.render(julia, width=70, height=50, region=(60, 0, 20, 10))


def test_thread_counts_give_identical_images(julia):
    a = marcher.render(julia, width=64, height=48, threads=1)
    b = marcher.render(julia, width=64, height=48, threads=2)
    assert np.array_equal(a.view(np.uint32), b.view(np.uint32))


def test_bad_arguments_are_clear_errors(julia):
    with pytest.raises(ValueError, match="threads: must be between 1 and 1024"):
        marcher.render(julia, width=8, height=8, threads=0)
    with pytest.raises(marcher.SceneError, match="^width: "):
        marcher.render(julia, width=0)
    with pytest.raises(ValueError, match="limit"):
        marcher.render(julia, width=65535, height=65535)
    with pytest.raises(ValueError, match="threads: must be between 1 and 1024, got -1"):
        marcher.render(julia, width=8, height=8, threads=-1)
    with pytest.raises(ValueError, match="width: must be a whole number"):
        marcher.render(julia, width=-1)
    with pytest.raises(ValueError, match="region: must be a whole number"):
        marcher.render(julia, width=8, height=8, region=(-1, 0, 2, 2))


def test_the_gil_is_released_while_rendering(julia):
    # The main thread keeps a clock while another thread renders. Were the GIL held through
    # the render, the clock would stop for the whole render: its longest gap would be the
    # render's time. Released, its gaps are Python's thread switches (milliseconds).
    started = threading.Event()
    times = {}

    def work():
        started.set()
        t0 = time.perf_counter()
        marcher.render(julia, width=1000, height=750, samples=3, threads=1)
        times["render"] = (t0, time.perf_counter())

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    stamps = []
    while "render" not in times:
        stamps.append(time.perf_counter())
    t.join()
    t0, t1 = times["render"]
    inside = [s for s in stamps if t0 <= s <= t1]
    assert t1 - t0 > 0.05, "the render is too short to tell"
    gaps = [b - a for a, b in zip([t0] + inside, inside + [t1])]
    assert max(gaps) < 0.5 * (t1 - t0), f"the clock stopped for {max(gaps):.3f} of {t1 - t0:.3f} s"


def _seconds_from_ctrl_c_to_exit(render_line):
    """Runs `render_line` in a child Python after loading `marcher`, sends SIGINT half a
    second into it, and returns how long the child took to stop, with its stderr."""
    # Python leaves SIGINT ignored when it starts ignored (as under a background job of a
    # non-interactive shell), so the child puts back the handler a terminal would give it.
    code = (
        "import marcher, signal\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "print('started', flush=True)\n"
        f"{render_line}\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "started"
        time.sleep(0.5)
        p.send_signal(signal.SIGINT)
        sent = time.monotonic()
        _, err = p.communicate(timeout=60)
        stopped_after = time.monotonic() - sent
    finally:
        p.kill()
    assert p.returncode != 0
    return stopped_after, err


def test_ctrl_c_cancels_a_render_promptly(julia_path):
    # A render that would take many minutes; SIGINT must stop it within seconds.
    stopped_after, err = _seconds_from_ctrl_c_to_exit(
        f"marcher.render(marcher.Scene.load({str(julia_path)!r}), width=8000, height=6000, samples=4)"
    )
    assert "KeyboardInterrupt" in err
    assert stopped_after < 5, f"{stopped_after:.1f} s after Ctrl-C"


def test_repr_png_shows_the_scene(julia):
    png = julia._repr_png_()
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    width = int.from_bytes(png[16:20], "big")
    assert 0 < width <= 640
    assert "quat_julia" in repr(julia)


def test_save_png_takes_float64_arrays_and_aov_dicts(tmp_path, julia):
    small = sized(julia, width=40, height=30)
    r = marcher.render(small, aovs=True)
    marcher.save_png(tmp_path / "a.png", r["color"], small)
    marcher.save_png(tmp_path / "b.png", r, small)
    marcher.save_png(tmp_path / "c.png", r["color"].astype(np.float64), small)
    a = (tmp_path / "a.png").read_bytes()
    assert a == (tmp_path / "b.png").read_bytes() == (tmp_path / "c.png").read_bytes()


def test_ctrl_c_stops_a_tiny_slow_image_within_its_band():
    # One band of 16x12 pixels, each 32x32 samples of 100,000 iterations: the cancel must be
    # seen inside the band, not after it.
    stopped_after, err = _seconds_from_ctrl_c_to_exit(
        "marcher.render(marcher.Scene.from_dict({'fractal': {'type': 'mandelbrot2d',"
        " 'iterations': 100000, 'center': [-0.1, 0.0], 'view_width': 0.2}}),"
        " width=16, height=12, samples=32)"
    )
    assert "KeyboardInterrupt" in err
    assert stopped_after < 5, f"{stopped_after:.1f} s after Ctrl-C"


def test_save_png_writes_through_a_link_and_refuses_a_directory(tmp_path, julia):
    img = marcher.render(julia, width=8, height=6)
    (tmp_path / "real.png").write_bytes(b"old")
    (tmp_path / "link.png").symlink_to("real.png")
    marcher.save_png(str(tmp_path / "link.png"), img, julia)
    assert (tmp_path / "link.png").is_symlink()
    assert (tmp_path / "real.png").read_bytes().startswith(b"\x89PNG")
    (tmp_path / "folder").mkdir()
    with pytest.raises(OSError, match="is a directory"):
        marcher.save_png(str(tmp_path / "folder"), img, julia)


def test_occlusion_fog_and_glow_are_scene_fields_that_change_the_picture(julia_path):
    d = marcher.Scene.load(julia_path).to_dict()
    assert d["ao"]["mode"] == "off" and d["fog"]["density"] == 0 and d["glow"]["intensity"] == 0
    assert d["material"]["occlusion"] == 1 and d["output"]["tone_map"] == "none"
    plain = marcher.Scene.from_dict(d)
    d["ao"] = {"mode": "rays", "samples": 8, "length": 0.5}
    d["material"]["ambient"] = [0.5, 0.5, 0.5]
    occluded = marcher.Scene.from_dict(d)
    assert occluded.to_dict()["ao"]["mode"] == "rays"
    a = marcher.render(plain, width=48, height=36, samples=1, aovs=True)
    b = marcher.render(occluded, width=48, height=36, samples=1, aovs=True)
    hit = np.isfinite(b["depth"])
    assert (b["ao"][hit] <= 1).all() and (b["ao"][hit] >= 0).all() and (b["ao"][hit] < 1).any()
    d["fog"] = {"density": 1.0, "color": [1.0, 0.0, 0.0]}
    foggy = marcher.render(marcher.Scene.from_dict(d), width=48, height=36, samples=1)
    assert np.allclose(foggy[~hit], [1.0, 0.0, 0.0])
    assert not np.array_equal(a["color"], b["color"])
    with pytest.raises(marcher.SceneError, match="ao.mode"):
        marcher.Scene.from_dict({"ao": {"mode": "sometimes"}})


def test_the_denoiser_brings_16_paths_closer_to_4096(root):
    # The shipped showcase (the Julia set in the HDR sky, whose small sun and soft boxes
    # leave visible noise at 16 paths), small: 16 paths per pixel denoised with Open Image
    # Denoise (from the pyoidn wheel) against 4096 paths, by mean absolute error.
    scene = marcher.Scene.load(root / "scenes" / "julia_env_path.toml")
    assert scene.to_dict()["render"]["mode"] == "path"
    noisy = marcher.render(scene, width=64, height=48, samples=16, aovs=True)
    reference = marcher.render(scene, width=64, height=48, samples=4096)
    clean = marcher.denoise(noisy)
    assert clean.shape == noisy["color"].shape and clean.dtype == np.float32
    before = np.abs(noisy["color"] - reference).mean()
    after = np.abs(clean - reference).mean()
    print(f"mean error against 4096 paths: {before:.5f} at 16 paths, {after:.5f} denoised")
    assert after < 0.9 * before, (before, after)
    # Arrays work as well as the dict; a wrong shape or a library that is not there is a
    # clear error.
    again = marcher.denoise(noisy["color"], noisy["albedo"], noisy["normal"])
    assert np.array_equal(again, clean)
    with pytest.raises(ValueError, match="albedo"):
        marcher.denoise(noisy["color"], noisy["albedo"][:2], noisy["normal"])
    with pytest.raises(RuntimeError, match="nowhere.so"):
        marcher._marcher.denoise(noisy["color"], noisy["albedo"], noisy["normal"], "/nowhere.so")


def test_the_command_line_denoises_with_the_wheels_library(tmp_path, root, marcher_bin):
    import os

    out, plain = tmp_path / "clean.png", tmp_path / "noisy.png"
    scene = root / "scenes" / "julia_path.toml"
    args = [marcher_bin, "render", scene, "--width", "48", "--height", "36", "--samples", "4", "--quiet"]
    env = dict(os.environ, VIRTUAL_ENV=sys.prefix)
    env.pop("MARCHER_OIDN", None)
    subprocess.run(args + ["-o", plain], check=True, env=env)
    subprocess.run(args + ["-o", out, "--denoise"], check=True, env=env)
    assert out.read_bytes() != plain.read_bytes()
    assert marcher.Scene.load(out).to_dict()["output"]["denoise"] is True
    # Named but absent, the library is not looked for elsewhere: exit 2, before rendering.
    env["MARCHER_OIDN"] = str(tmp_path / "none")
    bad = subprocess.run(args + ["-o", tmp_path / "x.png", "--denoise"], env=env, capture_output=True, text=True)
    assert bad.returncode == 2 and "pip install pyoidn" in bad.stderr, bad.stderr
    assert not (tmp_path / "x.png").exists()


def test_path_tracing_and_the_environment_are_scene_fields(root):
    d = marcher.Scene.load(root / "scenes" / "julia_env_path.toml").to_dict()
    assert d["render"] == {"mode": "path", "samples": 64, "bounces": 5}
    assert d["background"]["environment"].endswith("studio_sky.hdr")
    assert d["material"]["roughness"] == 0.15
    a = marcher.render(marcher.Scene.from_dict(d), width=32, height=24, samples=2)
    b = marcher.render(marcher.Scene.from_dict(d), width=32, height=24, samples=2, threads=1)
    assert np.array_equal(a, b) and np.isfinite(a).all()
    with pytest.raises(marcher.SceneError, match="render.mode"):
        marcher.Scene.from_dict({"render": {"mode": "path"}, "march": {"method": "brute"}})
