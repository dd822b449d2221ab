"""Rendering on a Dask cluster: large images as tiles, animations as one task per frame.

``render_animation`` renders an animated scene's frames (its ``[animation]`` keyframes)
exactly as ``marcher animate`` does, byte for byte, then encodes the video with ffmpeg as
``marcher animate --video`` does; ``render_frames`` sweeps fields of a still scene.

Both functions take ``client=None`` to start a ``LocalCluster`` on this machine (one
single-threaded worker process per core) and close it afterwards; pass a
``distributed.Client``, or a scheduler address such as ``"tcp://host:8786"``, to run on a
real cluster. Workers need the ``marcher`` package installed, and for ``render_frames``
the output folder must be one they all see (a shared file system).

From the shell::

    python -m marcher.distributed tiles SCENE -o poster.png --scheduler tcp://HOST:8786
    python -m marcher.distributed frames SCENE --sweep fractal.c[0]=-0.3:0.1 --frames 120 -o frames/
    python -m marcher.distributed animate SCENE -o frames/ --video flight.mp4
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Union

import numpy as np

from . import Scene, SceneError, _marcher, render, render_frame, save_mesh, save_png

__all__ = ["FramesResult", "mesh", "render_animation", "render_frames", "render_tiles", "sweep_scene", "tiles"]

#: A progress report: ``True`` prints a line on stderr, ``False`` stays quiet, a callable
#: is called as ``progress(done, total)`` each time a task finishes.
Progress = Union[bool, Callable[[int, int], None]]

#: A sweep value: the start and end of a number, or of a list of numbers element by element.
SweepRange = tuple[Any, Any]

#: Retries of a task that raised; tasks lost with a worker are rerun by the scheduler.
TASK_RETRIES = 2


def tiles(width: int, height: int, tile: int) -> list[tuple[int, int, int, int]]:
    """The ``(x, y, w, h)`` tiles covering a ``width`` × ``height`` image, row by row."""
    if tile < 1:
        raise ValueError(f"tile: must be at least 1 pixel, got {tile}")
    return [
        (x, y, min(tile, width - x), min(tile, height - y))
        for y in range(0, height, tile)
        for x in range(0, width, tile)
    ]


def _render_tile(scene: Scene, region: tuple[int, int, int, int], threads: int | None) -> np.ndarray:
    return render(scene, threads=threads, region=region)


def render_tiles(
    scene: Scene,
    client: Any = None,
    tile: int = 256,
    *,
    width: int | None = None,
    height: int | None = None,
    samples: int | None = None,
    threads: int | None = 1,
    progress: Progress = True,
) -> np.ndarray:
    """Renders ``scene`` as ``tile`` × ``tile`` tiles on Dask workers and returns the
    assembled float32 (H, W, 3) image, bitwise equal to ``marcher.render`` of the same
    scene. ``width``, ``height`` and ``samples`` override the scene's; ``threads`` is the
    render threads per task (1: the cluster's workers are the parallelism)."""
    scene = _with_image(scene, width, height, samples)
    regions = tiles(scene.width, scene.height, tile)
    out = np.empty((scene.height, scene.width, 3), dtype=np.float32)
    with _client(client) as c:
        from distributed import as_completed

        futures = {
            c.submit(_render_tile, scene, r, threads, pure=False, retries=TASK_RETRIES): r
            for r in regions
        }
        report = _reporter(progress, "tiles", len(regions))
        for done, (fut, part) in enumerate(as_completed(futures, with_results=True), 1):
            x, y, w, h = futures.pop(fut)
            out[y : y + h, x : x + w] = part
            fut.release()  # the workers need not keep a tile already copied
            report(done)
    return out


MeshArrays = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def _mesh_slab(
    scene: Scene,
    resolution: int,
    start: int,
    end: int,
    bounds: tuple[float, ...] | None,
    level: float | None,
    threads: int | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int, int]:
    return _marcher._mesh_part(scene, resolution, start, end, bounds, level, threads)


def stitch(parts: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int, int]]) -> MeshArrays:
    """Joins the meshes of consecutive ranges of layers (``_marcher._mesh_part``'s results,
    in order) into one: each part's first ``prefix`` vertices are the part before's from its
    ``tail`` on, so they are dropped and their numbers pointed there. The result is the
    mesh ``marcher.mesh`` makes of the whole, array for array."""
    verts, faces, normals, colours = [], [], [], []
    count = 0
    tail = 0
    for n, (v, f, nv, c, prefix, part_tail) in enumerate(parts):
        skip = 0 if n == 0 else prefix
        base = count - skip
        f = f.astype(np.int64)
        f = np.where(f < skip, tail + f, base + f)
        verts.append(v[skip:])
        normals.append(nv[skip:])
        colours.append(c[skip:])
        faces.append(f.astype(np.uint32))
        count += len(v) - skip
        tail = base + part_tail
    return (
        np.concatenate(verts),
        np.concatenate(faces),
        np.concatenate(normals),
        np.concatenate(colours),
    )


def mesh(
    scene: Scene,
    resolution: int = 256,
    client: Any = None,
    *,
    slabs: int | None = None,
    bounds: tuple[float, float, float, float, float, float] | None = None,
    level: float | None = None,
    path: str | os.PathLike[str] | None = None,
    threads: int | None = 1,
    progress: Progress = True,
) -> MeshArrays:
    """Meshes ``scene`` as ``slabs`` ranges of layers on Dask workers (default: four per
    worker) and stitches them: the same arrays as ``marcher.mesh(scene, resolution)``.
    With ``path``, also writes the mesh there (.ply, .obj, .stl or .glb) as
    ``marcher mesh`` does. Each slab needs memory for one plane of the grid; the
    stitched mesh is held here."""
    layers, level_used = _marcher.mesh_layers(scene, resolution, bounds, level)
    with _client(client) as c:
        from distributed import as_completed

        if slabs is None:
            slabs = 4 * max(1, len(c.scheduler_info().get("workers", {})))
        slabs = max(1, min(int(slabs), layers))
        cuts = [round(layers * i / slabs) for i in range(slabs + 1)]
        futures = {
            c.submit(
                _mesh_slab, scene, resolution, a, b, bounds, level, threads, pure=False, retries=TASK_RETRIES
            ): i
            for i, (a, b) in enumerate(zip(cuts, cuts[1:]))
        }
        results: list[Any] = [None] * slabs
        report = _reporter(progress, "slabs", slabs)
        for done, (fut, part) in enumerate(as_completed(futures, with_results=True), 1):
            results[futures.pop(fut)] = part
            fut.release()
            report(done)
    arrays = stitch(results)
    if path is not None:
        save_mesh(path, *arrays)
    return arrays


@dataclass
class FramesResult:
    """What ``render_frames`` did."""

    #: Every frame's file, in frame order.
    paths: list[Path]
    #: Frames rendered by this call.
    rendered: list[int] = field(default_factory=list)
    #: Frames already on disk, left as they were.
    skipped: list[int] = field(default_factory=list)


def _render_frame(scene: Scene, path: str, threads: int | None) -> str:
    image = render(scene, threads=threads)
    save_png(path, image, scene)  # written under a temporary name, then renamed
    return path


def render_frames(
    scene: Scene,
    sweep: Mapping[str, SweepRange],
    frames: int,
    out_dir: str | os.PathLike[str],
    client: Any = None,
    *,
    pattern: str = "frame_{:05d}.png",
    threads: int | None = 1,
    progress: Progress = True,
) -> FramesResult:
    """Renders an animation of ``frames`` frames, one Dask task per frame, into
    ``out_dir`` (created if missing). ``sweep`` maps scene fields to ``(start, end)``;
    each moves linearly from start (first frame) to end (last frame, so a full turn of
    ``camera.orbit`` (0, 360) shows its first view twice: use 360·(frames−1)/frames for a
    seamless loop); whole-number fields round half up. Fields are dotted
    paths of the TOML schema with list indices (``fractal.c[0]``, ``camera.fov_y_deg``,
    ``light[0].position``); ``camera.orbit`` turns the eye about the target around the
    up axis by that many degrees. Each frame is written atomically with its scene
    embedded; frames already on disk are skipped, so a crashed run resumes where it
    stopped. Tasks lost with a worker are rerun by Dask."""
    if frames < 1:
        raise ValueError(f"frames: must be at least 1, got {frames}")
    # Absolute, so workers started in other folders write where this process looks.
    out = Path(out_dir).resolve()
    paths = [out / pattern.format(i) for i in range(frames)]
    if len(set(paths)) != frames:
        raise ValueError(f"pattern: {pattern!r} gives several frames one file name; use {{}} for the number")
    # Every frame's scene is built (and checked) before anything is written or sent out.
    scenes = {i: sweep_scene(scene, sweep, _t(i, frames)) for i in range(frames)}
    out.mkdir(parents=True, exist_ok=True)
    # A worker killed while writing leaves only its temporary sibling `.NAME.PID.tmp`.
    names = {p.name for p in paths}
    for entry in out.iterdir():
        n = entry.name
        if n.startswith(".") and n.endswith(".tmp") and n[1:].rsplit(".", 2)[0] in names:
            entry.unlink(missing_ok=True)
    result = FramesResult(paths=paths)
    todo = []
    for i, p in enumerate(paths):
        if p.exists():
            result.skipped.append(i)
        else:
            todo.append(i)
    tasks = {i: (_render_frame, scenes[i], str(paths[i]), threads) for i in todo}
    result.rendered = _run_frames(client, tasks, progress)
    return result


def _run_frames(client: Any, tasks: dict[int, tuple[Any, ...]], progress: Progress) -> list[int]:
    """Runs one Dask task per frame (``frame: (function, *arguments)``), retried where it
    raised, and returns the frames done, in order."""
    if not tasks:
        return []
    done_frames = []
    with _client(client) as c:
        from distributed import as_completed

        futures = {
            c.submit(fn, *args, pure=False, retries=TASK_RETRIES): frame
            for frame, (fn, *args) in tasks.items()
        }
        report = _reporter(progress, "frames", len(tasks))
        for done, fut in enumerate(as_completed(futures), 1):
            fut.result()
            done_frames.append(futures[fut])
            report(done)
    return sorted(done_frames)


def _render_animation_frame(scene: Scene, frame: int, path: str, threads: int | None) -> str:
    render_frame(scene, frame, path, threads)
    return path


def _frame_digits(frames: int) -> int:
    """Digits of the frame numbers in file names, as ``marcher animate`` writes them."""
    return max(5, len(str(frames - 1)))


def render_animation(
    scene: Union[Scene, str, "os.PathLike[str]"],
    out_dir: str | os.PathLike[str],
    client: Any = None,
    *,
    frames: tuple[int, int] | None = None,
    threads: int | None = 1,
    progress: Progress = True,
    video: str | os.PathLike[str] | None = None,
) -> FramesResult:
    """Renders the frames of an animated scene (a ``Scene`` or its file), one Dask task
    per frame, into ``out_dir`` (created if missing) as ``frame_NNNNN.png``: each frame
    has the bytes ``marcher animate`` gives it, written atomically with its scene
    embedded. ``frames = (first, last)`` renders that range (both included). Every
    frame's scene is checked before anything is sent out. A frame already on disk with
    this very frame's scene embedded is kept, so a stopped run resumes; tasks lost with a
    worker are rerun by Dask. ``video`` then encodes the frames with ffmpeg (H.264), as
    ``marcher animate --video`` does."""
    if not isinstance(scene, Scene):
        scene = Scene.load(scene)
    if not scene.animated:
        raise SceneError("the scene has no [animation], so it has no frames; render_frames sweeps a still scene")
    count = scene.frames
    first, last = frames if frames is not None else (0, count - 1)
    if not 0 <= first <= last < count:
        raise ValueError(f"frames: {first}:{last} is not a range of the animation's {count} frames (0 to {count - 1})")
    ffmpeg = shutil.which("ffmpeg") if video is not None else None
    if video is not None and ffmpeg is None:
        raise SceneError("video: the `ffmpeg` program is not on PATH; install it (Debian: apt-get install ffmpeg)")
    out = Path(out_dir).resolve()
    digits = _frame_digits(count)
    numbers = list(range(first, last + 1))
    paths = [out / f"frame_{n:0{digits}d}.png" for n in numbers]
    # Every frame's scene, and the text its PNG carries, before anything is written.
    texts = {n: scene._frame_toml(n) for n in numbers}
    out.mkdir(parents=True, exist_ok=True)
    # (A temporary file a killed worker left is removed when its frame is written again.)
    result = FramesResult(paths=paths)
    todo = []
    for n, p in zip(numbers, paths):
        try:
            kept = p.is_file() and _marcher.embedded_scene(p) == texts[n]
        except SceneError:
            kept = False
        (result.skipped if kept else todo).append(n)
    tasks = {n: (_render_animation_frame, scene, n, str(paths[n - first]), threads) for n in todo}
    result.rendered = _run_frames(client, tasks, progress)
    if video is not None:
        assert ffmpeg is not None
        _encode_video(ffmpeg, out, first, len(numbers), scene.fps or 30.0, digits, Path(video))
    return result


def _encode_video(ffmpeg: str, folder: Path, first: int, count: int, fps: float, digits: int, video: Path) -> None:
    """The frames as H.264 video through ffmpeg, into a temporary sibling renamed into
    place: the arguments ``marcher animate --video`` passes."""
    temp = video.with_name(f".{video.name}.{os.getpid()}.tmp{video.suffix}")
    command = [
        ffmpeg, "-nostdin", "-y", "-loglevel", "error", "-framerate", f"{fps:g}",
        "-start_number", str(first), "-i", str(folder / f"frame_%0{digits}d.png"),
        "-frames:v", str(count), "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
        "-c:v", "libx264", "-pix_fmt", "yuv420p", "-movflags", "+faststart", str(temp),
    ]
    done = subprocess.run(command, stdin=subprocess.DEVNULL, capture_output=True, text=True)
    if done.returncode != 0:
        temp.unlink(missing_ok=True)
        raise OSError(f"{video}: ffmpeg failed ({done.returncode}): {done.stderr.strip()}")
    os.replace(temp, video)


def _t(i: int, frames: int) -> float:
    return i / (frames - 1) if frames > 1 else 0.0


_STEP = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")


def _parse_path(path: str) -> list[str | int]:
    keys: list[str | int] = []
    for part in path.split("."):
        m = _STEP.fullmatch(part)
        if not m:
            raise SceneError(f"sweep: {path}: not a field path like fractal.c[0]")
        keys.append(m.group(1))
        keys.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    return keys


def _lerp(a: Any, b: Any, t: float, path: str) -> Any:
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        if not (isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)) and len(a) == len(b)):
            raise SceneError(f"sweep: {path}: start and end must be numbers or lists of one length")
        return [_lerp(x, y, t, path) for x, y in zip(a, b)]
    try:
        return float(a) + (float(b) - float(a)) * t
    except (TypeError, ValueError):
        raise SceneError(f"sweep: {path}: start and end must be numbers, got {a!r} and {b!r}") from None


def _orbit(d: dict[str, Any], degrees: float) -> None:
    cam = d["camera"]
    eye, target, up = (np.asarray(cam[k], dtype=np.float64) for k in ("eye", "target", "up"))
    k = up / np.linalg.norm(up)
    v = eye - target
    a = math.radians(degrees)
    # Rodrigues' rotation of the eye's offset about the up axis.
    v = v * math.cos(a) + np.cross(k, v) * math.sin(a) + k * np.dot(k, v) * (1 - math.cos(a))
    cam["eye"] = [float(x) for x in target + v]


def sweep_scene(scene: Scene, sweep: Mapping[str, SweepRange], t: float) -> Scene:
    """The scene at ``t`` (0 at the sweep's start, 1 at its end)."""
    d = scene.to_dict()
    orbit = None
    for path, rng in sweep.items():
        try:
            start, end = rng
        except (TypeError, ValueError):
            raise SceneError(f"sweep: {path}: expected (start, end), got {rng!r}") from None
        value = _lerp(start, end, t, path)
        if path == "camera.orbit":
            orbit = float(value)  # turned last, from the swept eye and target
            continue
        keys = _parse_path(path)
        node: Any = d
        for k in keys[:-1]:
            try:
                node = node[k]
            except (KeyError, IndexError, TypeError):
                raise SceneError(f"sweep: {path}: the scene has no field {k!r} there") from None
        last = keys[-1]
        try:
            old = node[last]
        except (KeyError, IndexError, TypeError):
            raise SceneError(f"sweep: {path}: the scene has no field {last!r} there") from None
        if isinstance(old, int) and not isinstance(old, bool) and not isinstance(value, list):
            value = math.floor(value + 0.5)
        node[last] = value
    if orbit is not None:
        _orbit(d, orbit)
    return Scene.from_dict(d)


def _with_image(scene: Scene, width: int | None, height: int | None, samples: int | None) -> Scene:
    if width is None and height is None and samples is None:
        return scene
    d = scene.to_dict()
    for key, value in (("width", width), ("height", height), ("samples", samples)):
        if value is not None:
            d["image"][key] = value
    try:
        return Scene.from_dict(d)
    except SceneError as e:
        # Name the argument, as `marcher.render` does, not the dict it went through.
        raise SceneError(str(e).replace("scene dict: image.", "", 1)) from None


@contextlib.contextmanager
def _client(client: Any) -> Iterator[Any]:
    """Yields a Dask client: the one given, one connected to a scheduler address, or one
    of a LocalCluster started here (and closed on the way out)."""
    from distributed import Client, LocalCluster

    if client is None:
        # The cores this process may use (affinity, not the host's count).
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
        with LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster, Client(cluster) as c:
            yield c
    elif isinstance(client, str):
        with Client(client) as c:
            yield c
    elif not hasattr(client, "submit") and hasattr(client, "scheduler_address"):
        with Client(client) as c:  # a cluster object, such as a LocalCluster
            yield c
    else:
        yield client


def _reporter(progress: Progress, what: str, total: int) -> Callable[[int], None]:
    if callable(progress):
        return lambda done: progress(done, total)
    if not progress:
        return lambda done: None
    start = time.monotonic()
    tty = sys.stderr.isatty()
    step = max(1, total // 10)

    def report(done: int) -> None:
        if tty or done == total or done % step == 0:
            secs = time.monotonic() - start
            end = "\n" if done == total or not tty else ""
            print(f"\r{what} {done}/{total}  {secs:.1f} s", end=end, file=sys.stderr, flush=True)

    return report


def _parse_sweep(spec: str) -> tuple[str, SweepRange]:
    path, eq, rng = spec.partition("=")
    start, colon, end = rng.partition(":")
    if not (eq and colon and path):
        raise SceneError(f"--sweep {spec}: expected FIELD=START:END, e.g. fractal.c[0]=-0.3:0.1")
    try:
        return path, (float(start), float(end))
    except ValueError:
        raise SceneError(f"--sweep {spec}: START and END must be numbers") from None


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m marcher.distributed``: tiles of one image, frames of a sweep or of an
    animation, or a mesh in slabs."""
    ap = argparse.ArgumentParser(
        prog="python -m marcher.distributed",
        description="Render Marcher scenes on a Dask cluster (a local one by default).",
    )
    sub = ap.add_subparsers(dest="command", required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("scene", help="scene file: TOML, a Marcher PNG, or the seed's files")
    common.add_argument("--scheduler", help="address of a Dask scheduler (default: a local cluster)")
    common.add_argument("--samples", type=int, help="samples per pixel side")
    common.add_argument("--width", type=int, help="image width in pixels")
    common.add_argument("--height", type=int, help="image height in pixels")
    common.add_argument("--quiet", action="store_true", help="no progress")
    t = sub.add_parser("tiles", parents=[common], help="one image, rendered as tiles")
    t.add_argument("-o", "--output", required=True, help="PNG to write")
    t.add_argument("--tile", type=int, default=256, help="tile side in pixels (default 256)")
    f = sub.add_parser("frames", parents=[common], help="an animation, one task per frame")
    f.add_argument("-o", "--output", required=True, help="folder for frame_NNNNN.png")
    f.add_argument("--frames", type=int, required=True, help="number of frames")
    f.add_argument(
        "--sweep", action="append", default=[], metavar="FIELD=START:END",
        help="a field moving from START to END, e.g. fractal.c[0]=-0.3:0.1 (repeatable)",
    )
    f.add_argument("--orbit", type=float, help="turn the camera this many degrees about the target")
    a = sub.add_parser("animate", help="an animated scene's frames, one task per frame")
    a.add_argument("scene", help="the animated scene: TOML with an [animation] table")
    a.add_argument("--scheduler", help="address of a Dask scheduler (default: a local cluster)")
    a.add_argument("-o", "--output", required=True, help="folder for frame_NNNNN.png")
    a.add_argument("--frames", help="A:B renders frames A to B (both included)")
    a.add_argument("--video", help="then encode the frames as H.264 video with ffmpeg")
    a.add_argument("--quiet", action="store_true", help="no progress")
    m = sub.add_parser("mesh", help="a mesh of the scene, slabs of layers one task each")
    m.add_argument("scene", help="scene file: TOML, a Marcher PNG, or the seed's files")
    m.add_argument("--scheduler", help="address of a Dask scheduler (default: a local cluster)")
    m.add_argument("-o", "--output", required=True, help="mesh to write: .ply, .obj, .stl or .glb")
    m.add_argument("-r", "--resolution", type=int, default=256, help="cells along the longest side (default 256)")
    m.add_argument("--slabs", type=int, help="ranges of layers to send out (default: four per worker)")
    m.add_argument("--bounds", help="the box X0,Y0,Z0,X1,Y1,Z1 (default: the fractal's bounding cube)")
    m.add_argument("--level", type=float, help="the iso level in scene units")
    m.add_argument("--quiet", action="store_true", help="no progress")
    args = ap.parse_args(argv)
    if args.command == "animate":
        return _animate(args)
    if args.command == "mesh":
        return _mesh(args)
    try:
        scene = _with_image(Scene.load(args.scene), args.width, args.height, args.samples)
        progress = not args.quiet
        if args.command == "tiles":
            out = Path(args.output)
            if not out.parent.resolve().is_dir():
                print(f"marcher: {out}: cannot write: folder {out.parent} does not exist", file=sys.stderr)
                return 1
            image = render_tiles(scene, args.scheduler, args.tile, progress=progress)
            save_png(out, image, scene)
            if progress:
                print(f"{out}: {scene.width}×{scene.height}", file=sys.stderr)
        else:
            sweep = dict(_parse_sweep(s) for s in args.sweep)
            if args.orbit is not None:
                if "camera.orbit" in sweep:
                    raise SceneError("--orbit and --sweep camera.orbit=…: give the turn once")
                sweep["camera.orbit"] = (0.0, args.orbit)
            r = render_frames(scene, sweep, args.frames, args.output, args.scheduler, progress=progress)
            if progress:
                print(
                    f"{args.output}: {len(r.rendered)} frames rendered, {len(r.skipped)} already there",
                    file=sys.stderr,
                )
    except (SceneError, ValueError) as e:
        print(f"marcher: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"marcher: {e}", file=sys.stderr)
        return 1
    return 0


def _mesh(args: argparse.Namespace) -> int:
    """``python -m marcher.distributed mesh``."""
    try:
        bounds = None
        if args.bounds:
            try:
                bounds = tuple(float(x) for x in args.bounds.split(","))
            except ValueError:
                raise ValueError(f"--bounds {args.bounds}: expected six numbers X0,Y0,Z0,X1,Y1,Z1") from None
            if len(bounds) != 6:
                raise ValueError(f"--bounds {args.bounds}: expected six numbers X0,Y0,Z0,X1,Y1,Z1")
        out = Path(args.output)
        if not out.parent.resolve().is_dir():
            print(f"marcher: {out}: cannot write: folder {out.parent} does not exist", file=sys.stderr)
            return 1
        v, f, _, _ = mesh(
            Scene.load(args.scene), args.resolution, args.scheduler, slabs=args.slabs, bounds=bounds,
            level=args.level, path=out, progress=not args.quiet,
        )
        if not args.quiet:
            print(f"{out}: {len(v)} vertices, {len(f)} triangles", file=sys.stderr)
    except (SceneError, ValueError) as e:
        print(f"marcher: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"marcher: {e}", file=sys.stderr)
        return 1
    return 0


def _animate(args: argparse.Namespace) -> int:
    """``python -m marcher.distributed animate``."""
    try:
        scene = Scene.load(args.scene)
        frames = None
        if args.frames:
            a, colon, b = args.frames.partition(":")
            try:
                frames = (int(a) if a else 0, int(b) if colon and b else (scene.frames - 1 if colon else int(a)))
            except ValueError:
                raise SceneError(f"--frames {args.frames}: expected A:B, A:, :B or N") from None
        r = render_animation(scene, args.output, args.scheduler, frames=frames,
                             progress=not args.quiet, video=args.video)
        if not args.quiet:
            print(f"{args.output}: {len(r.rendered)} rendered, {len(r.skipped)} already there", file=sys.stderr)
    except (SceneError, ValueError) as e:
        print(f"marcher: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"marcher: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
