"""Tiles and frames on a Dask cluster: identical to local renders, surviving a killed
worker, resuming an interrupted animation, and the shell commands."""

import math
import os
import signal
import shutil
import subprocess
import sys

import numpy as np
import pytest

import marcher
from marcher import distributed as md

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster, distributed.Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def julia(julia_path):
    return marcher.Scene.load(julia_path)


def bits(a):
    return a.view(np.uint32)


def test_tiles_cover_the_image_once():
    regions = md.tiles(100, 70, 32)
    cover = np.zeros((70, 100), dtype=int)
    for x, y, w, h in regions:
        cover[y : y + h, x : x + w] += 1
    assert (cover == 1).all()
    with pytest.raises(ValueError):
        md.tiles(10, 10, 0)


def test_tiles_on_two_worker_processes_equal_the_local_render(client, julia):
    assert len(client.scheduler_info()["workers"]) == 2
    local = marcher.render(julia, width=200, height=150)
    tiled = md.render_tiles(julia, client, tile=64, width=200, height=150, progress=False)
    assert np.array_equal(bits(tiled), bits(local))


def test_a_worker_killed_mid_run_still_gives_the_complete_identical_image(julia):
    scene = marcher.Scene.from_dict({**julia.to_dict(), "image": {"width": 640, "height": 480, "samples": 2}})
    local = marcher.render(scene)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster, distributed.Client(cluster) as c:
        pids = set(c.run(os.getpid).values())
        assert len(pids) == 2
        victim = min(pids)
        killed = []

        def progress(done, total):
            if not killed:
                assert done < total, "the render finished before a worker could be killed"
                os.kill(victim, signal.SIGKILL)
                killed.append(done)

        tiled = md.render_tiles(scene, c, tile=32, progress=progress)
        assert killed
        # The worker really died: its nanny started a new process.
        assert victim not in set(c.run(os.getpid).values())
    assert np.array_equal(bits(tiled), bits(local))


def test_frames_resume_rendering_only_what_is_missing(client, julia, tmp_path):
    small = marcher.Scene.from_dict({**julia.to_dict(), "image": {"width": 48, "height": 36, "samples": 1}})
    sweep = {"fractal.c[0]": (-0.3, 0.1)}
    first = md.render_frames(small, sweep, 4, tmp_path, client, progress=False)
    assert first.rendered == [0, 1, 2, 3] and first.skipped == []
    before = {p: (p.stat().st_mtime_ns, p.read_bytes()) for p in first.paths}
    # Frames differ: the sweep moves.
    assert len({b for _, b in before.values()}) == 4
    for i in (1, 3):
        first.paths[i].unlink()
    # What a worker killed while writing frame 1 leaves behind.
    stale = tmp_path / ".frame_00001.png.4242.tmp"
    stale.write_bytes(b"half a PNG")
    again = md.render_frames(small, sweep, 4, tmp_path, client, progress=False)
    assert again.rendered == [1, 3] and again.skipped == [0, 2]
    for i, p in enumerate(again.paths):
        if i in (0, 2):
            assert p.stat().st_mtime_ns == before[p][0], "a frame on disk was rendered again"
        assert p.read_bytes() == before[p][1]
    assert not stale.exists()
    assert not [f for f in os.listdir(tmp_path) if not f.startswith("frame_")]
    # Each frame is the scene of its point of the sweep, rendered as `marcher.render` would.
    mid = md.sweep_scene(small, sweep, 1 / 3)
    assert marcher.Scene.load(again.paths[1]) == mid
    assert math.isclose(mid.to_dict()["fractal"]["c"][0], -0.3 + 0.4 / 3, rel_tol=1e-6)


def test_sweeps_interpolate_fields_and_orbit_the_camera(julia):
    d0 = julia.to_dict()
    s = md.sweep_scene(julia, {"camera.fov_y_deg": (30, 50), "camera.orbit": (0, 90)}, 0.5)
    d = s.to_dict()
    assert d["camera"]["fov_y_deg"] == pytest.approx(40)
    eye0, eye, target = (np.array(x) for x in (d0["camera"]["eye"], d["camera"]["eye"], d["camera"]["target"]))
    assert np.linalg.norm(eye - target) == pytest.approx(np.linalg.norm(eye0 - target), rel=1e-6)
    assert not np.allclose(eye, eye0)
    assert md.sweep_scene(julia, {"camera.orbit": (0, 90)}, 0.0) == julia
    with pytest.raises(marcher.SceneError, match="no field 'nonsense'"):
        md.sweep_scene(julia, {"fractal.nonsense": (0, 1)}, 0.5)
    with pytest.raises(marcher.SceneError, match="camera.fov_y_deg"):
        md.sweep_scene(julia, {"camera.fov_y_deg": (30, 500)}, 1.0)
    # The orbit turns the swept eye, whatever the order the sweep names them in.
    a = md.sweep_scene(julia, {"camera.orbit": (0, 90), "camera.eye": ([0, 0, 3], [0, 0, 5])}, 1.0)
    b = md.sweep_scene(julia, {"camera.eye": ([0, 0, 3], [0, 0, 5]), "camera.orbit": (0, 90)}, 1.0)
    assert a == b
    # Whole-number fields round half up.
    assert md.sweep_scene(julia, {"image.width": (100, 101)}, 0.5).width == 101


def test_bad_sweeps_and_patterns_write_nothing(julia, tmp_path):
    with pytest.raises(marcher.SceneError, match="bogus"):
        md.render_frames(julia, {"fractal.bogus": (0, 1)}, 2, tmp_path / "never", progress=False)
    assert not (tmp_path / "never").exists()
    with pytest.raises(ValueError, match="pattern"):
        md.render_frames(julia, {}, 2, tmp_path / "never", pattern="same.png", progress=False)
    assert not (tmp_path / "never").exists()
    with pytest.raises(marcher.SceneError, match="^width: "):
        md.render_tiles(julia, width=0, progress=False)


def run_module(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "marcher.distributed", *map(str, args)],
        capture_output=True, text=True, cwd=cwd, timeout=300,
    )


def test_the_shell_commands_render_tiles_and_frames_on_a_local_cluster(tmp_path, julia_path, marcher_bin):
    r = run_module("tiles", julia_path, "-o", tmp_path / "poster.png", "--width", "96", "--height", "64",
                   "--tile", "32", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    subprocess.run([marcher_bin, "render", julia_path, "--width", "96", "--height", "64",
                    "-o", tmp_path / "cli.png", "--quiet"], check=True)
    assert (tmp_path / "poster.png").read_bytes() == (tmp_path / "cli.png").read_bytes()

    r = run_module("frames", julia_path, "--sweep", "fractal.c[0]=-0.3:0.1", "--orbit", "30",
                   "--frames", "3", "--width", "32", "--height", "24", "-o", tmp_path / "frames", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "frames 3/3" in r.stderr
    assert sorted(os.listdir(tmp_path / "frames")) == [f"frame_{i:05d}.png" for i in range(3)]

    r = run_module("frames", julia_path, "--sweep", "fractal.c[0]", "--frames", "3", "-o", tmp_path / "f2",
                   cwd=tmp_path)
    assert r.returncode == 2 and "FIELD=START:END" in r.stderr
    r = run_module("tiles", tmp_path / "missing.toml", "-o", tmp_path / "x.png", cwd=tmp_path)
    assert r.returncode == 2 and "missing.toml" in r.stderr


def free_port():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_real_scheduler_and_worker_started_from_the_shell(tmp_path, julia_path):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    procs = [subprocess.Popen([*dask, "--host", "127.0.0.1", "--port", str(port), "--dashboard-address", ":0"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    elsewhere = tmp_path / "workers-run-here"
    elsewhere.mkdir()
    try:
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
             "--nworkers", "2", "--dashboard-address", ":0"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=elsewhere))
        with distributed.Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=120)
        r = run_module("tiles", julia_path, "-o", tmp_path / "poster.png", "--width", "120", "--height", "90",
                       "--tile", "40", "--scheduler", address, cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        assert "tiles 9/9" in r.stderr
        d = marcher.Scene.load(julia_path).to_dict()
        d["image"].update(width=120, height=90)
        small = marcher.Scene.from_dict(d)
        marcher.save_png(tmp_path / "local.png", marcher.render(small), small)
        assert (tmp_path / "poster.png").read_bytes() == (tmp_path / "local.png").read_bytes()
        # Frames named relative to this process land here, not where the workers run.
        r = run_module("frames", julia_path, "--frames", "2", "--width", "32", "--height", "24",
                       "--orbit", "10", "-o", "frames", "--scheduler", address, "--quiet", cwd=tmp_path)
        assert r.returncode == 0, r.stderr
        assert sorted(os.listdir(tmp_path / "frames")) == ["frame_00000.png", "frame_00001.png"]
        assert not (elsewhere / "frames").exists()
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


ANIMATED = """version = 1
[image]
width = 40
height = 30
[camera]
eye = [0.0, 0.6, 2.6]
[fractal]
type = "quat_julia"
c = [-0.2, 0.6, 0.2, 0.0]
iterations = 8
[[light]]
direction = [1.0, 1.0, 1.0]
[animation]
fps = 10
frames = 5
shutter = 0.5
shutter_samples = 2
[[animation.track]]
field = "fractal.c"
keys = [{ frame = 0, value = [-0.2, 0.6, 0.2, 0.0] }, { frame = 4, value = [-0.3, 0.4, 0.3, 0.2] }]
[animation.orbit]
degrees = 60
"""


def test_the_animation_on_dask_has_the_bytes_of_marcher_animate(client, tmp_path, marcher_bin):
    path = tmp_path / "anim.toml"
    path.write_text(ANIMATED)
    scene = marcher.Scene.load(path)
    assert scene.animated and scene.frames == 5 and scene.fps == 10
    # The Scene round-trips its animation through TOML, dicts and pickling.
    assert marcher.Scene.from_toml(scene.to_toml()) == scene
    assert marcher.Scene.from_dict(scene.to_dict()) == scene
    assert scene.to_dict()["animation"]["shutter_samples"] == 2
    subprocess.run([marcher_bin, "animate", path, "-o", tmp_path / "cli", "--quiet"], check=True)
    r = md.render_animation(scene, tmp_path / "dask", client, progress=False)
    assert r.rendered == [0, 1, 2, 3, 4] and r.skipped == []
    for n, p in enumerate(r.paths):
        assert p.read_bytes() == (tmp_path / "cli" / p.name).read_bytes(), f"frame {n}"
    assert len({p.read_bytes() for p in r.paths}) == 5, "the frames move"
    # A frame's still scene is an ordinary scene; one removed frame is all a rerun renders.
    assert not scene.frame(2).animated
    before = r.paths[0].stat().st_mtime_ns
    r.paths[3].unlink()
    again = md.render_animation(scene, tmp_path / "dask", client, progress=False, frames=(0, 4))
    assert again.rendered == [3] and again.skipped == [0, 1, 2, 4]
    assert r.paths[0].stat().st_mtime_ns == before
    assert r.paths[3].read_bytes() == (tmp_path / "cli" / r.paths[3].name).read_bytes()
    with pytest.raises(ValueError, match="no frame 5"):
        scene.frame(5)
    with pytest.raises(marcher.SceneError, match="no \\[animation\\]"):
        md.render_animation(marcher.Scene.from_toml("version = 1\n"), tmp_path / "x", client)


def test_the_animate_command_on_a_local_cluster_encodes_the_video(tmp_path, marcher_bin):
    if shutil.which("ffprobe") is None:
        pytest.skip("ffmpeg is not installed here (scripts/test installs it as root)")
    path = tmp_path / "anim.toml"
    path.write_text(ANIMATED.replace("frames = 5", "frames = 3"))
    r = run_module("animate", path, "-o", tmp_path / "frames", "--video", tmp_path / "a.mp4", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "3 rendered, 0 already there" in r.stderr
    probe = subprocess.run(
        ["ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames", "-show_entries",
         "stream=nb_read_frames,width,height,r_frame_rate", "-of", "csv=p=0", tmp_path / "a.mp4"],
        capture_output=True, text=True, check=True,
    )
    assert probe.stdout.strip() == "40,30,10/1,3"
    bad = tmp_path / "bad.toml"
    bad.write_text(ANIMATED.replace('field = "fractal.c"', 'field = "fractal.cc"'))
    r = run_module("animate", bad, "-o", tmp_path / "bad", cwd=tmp_path)
    assert r.returncode == 2 and "bad.toml:" in r.stderr and "animation.track[0].field" in r.stderr
    assert not (tmp_path / "bad").exists()


def test_a_mesh_in_slabs_on_dask_is_the_local_mesh(client, julia, tmp_path):
    local = marcher.mesh(julia, 48)
    out = tmp_path / "d.ply"
    stitched = md.mesh(julia, 48, client, slabs=5, path=out, progress=False)
    for a, b in zip(local, stitched):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    import trimesh

    back = trimesh.load(out, process=False)
    assert back.is_watertight and back.is_winding_consistent
    assert len(back.faces) == len(local[1])


def test_the_mesh_command_on_a_local_cluster(tmp_path, root):
    out = tmp_path / "m.stl"
    r = subprocess.run(
        [sys.executable, "-m", "marcher.distributed", "mesh", root / "scenes" / "sphere.toml",
         "-o", out, "-r", "24", "--slabs", "3"],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert "triangles" in r.stderr
    local = marcher.mesh(marcher.Scene.load(root / "scenes" / "sphere.toml"), 24)
    assert int.from_bytes(out.read_bytes()[80:84], "little") == len(local[1])
    bad = subprocess.run(
        [sys.executable, "-m", "marcher.distributed", "mesh", root / "scenes" / "sphere.toml",
         "-o", tmp_path / "x.ply", "--bounds", "1,2"],
        capture_output=True, text=True, timeout=300,
    )
    assert bad.returncode == 2 and "six numbers" in bad.stderr
    assert not (tmp_path / "x.ply").exists()
