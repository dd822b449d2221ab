//! Hostile input and hostile output paths: special files given as scenes, textures and
//! outputs, outputs that are inputs, a failing second output, stale temporary files, a
//! slow image interrupted, and the locations of errors. Every test works in a folder of its
//! own; device nodes are `mknod` copies made there (as root; elsewhere those cases say they
//! are skipped), never the system's own.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const SPHERE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/sphere.toml");
const TINY: [&str; 4] = ["--width", "16", "--height", "12"];

mod common;
use common::{TempDir, assert_code, s};

/// Runs marcher with `args`, killed after `limit` (a hang fails the test, it does not hold
/// the suite). Its output is read as it comes, so a long message cannot block it.
fn run_for(args: &[&str], limit: Duration) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = r.read_to_end(&mut bytes);
            bytes
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let errs = drain(Box::new(child.stderr.take().unwrap()));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            let e = errs.join().unwrap();
            panic!(
                "marcher {args:?} still ran after {limit:?}; stderr starts: {}",
                String::from_utf8_lossy(&e[..e.len().min(500)])
            );
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    Output {
        status,
        stdout: out.join().unwrap(),
        stderr: errs.join().unwrap(),
    }
}

fn run(args: &[&str]) -> Output {
    run_for(args, Duration::from_secs(60))
}

fn err(o: &Output) -> String {
    common::stderr(o)
}

/// Sends `signal` to `child` and waits for it to end, failing with `what` if it still runs
/// 10 s later.
fn signal_and_wait(mut child: std::process::Child, signal: libc::c_int, what: &str) -> Output {
    // SAFETY: sends a signal to the child's process id; no memory is involved.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, signal) }, 0);
    let sent = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if sent.elapsed() > Duration::from_secs(10) {
            let _ = child.kill();
            panic!("{what}");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.wait_with_output().unwrap()
}

fn is_root() -> bool {
    // SAFETY: a plain system call without arguments.
    unsafe { libc::geteuid() == 0 }
}

/// A copy of the character device (`major`, `minor`) at `path` (1,3 null; 1,5 zero; 1,7
/// full), or `None` (and a note) where this process may not make device nodes.
fn device_copy(path: &Path, major: u32, minor: u32) -> Option<PathBuf> {
    if !is_root() {
        eprintln!("skipped: making a device node needs root");
        return None;
    }
    let c = std::ffi::CString::new(s(path)).unwrap();
    // SAFETY: `c` is a valid C string; mknod reads it and touches no memory of ours.
    let r = unsafe {
        libc::mknod(
            c.as_ptr(),
            libc::S_IFCHR | 0o666,
            libc::makedev(major, minor),
        )
    };
    if r != 0 {
        eprintln!("skipped: mknod failed: {}", std::io::Error::last_os_error());
        return None;
    }
    Some(path.to_path_buf())
}

fn fifo(path: &Path) -> PathBuf {
    let c = std::ffi::CString::new(s(path)).unwrap();
    // SAFETY: `c` is a valid C string.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    path.to_path_buf()
}

fn is_char_device(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_char_device())
}

/// Renders the sphere, tiny, to `out`.
fn render_tiny(out: &Path) -> Output {
    let mut args = vec!["render", SPHERE, "-o", s(out), "--quiet"];
    args.extend_from_slice(&TINY);
    run(&args)
}

#[test]
fn special_files_as_scenes_and_textures_are_refused_at_once() {
    let d = TempDir::new("special_inputs");
    let out = d.path("o.png");
    let fifo = fifo(&d.path("scene.fifo"));
    let quick = Duration::from_secs(20);
    for args in [
        vec!["render", s(&fifo), "-o", s(&out)],
        vec!["convert", s(&fifo), "-o", s(&d.path("o.toml"))],
        vec!["render", s(&d.0), "-o", s(&out)],
    ] {
        let o = run_for(&args, quick);
        assert_code(&o, 2);
        assert!(err(&o).contains("not a regular file"), "{}", err(&o));
    }
    // The seed's configuration naming a FIFO as its scene file, and a texture that is one.
    let config = d.write("Configuration.txt", "Scene: scene.fifo\n");
    let o = run_for(&["render", s(&config), "-o", s(&out)], quick);
    assert_code(&o, 2);
    assert!(
        err(&o).contains("Configuration.txt:1:1: Scene:"),
        "{}",
        err(&o)
    );
    let textured = d.write(
        "t.toml",
        "[orbit_trap]\nenabled = true\nmode = \"texture\"\ntexture = \"scene.fifo\"\n",
    );
    let o = run_for(&["render", s(&textured), "-o", s(&out)], quick);
    assert_code(&o, 2);
    assert!(
        err(&o).contains("t.toml:4:1: orbit_trap.texture"),
        "{}",
        err(&o)
    );
    if let Some(zero) = device_copy(&d.path("zero"), 1, 5) {
        for args in [
            vec!["render", s(&zero), "-o", s(&out)],
            vec!["convert", s(&zero), "-o", s(&d.path("o.toml"))],
        ] {
            let o = run_for(&args, quick);
            assert_code(&o, 2);
            assert!(err(&o).contains("is a character device"), "{}", err(&o));
        }
        let config = d.write("C0.txt", "Scene: zero\n");
        let o = run_for(&["render", s(&config), "-o", s(&out)], quick);
        assert_code(&o, 2);
    }
    assert!(!out.exists());
}

#[test]
fn outputs_on_devices_pipes_and_links_are_written_through_not_replaced() {
    let d = TempDir::new("special_outputs");
    // A link is written through: its target gets the PNG, the link stays a link.
    d.write("real.png", b"old");
    std::os::unix::fs::symlink("real.png", d.path("link.png")).unwrap();
    let link = d.path("link.png");
    assert_code(&render_tiny(&link), 0);
    assert!(fs::symlink_metadata(&link).unwrap().is_symlink());
    assert!(
        fs::read(d.path("real.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
    // A pipe (what `-o /dev/stdout` is under a shell's `|`), reached through a link as
    // /dev/stdout is: the PNG streams into it.
    let pipe = fifo(&d.path("pipe"));
    std::os::unix::fs::symlink("pipe", d.path("stdout")).unwrap();
    let reader = std::thread::spawn(move || {
        let mut bytes = Vec::new();
        fs::File::open(&pipe)
            .unwrap()
            .read_to_end(&mut bytes)
            .unwrap();
        bytes
    });
    let stdout_link = d.path("stdout");
    assert_code(&render_tiny(&stdout_link), 0);
    let streamed = reader.join().unwrap();
    assert!(streamed.starts_with(b"\x89PNG"), "the pipe got no PNG");
    assert!(fs::symlink_metadata(d.path("stdout")).unwrap().is_symlink());
    // Standard output by a name of its own (as `/dev/stdout` is, a link to the process's
    // descriptor 1): the PNG alone goes there, the summary to standard error.
    std::os::unix::fs::symlink("/proc/self/fd/1", d.path("fd1")).unwrap();
    let fd1 = d.path("fd1");
    let o = run(&[
        "render",
        SPHERE,
        "-o",
        s(&fd1),
        "--width",
        "16",
        "--height",
        "12",
    ]);
    assert_code(&o, 0);
    assert!(
        o.stdout.starts_with(b"\x89PNG"),
        "no PNG on standard output"
    );
    assert!(
        o.stdout.ends_with(b"IEND\xaeB`\x82"),
        "more than the PNG on standard output"
    );
    assert!(err(&o).contains("16×12"), "no summary: {}", err(&o));
    assert!(fs::symlink_metadata(&fd1).unwrap().is_symlink());
    // Devices: a null device swallows the PNG, a full one fails; both stay devices.
    if let Some(null) = device_copy(&d.path("null"), 1, 3) {
        assert_code(&render_tiny(&null), 0);
        assert!(is_char_device(&null), "the null device was replaced");
    }
    if let Some(full) = device_copy(&d.path("full"), 1, 7) {
        let o = render_tiny(&full);
        assert_code(&o, 1);
        assert!(err(&o).contains("cannot write"), "{}", err(&o));
        assert!(is_char_device(&full), "the full device was replaced");
    }
    // A directory is refused, and nothing is left in or beside it.
    fs::create_dir(d.path("folder")).unwrap();
    let folder = d.path("folder");
    let o = render_tiny(&folder);
    assert_code(&o, 2);
    assert!(err(&o).contains("is a directory"), "{}", err(&o));
    assert!(
        !d.entries().iter().any(|n| n.ends_with(".tmp")),
        "{:?}",
        d.entries()
    );
}

#[test]
fn an_output_that_is_an_input_or_another_output_is_refused() {
    let d = TempDir::new("same_file");
    let scene = d.write("a.toml", fs::read(SPHERE).unwrap());
    let before = fs::read(&scene).unwrap();
    fs::hard_link(&scene, d.path("hard.toml")).unwrap();
    for out in ["a.toml", "hard.toml", "./a.toml"] {
        let out = d.0.join(out);
        let o = run(&["render", s(&scene), "-o", s(&out)]);
        assert_code(&o, 2);
        assert!(err(&o).contains("is the input"), "{}", err(&o));
    }
    assert_eq!(fs::read(&scene).unwrap(), before, "the scene was changed");
    // The seed's configuration and the scene file it names, converted onto themselves.
    let config = d.write(
        "Configuration.txt",
        "Scene: scene.txt\nDistanceEstimator: 3\n",
    );
    let scene_txt = d.write("scene.txt", "LIGHT (3, 3, 3), (1, 1, 1), 0\n");
    for out in [&config, &scene_txt] {
        let o = run(&["convert", s(&config), "-o", s(out)]);
        assert_code(&o, 2);
        assert!(err(&o).contains("is the input"), "{}", err(&o));
    }
    assert_eq!(
        fs::read_to_string(&config).unwrap(),
        "Scene: scene.txt\nDistanceEstimator: 3\n"
    );
    // Two outputs that are one file, existing or not yet.
    let x = d.path("x.png");
    let o = run(&["render", s(&scene), "-o", s(&x), "--aovs", s(&x)]);
    assert_code(&o, 2);
    assert!(err(&o).contains("is also the output"), "{}", err(&o));
    assert!(!x.exists());
}

#[test]
fn a_failing_exr_leaves_the_earlier_png_as_it_was() {
    let d = TempDir::new("exr_fails");
    let png = d.write("old.png", b"the earlier PNG");
    // An EXR that cannot be written: onto a full device (as root), or into a folder that
    // may not be written to (elsewhere).
    let exr = match device_copy(&d.path("full"), 1, 7) {
        Some(full) => full,
        None => {
            fs::create_dir(d.path("locked")).unwrap();
            let status = Command::new("chmod")
                .args(["555"])
                .arg(d.path("locked"))
                .status();
            assert!(status.unwrap().success());
            d.path("locked/out.exr")
        }
    };
    let mut args = vec![
        "render",
        SPHERE,
        "-o",
        s(&png),
        "--aovs",
        s(&exr),
        "--quiet",
    ];
    args.extend_from_slice(&TINY);
    let o = run(&args);
    assert_code(&o, 1);
    assert!(err(&o).contains("cannot write"), "{}", err(&o));
    assert_eq!(
        fs::read(&png).unwrap(),
        b"the earlier PNG",
        "the PNG was replaced"
    );
    assert!(
        !d.entries().iter().any(|n| n.ends_with(".tmp")),
        "{:?}",
        d.entries()
    );
}

#[test]
fn a_stale_temporary_file_of_a_killed_render_is_removed_by_the_next() {
    let d = TempDir::new("stale");
    let mut child = Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let stale = d.write(&format!(".out.png.{dead}.tmp"), b"half a PNG");
    let out = d.path("out.png");
    let mut args = vec!["render", SPHERE, "-o", s(&out), "--quiet"];
    args.extend_from_slice(&TINY);
    assert_code(&run(&args), 0);
    assert!(!stale.exists(), "the stale temporary file is still there");
    assert_eq!(d.entries(), ["out.png"]);
}

#[test]
fn ctrl_c_stops_a_tiny_slow_image_within_a_band() {
    let d = TempDir::new("slow_interrupt");
    // One band of 16×12 pixels, each 32×32 samples of 100,000 iterations: minutes of work.
    let scene = d.write(
        "slow.toml",
        "version = 1\n[image]\nwidth = 16\nheight = 12\nsamples = 32\n\
         [fractal]\ntype = \"mandelbrot2d\"\niterations = 100000\ncenter = [-0.1, 0.0]\nview_width = 0.2\n",
    );
    let out = d.path("o.png");
    let child = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(["render", s(&scene), "-o", s(&out), "--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !d.entries().iter().any(|n| n.ends_with(".tmp")) {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "the render did not start"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(300));
    let o = signal_and_wait(child, libc::SIGINT, "still rendering 10 s after SIGINT");
    assert_code(&o, 130);
    assert!(d.entries() == ["slow.toml"], "{:?}", d.entries());
}

#[test]
fn errors_are_placed_at_the_file_line_and_field_that_caused_them() {
    let d = TempDir::new("locations");
    let out = d.path("o.png");
    let check = |args: &[&str], want: &str| {
        let o = run(args);
        assert_code(&o, 2);
        assert!(err(&o).contains(want), "want {want:?} in: {}", err(&o));
    };
    // 65 LIGHT lines in the seed's scene file: at the 65th, in that file.
    let lights: String = (0..65).map(|_| "LIGHT (3, 3, 3), (1, 1, 1), 0\n").collect();
    d.write("scene.txt", &lights);
    let config = d.write("Configuration.txt", "Scene: scene.txt\n");
    check(
        &["render", s(&config), "-o", s(&out)],
        "scene.txt:65:1: LIGHT:",
    );
    // 65 [[light]] tables: at the 65th table.
    let toml: String = "version = 1\n".to_string()
        + &(0..65)
            .map(|_| "[[light]]\ndirection = [1, 1, 1]\n")
            .collect::<String>();
    let many = d.write("lights.toml", &toml);
    check(
        &["render", s(&many), "-o", s(&out)],
        "lights.toml:130:1: light[64]:",
    );
    // An absurd eye is the eye's fault.
    let eye = d.write(
        "eye.toml",
        "version = 1\n[camera]\neye = [1e308, 1e308, 1e308]\n",
    );
    check(
        &["render", s(&eye), "-o", s(&out)],
        "eye.toml:3:1: camera.eye:",
    );
    // The pixel budget, from a scene, from the seed's WindowSize, from an embedded scene.
    let big = d.write(
        "big.toml",
        "version = 1\n[image]\nwidth = 60000\nheight = 60000\n",
    );
    check(
        &["render", s(&big), "-o", s(&out)],
        "big.toml:3:1: image.width:",
    );
    let window = d.write("C2.txt", "DistanceEstimator: 3\nWindowSize: 60000 60000\n");
    check(
        &["render", s(&window), "-o", s(&out)],
        "C2.txt:2:1: image.width:",
    );
    let png = d.path("small.png");
    let mut args = vec!["render", SPHERE, "-o", s(&png), "--quiet"];
    args.extend_from_slice(&TINY);
    assert_code(&run(&args), 0);
    let bytes = fs::read(&png).unwrap();
    let embedded = with_scene_chunk(&bytes, |toml| {
        toml.replace("width = 16", "width = 60000")
            .replace("height = 12", "height = 60000")
    });
    let huge = d.write("huge.png", embedded);
    check(
        &["render", s(&huge), "-o", s(&out)],
        "huge.png (embedded scene):",
    );
    check(&["render", s(&huge), "-o", s(&out)], "image.width:");
    // A damaged PNG is described in words, not in the decoder's debug text.
    let mut damaged = bytes[..8].to_vec();
    damaged.extend_from_slice(b"\0\0\0\x0d\x1cm\xaf\x87junkjunkjunkjunk");
    let damaged = d.write("damaged.png", damaged);
    for cmd in [
        vec!["render", s(&damaged), "-o", s(&out)],
        vec!["compare", s(&damaged), s(&png)],
    ] {
        let o = run(&cmd);
        assert_code(&o, 2);
        assert!(err(&o).contains("not a valid PNG"), "{}", err(&o));
        assert!(!err(&o).contains("ChunkType {"), "{}", err(&o));
    }
    // A scene chunk that is not UTF-8 text is not "no scene".
    let latin = with_scene_bytes(&bytes, b"version = 1\n# caf\xe9\n");
    let latin = d.write("latin.png", latin);
    check(&["render", s(&latin), "-o", s(&out)], "not UTF-8 text");
    // A megabyte-long texture path is not echoed whole.
    let long = "x".repeat(1 << 20);
    let textured = d.write(
        "t.toml",
        format!("[orbit_trap]\nenabled = true\nmode = \"texture\"\ntexture = \"{long}.png\"\n"),
    );
    let o = run(&["render", s(&textured), "-o", s(&out)]);
    assert_code(&o, 2);
    assert!(
        err(&o).contains("t.toml:4:1: orbit_trap.texture"),
        "{}",
        &err(&o)[..300.min(err(&o).len())]
    );
    assert!(err(&o).len() < 2000, "{} bytes of message", err(&o).len());
    assert!(!out.exists());
}

/// `png` with its `marcher:scene` chunk's text replaced by `edit` of it.
fn with_scene_chunk(png: &[u8], edit: impl Fn(&str) -> String) -> Vec<u8> {
    let (start, end, text) = scene_chunk(png);
    let new = edit(std::str::from_utf8(text).unwrap());
    rebuild(png, start, end, new.as_bytes())
}

/// `png` with its `marcher:scene` chunk's text replaced by `bytes` (UTF-8 or not).
fn with_scene_bytes(png: &[u8], bytes: &[u8]) -> Vec<u8> {
    let (start, end, _) = scene_chunk(png);
    rebuild(png, start, end, bytes)
}

/// The byte range of the `marcher:scene` iTXt chunk, and its (uncompressed) text.
fn scene_chunk(png: &[u8]) -> (usize, usize, &[u8]) {
    let mut at = 8;
    while at + 8 <= png.len() {
        let len = u32::from_be_bytes(png[at..at + 4].try_into().unwrap()) as usize;
        let kind = &png[at + 4..at + 8];
        let data = &png[at + 8..at + 8 + len];
        if kind == b"iTXt" && data.starts_with(b"marcher:scene\0") {
            // keyword\0, compression flag, method, language\0, translated keyword\0, text
            let key = b"marcher:scene\0".len();
            assert_eq!(data[key], 0, "the test expects an uncompressed chunk");
            let mut i = key + 2;
            i += data[i..].iter().position(|&b| b == 0).unwrap() + 1;
            i += data[i..].iter().position(|&b| b == 0).unwrap() + 1;
            return (at, at + 12 + len, &data[i..]);
        }
        at += 12 + len;
    }
    panic!("no marcher:scene chunk");
}

fn rebuild(png: &[u8], start: usize, end: usize, text: &[u8]) -> Vec<u8> {
    let mut data = b"marcher:scene\0\0\0\0\0".to_vec();
    data.extend_from_slice(text);
    let mut chunk = (data.len() as u32).to_be_bytes().to_vec();
    chunk.extend_from_slice(b"iTXt");
    chunk.extend_from_slice(&data);
    let crc = crc32fast::hash(&chunk[4..]);
    chunk.extend_from_slice(&crc.to_be_bytes());
    [&png[..start], &chunk[..], &png[end..]].concat()
}

#[test]
fn a_render_killed_and_resumed_gives_the_bytes_of_one_never_interrupted() {
    let d = TempDir::new("resume");
    let out = d.path("out.png");
    let exr = d.path("out.exr");
    let checkpoint = d.path(".out.png.resume");
    let args = |out: &Path, exr: &Path| {
        let v: Vec<String> = ["render", SPHERE, "-o", s(out), "--aovs", s(exr), "--quiet"]
            .into_iter()
            .chain([
                "--width",
                "320",
                "--height",
                "240",
                "--samples",
                "3",
                "--threads",
                "1",
            ])
            .map(String::from)
            .collect();
        v
    };
    let mut killed = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(args(&out, &exr))
        .arg("--resume")
        .spawn()
        .unwrap();
    // Killed once some bands, but not all, are in the checkpoint.
    let start = Instant::now();
    while fs::metadata(&checkpoint).map_or(0, |m| m.len()) < 100_000 {
        assert!(
            killed.try_wait().unwrap().is_none(),
            "the render ended before it was killed"
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no checkpoint grew"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    killed.kill().unwrap();
    killed.wait().unwrap();
    assert!(
        !out.exists() && !exr.exists(),
        "a killed render wrote its outputs"
    );
    let saved = fs::metadata(&checkpoint).unwrap().len();

    let resumed = run(&args(&out, &exr)
        .iter()
        .map(String::as_str)
        .chain(["--resume"])
        .collect::<Vec<_>>());
    assert_code(&resumed, 0);
    assert!(
        !checkpoint.exists(),
        "the checkpoint is left after the render"
    );
    assert_eq!(
        d.entries(),
        ["out.exr", "out.png"],
        "left behind: {:?}",
        d.entries()
    );

    let (whole, whole_exr) = (d.path("whole.png"), d.path("whole.exr"));
    assert_code(
        &run(&args(&whole, &whole_exr)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>()),
        0,
    );
    assert!(
        fs::read(&out).unwrap() == fs::read(&whole).unwrap(),
        "the PNGs differ"
    );
    assert!(
        fs::read(&exr).unwrap() == fs::read(&whole_exr).unwrap(),
        "the EXRs differ"
    );
    assert!(saved > 100_000);
}

#[test]
fn resume_says_what_it_found_and_starts_over_for_another_scene() {
    let d = TempDir::new("resume_other");
    let out = d.path("o.png");
    d.write(
        ".o.png.resume",
        b"marcher resume 1 of something else entirely",
    );
    let o = run(&[
        "render",
        SPHERE,
        "-o",
        s(&out),
        "--width",
        "16",
        "--height",
        "12",
        "--resume",
    ]);
    assert_code(&o, 0);
    assert!(
        err(&o).contains("checkpoint of another render; starting over"),
        "{}",
        err(&o)
    );
    assert_eq!(d.entries(), ["o.png"]);
    // A device as the output has nowhere to keep one.
    let pipe = fifo(&d.path("pipe"));
    let o = run(&["render", SPHERE, "-o", s(&pipe), "--resume"]);
    assert_code(&o, 2);
    assert!(err(&o).contains("--resume"), "{}", err(&o));
}

#[test]
fn standard_output_by_name_is_written_through_its_descriptor_even_onto_a_file() {
    let d = TempDir::new("stdout_file");
    std::os::unix::fs::symlink("/proc/self/fd/1", d.path("fd1")).unwrap();
    let fd1 = d.path("fd1");
    // Standard output appending to a file that already holds a line (a shell's `>>`):
    // the PNG follows the line, the file is not replaced, the timings go to stderr.
    let log = d.write("log.bin", b"earlier line\n");
    let appending = fs::OpenOptions::new().append(true).open(&log).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(["render", SPHERE, "-o", s(&fd1), "--timings"])
        .args(TINY)
        .stdout(appending)
        .output()
        .unwrap();
    assert_code(&o, 0);
    let bytes = fs::read(&log).unwrap();
    assert!(
        bytes.starts_with(b"earlier line\n\x89PNG"),
        "{:?}",
        &bytes[..20.min(bytes.len())]
    );
    assert!(bytes.ends_with(b"IEND\xaeB`\x82"), "text after the PNG");
    assert!(err(&o).contains("timings (ms)"), "{}", err(&o));
    assert_eq!(d.entries(), ["fd1", "log.bin"]);
}

#[test]
fn a_link_to_the_other_output_is_the_same_output_and_null_takes_both() {
    let d = TempDir::new("link_other");
    std::os::unix::fs::symlink("out.png", d.path("link.exr")).unwrap();
    let (png, exr) = (d.path("out.png"), d.path("link.exr"));
    let o = run(&["render", SPHERE, "-o", s(&png), "--aovs", s(&exr)]);
    assert_code(&o, 2);
    assert!(err(&o).contains("is also the output"), "{}", err(&o));
    assert!(!png.exists());
    if let Some(null) = device_copy(&d.path("null"), 1, 3) {
        let mut args = vec![
            "render",
            SPHERE,
            "-o",
            s(&null),
            "--aovs",
            s(&null),
            "--quiet",
        ];
        args.extend_from_slice(&TINY);
        assert_code(&run(&args), 0);
        assert!(is_char_device(&null));
    }
}

#[test]
fn sigterm_ends_a_wait_for_a_pipes_reader() {
    let d = TempDir::new("fifo_wait");
    let pipe = fifo(&d.path("pipe"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(["render", SPHERE, "-o", s(&pipe), "--quiet"])
        .args(TINY)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "it did not wait for a reader"
    );
    let o = signal_and_wait(
        child,
        libc::SIGTERM,
        "still waiting for a reader 10 s after SIGTERM",
    );
    assert_code(&o, 130);
}

#[test]
fn a_link_at_the_checkpoints_name_is_not_followed() {
    let d = TempDir::new("resume_link");
    let victim = d.write("victim.txt", b"precious");
    std::os::unix::fs::symlink("victim.txt", d.path(".o.png.resume")).unwrap();
    let out = d.path("o.png");
    let mut args = vec!["render", SPHERE, "-o", s(&out), "--resume"];
    args.extend_from_slice(&TINY);
    let o = run(&args);
    assert_code(&o, 1);
    assert!(err(&o).contains("not a regular file"), "{}", err(&o));
    assert_eq!(fs::read(&victim).unwrap(), b"precious");
    assert!(!out.exists());
}
