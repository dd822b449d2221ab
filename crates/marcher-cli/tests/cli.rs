//! End-to-end tests of the `marcher` binary: each runs the real executable in its own
//! temporary folder and checks exit codes, messages and the files written (or not).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const JULIA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/julia.toml");
const JULIA_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/julia_path.toml");

/// Tiny image flags so every render stays fast.
const TINY: [&str; 4] = ["--width", "24", "--height", "18"];

mod common;
use common::{TempDir, assert_code, s, stderr, stdout};

fn marcher(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(args)
        .output()
        .expect("run marcher")
}

/// Renders `scene` to `out` with the tiny size plus `extra` flags; must succeed.
#[track_caller]
fn render_ok(scene: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["render", scene, "-o", s(out)];
    args.extend_from_slice(&TINY);
    args.extend_from_slice(extra);
    let o = marcher(&args);
    assert_code(&o, 0);
    o
}

/// Width and height from a PNG's IHDR chunk (checked to be a PNG first).
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "not a PNG: {:?}",
        &bytes[..bytes.len().min(8)]
    );
    assert_eq!(&bytes[12..16], b"IHDR", "first chunk is IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

/// Writes a scene file and returns its path.
fn scene_file(dir: &TempDir, name: &str, text: &str) -> PathBuf {
    let p = dir.path(name);
    fs::write(&p, text).expect("write scene");
    p
}

#[test]
fn rendering_writes_a_png_of_the_requested_size_and_prints_a_summary() {
    let dir = TempDir::new("summary");
    let out = dir.path("a.png");
    let o = render_ok(JULIA, &out, &[]);
    assert_eq!(png_size(&fs::read(&out).unwrap()), (24, 18));
    let text = stdout(&o);
    assert_eq!(text.lines().count(), 1, "one line: {text:?}");
    assert!(text.contains("24×18"), "names the size: {text:?}");
    assert!(text.contains("rays/s"), "gives rays per second: {text:?}");
    assert!(text.contains("a.png"), "names the output: {text:?}");

    let quiet = dir.path("q.png");
    let o = render_ok(JULIA, &quiet, &["--quiet"]);
    assert!(
        o.stdout.is_empty(),
        "--quiet prints nothing: {:?}",
        stdout(&o)
    );
    assert!(
        o.stderr.is_empty(),
        "--quiet prints nothing: {:?}",
        stderr(&o)
    );
    assert_eq!(png_size(&fs::read(&quiet).unwrap()), (24, 18));
}

#[test]
fn the_png_carries_the_scene_and_rerenders_to_identical_bytes() {
    let dir = TempDir::new("embedded");
    let old = dir.path("old.png");
    render_ok(JULIA, &old, &["--quiet"]);
    let new = dir.path("new.png");
    // No size flags: the overrides were stored in the embedded scene.
    let o = marcher(&["render", s(&old), "-o", s(&new), "--quiet"]);
    assert_code(&o, 0);
    let (a, b) = (fs::read(&old).unwrap(), fs::read(&new).unwrap());
    assert_eq!(png_size(&b), (24, 18));
    assert!(
        a == b,
        "re-rendering the embedded scene gives the same bytes"
    );
}

#[test]
fn a_toml_unknown_key_exits_2_with_file_line_column_and_field() {
    let dir = TempDir::new("unknown_key");
    let scene = scene_file(&dir, "bad.toml", "[image]\nwidht = 3\n");
    let out = dir.path("out.png");
    let o = marcher(&["render", s(&scene), "-o", s(&out)]);
    assert_code(&o, 2);
    let err = stderr(&o);
    assert!(err.contains("bad.toml:2:1:"), "file:line:column: {err}");
    assert!(err.contains("image.widht"), "names the field: {err}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn a_toml_syntax_error_exits_2_with_file_line_column() {
    let dir = TempDir::new("syntax");
    let scene = scene_file(&dir, "bad.toml", "[image]\nwidth = = 3\n");
    let out = dir.path("out.png");
    let o = marcher(&["render", s(&scene), "-o", s(&out)]);
    assert_code(&o, 2);
    let err = stderr(&o);
    assert!(err.contains("bad.toml:2:"), "file:line:column: {err}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn an_out_of_range_value_exits_2_naming_the_field_and_line() {
    let dir = TempDir::new("range");
    let scene = scene_file(&dir, "bad.toml", "[fractal]\niterations = 0\n");
    let out = dir.path("out.png");
    let o = marcher(&["render", s(&scene), "-o", s(&out)]);
    assert_code(&o, 2);
    let err = stderr(&o);
    assert!(err.contains("bad.toml:2:"), "names the line: {err}");
    assert!(err.contains("fractal.iterations"), "names the field: {err}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn a_missing_scene_file_exits_2_and_names_the_path() {
    let dir = TempDir::new("missing_scene");
    let scene = dir.path("no-such-scene.toml");
    let out = dir.path("out.png");
    let o = marcher(&["render", s(&scene), "-o", s(&out)]);
    assert_code(&o, 2);
    let err = stderr(&o);
    assert!(err.contains(s(&scene)), "names the path: {err}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn an_output_in_a_missing_folder_exits_1_and_creates_nothing() {
    let dir = TempDir::new("missing_folder");
    let out = dir.path("no-such-folder").join("out.png");
    let mut args = vec!["render", JULIA, "-o", s(&out)];
    args.extend_from_slice(&TINY);
    let o = marcher(&args);
    assert_code(&o, 1);
    let err = stderr(&o);
    assert!(err.contains("no-such-folder"), "names the folder: {err}");
    assert!(!out.exists(), "no file created");
    assert!(
        dir.entries().is_empty(),
        "nothing created: {:?}",
        dir.entries()
    );
}

#[test]
fn an_output_that_is_a_directory_exits_2_and_leaves_no_temporary_file() {
    let dir = TempDir::new("output_is_dir");
    let out = dir.path("taken");
    fs::create_dir(&out).unwrap();
    let mut args = vec!["render", JULIA, "-o", s(&out)];
    args.extend_from_slice(&TINY);
    let o = marcher(&args);
    assert_code(&o, 2);
    let err = stderr(&o);
    assert!(err.contains("is a directory"), "says why: {err}");
    assert!(out.is_dir(), "the directory is untouched");
    assert_eq!(
        fs::read_dir(&out).unwrap().count(),
        0,
        "nothing written inside the directory"
    );
    let entries = dir.entries();
    assert_eq!(entries, ["taken"], "no temporary file left: {entries:?}");
    assert!(
        !entries.iter().any(|n| n.ends_with(".tmp")),
        "no .NAME.PID.tmp left: {entries:?}"
    );
}

#[test]
fn bad_flag_values_exit_2_and_name_the_flag() {
    let dir = TempDir::new("bad_flags");
    let out = dir.path("out.png");

    let mut args = vec!["render", JULIA, "-o", s(&out), "--samples", "0"];
    args.extend_from_slice(&TINY);
    let o = marcher(&args);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("--samples"), "{}", stderr(&o));

    let mut args = vec!["render", JULIA, "-o", s(&out), "--threads", "0"];
    args.extend_from_slice(&TINY);
    let o = marcher(&args);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("--threads"), "{}", stderr(&o));

    let o = marcher(&["render", JULIA, "-o", s(&out), "--width", "0"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("--width"), "{}", stderr(&o));

    assert!(!out.exists(), "nothing written");
}

#[test]
fn an_image_beyond_the_pixel_budget_exits_2_quickly_and_writes_nothing() {
    let dir = TempDir::new("budget");
    let out = dir.path("huge.png");
    let start = Instant::now();
    let o = marcher(&[
        "render",
        JULIA,
        "-o",
        s(&out),
        "--width",
        "65535",
        "--height",
        "65535",
    ]);
    let took = start.elapsed();
    assert_code(&o, 2);
    let err = stderr(&o);
    assert!(err.contains("GiB"), "mentions memory: {err}");
    assert!(err.contains("65535×65535"), "names the size: {err}");
    assert!(took < Duration::from_secs(10), "refused quickly: {took:?}");
    assert!(!out.exists(), "nothing written");
    assert!(
        dir.entries().is_empty(),
        "nothing written: {:?}",
        dir.entries()
    );
}

#[test]
fn aovs_writes_an_exr() {
    let dir = TempDir::new("aovs");
    let out = dir.path("out.png");
    let exr = dir.path("out.exr");
    render_ok(JULIA, &out, &["--quiet", "--aovs", s(&exr)]);
    let bytes = fs::read(&exr).unwrap();
    assert!(
        bytes.starts_with(&[0x76, 0x2f, 0x31, 0x01]),
        "EXR magic: {:?}",
        &bytes[..bytes.len().min(4)]
    );
    assert_eq!(png_size(&fs::read(&out).unwrap()), (24, 18));
}

/// The parts `--timings` names, in milliseconds, from its line of `out`.
fn timings(out: &str) -> Vec<(String, f64)> {
    let line = out
        .lines()
        .find_map(|l| l.strip_prefix("timings (ms): "))
        .unwrap_or_else(|| panic!("no timings line: {out:?}"));
    line.split(", ")
        .map(|part| {
            let (name, value) = part.rsplit_once(' ').expect("name then value");
            let value = value.parse().unwrap_or_else(|e| panic!("{part:?}: {e}"));
            (name.to_string(), value)
        })
        .collect()
}

#[test]
fn timings_name_every_part_and_add_up_to_at_most_the_total() {
    let dir = TempDir::new("timings");
    let out = dir.path("t.png");
    let o = render_ok(JULIA, &out, &["--quiet", "--timings"]);
    let parts = timings(&stdout(&o));
    let names: Vec<&str> = parts.iter().map(|(n, _)| n.as_str()).collect();
    let want = [
        "thread pool",
        "scene",
        "render",
        "PNG end",
        "fsync",
        "rename",
        "total",
    ];
    assert_eq!(names, want, "{parts:?}");
    let (total, rest) = parts.split_last().unwrap();
    assert!(rest.iter().all(|(_, v)| *v >= 0.0), "{parts:?}");
    let sum: f64 = rest.iter().map(|(_, v)| v).sum();
    assert!(
        sum <= total.1 + 0.05,
        "the parts exceed the total: {parts:?}"
    );
    assert!(parts[2].1 > 0.0, "the render took no time: {parts:?}");
    assert_eq!(png_size(&fs::read(&out).unwrap()), (24, 18));

    // The EXR of the AOVs is a part of its own; without --timings there is no such line.
    let exr = dir.path("t.exr");
    let o = render_ok(JULIA, &out, &["--quiet", "--timings", "--aovs", s(&exr)]);
    let parts = timings(&stdout(&o));
    assert_eq!(parts[6].0, "EXR", "{parts:?}");
    let o = render_ok(JULIA, &out, &[]);
    assert!(!stdout(&o).contains("timings (ms)"), "{:?}", stdout(&o));
}

#[test]
fn one_and_two_threads_give_identical_pngs() {
    let dir = TempDir::new("threads");
    let one = dir.path("one.png");
    let two = dir.path("two.png");
    render_ok(JULIA, &one, &["--quiet", "--threads", "1"]);
    render_ok(JULIA, &two, &["--quiet", "--threads", "2"]);
    assert!(
        fs::read(&one).unwrap() == fs::read(&two).unwrap(),
        "byte-identical across thread counts"
    );
}

#[test]
fn list_prints_a_line_per_formula_then_the_hybrid_steps() {
    let o = marcher(&["list"]);
    assert_code(&o, 0);
    let text = stdout(&o);
    let (formulas, steps) = text.split_once("\n\n").expect("formulas, then the steps");
    let tags: Vec<&str> = formulas
        .lines()
        .map(|l| l.split_whitespace().next().unwrap_or(""))
        .collect();
    assert!(tags.contains(&"quat_julia"), "{text}");
    assert!(tags.contains(&"hybrid"), "{text}");
    let expected: Vec<&str> = marcher_core::FORMULAS.iter().map(|f| f.tag).collect();
    assert_eq!(tags, expected, "one line per formula, in order: {text}");
    let step_tags: Vec<&str> = steps
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().next().unwrap_or(""))
        .collect();
    let library: Vec<&str> = marcher_core::fractal::hybrid::steps::STEPS
        .iter()
        .map(|s| s.tag)
        .collect();
    assert_eq!(step_tags, library, "{text}");
    for line in formulas.lines() {
        assert!(
            line.ends_with("DE)") || line.ends_with("DE lower bound)"),
            "{line}"
        );
    }
}

#[test]
fn a_failed_render_leaves_an_existing_output_unchanged() {
    let dir = TempDir::new("keep_old");
    let out = dir.path("out.png");
    let old = b"an earlier render, to be kept".to_vec();
    fs::write(&out, &old).unwrap();
    let scene = scene_file(&dir, "bad.toml", "[image]\nwidht = 3\n");
    let o = marcher(&["render", s(&scene), "-o", s(&out)]);
    assert_code(&o, 2);
    assert_eq!(fs::read(&out).unwrap(), old, "the old output is unchanged");
    assert_eq!(
        dir.entries(),
        ["bad.toml", "out.png"],
        "nothing else written"
    );
}

#[test]
fn compare_of_an_image_with_itself_reports_full_agreement() {
    let dir = TempDir::new("compare");
    let a = dir.path("a.png");
    render_ok(JULIA, &a, &["--quiet"]);
    let o = marcher(&["compare", s(&a), s(&a)]);
    assert_code(&o, 0);
    let text = stdout(&o);
    assert!(text.contains("100.000 %"), "{text}");
    assert!(text.contains("0.000 levels"), "no grey difference: {text}");
}

#[test]
fn a_missing_texture_exits_2_naming_the_path() {
    let dir = std::env::temp_dir().join(format!(
        "marcher-cli-test-{}-missing-texture",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("t.toml");
    std::fs::write(
        &scene,
        "[orbit_trap]\nenabled = true\nmode = \"texture\"\ntexture = \"nope.png\"\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            dir.join("o.png").to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("t.toml:4:1: orbit_trap.texture") && err.contains("nope.png"),
        "{err}"
    );
    assert!(!dir.join("o.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn converting_a_seed_configuration_then_rendering_gives_the_same_bytes() {
    let dir = std::env::temp_dir().join(format!("marcher-cli-test-{}-convert", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let config = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/legacy/Configuration_ot4.txt"
    );
    let (direct, toml, via) = (
        dir.join("direct.png"),
        dir.join("scene.toml"),
        dir.join("via.png"),
    );
    let small = [
        "--width",
        "32",
        "--height",
        "24",
        "--samples",
        "1",
        "--quiet",
    ];
    let out = marcher(
        &[
            &["render", config, "-o", direct.to_str().unwrap()][..],
            &small,
        ]
        .concat(),
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = marcher(&["convert", config, "-o", toml.to_str().unwrap()]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&toml).unwrap();
    assert!(
        text.starts_with("# Converted by `marcher convert`") && text.contains("# from"),
        "{text}"
    );
    let out = marcher(
        &[
            &[
                "render",
                toml.to_str().unwrap(),
                "-o",
                via.to_str().unwrap(),
            ][..],
            &small,
        ]
        .concat(),
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read(&direct).unwrap(),
        std::fs::read(&via).unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_malformed_seed_configuration_exits_2_with_its_line() {
    let dir = std::env::temp_dir().join(format!(
        "marcher-cli-test-{}-bad-config",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("Configuration.txt");
    std::fs::write(&config, "Window: 0\nDistanceEstimator: 7\n").unwrap();
    let out = marcher(&[
        "render",
        config.to_str().unwrap(),
        "-o",
        dir.join("o.png").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("Configuration.txt:2:1: DistanceEstimator"),
        "{err}"
    );
    assert!(!dir.join("o.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn window_1_renders_to_the_file_and_says_so() {
    let dir = std::env::temp_dir().join(format!("marcher-cli-test-{}-window", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let config = dir.join("Configuration.txt");
    std::fs::write(&config, "Window: 1\nWindowSize: 24 18\nFancy: 2\n").unwrap();
    let png = dir.join("o.png");
    let out = marcher(&[
        "render",
        config.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains("Window: 1")
            && err.contains("`marcher view ")
            && err.contains("Configuration.txt:3: warning: unknown key `Fancy`"),
        "{err}"
    );
    assert!(png.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_textured_render_re_renders_from_its_png_in_another_folder() {
    let dir =
        std::env::temp_dir().join(format!("marcher-cli-test-{}-moved-png", std::process::id()));
    let moved = dir.join("elsewhere");
    std::fs::create_dir_all(&moved).unwrap();
    let scene = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenes/traps/texture.toml"
    );
    let (first, second) = (dir.join("first.png"), moved.join("second.png"));
    let small = [
        "--width",
        "24",
        "--height",
        "18",
        "--samples",
        "1",
        "--quiet",
    ];
    let out = marcher(
        &[
            &["render", scene, "-o", first.to_str().unwrap()][..],
            &small,
        ]
        .concat(),
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let copy = moved.join("first.png");
    std::fs::copy(&first, &copy).unwrap();
    let out = marcher(&[
        "render",
        copy.to_str().unwrap(),
        "-o",
        second.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read(&first).unwrap(),
        std::fs::read(&second).unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Ctrl-C during a render (SIGINT, as a terminal sends it) stops it: exit 130, the earlier
/// file of that name untouched, and no temporary file left (the PNG is written while the
/// image renders, so one exists until then).
#[test]
fn an_interrupted_render_leaves_the_earlier_file_and_no_temporary_one() {
    let dir = TempDir::new("interrupt");
    let out = dir.path("out.png");
    fs::write(&out, b"the earlier result").unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(["render", JULIA, "-o", s(&out), "--quiet"])
        .args(["--width", "6000", "--height", "4000", "--threads", "1"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run marcher");
    // Wait until the render is under way: its temporary file exists.
    let start = Instant::now();
    while dir.entries().len() < 2 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no temporary file appeared"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "marcher ended before the interrupt"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    common::interrupt(child, Duration::from_secs(60));
    assert_eq!(fs::read(&out).unwrap(), b"the earlier result");
    assert_eq!(dir.entries(), vec!["out.png".to_string()]);
}

#[test]
fn a_path_traced_render_counts_paths_and_samples_sets_them() {
    let dir = TempDir::new("path");
    let out = dir.path("p.png");
    let o = render_ok(JULIA_PATH, &out, &["--samples", "3"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("3 paths per pixel"), "{text}");
    let embedded = marcher_scene::load(&out).unwrap();
    assert_eq!(embedded.render.samples, 3);
    // Zero paths is refused, naming the flag.
    let o = marcher(&["render", JULIA_PATH, "-o", s(&out), "--samples", "0"]);
    assert_code(&o, 2);
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("samples"),
        "{o:?}"
    );
}

#[test]
fn denoising_without_the_library_exits_2_before_rendering_and_writes_nothing() {
    let dir = TempDir::new("denoise");
    let out = dir.path("d.png");
    let o = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(["render", JULIA_PATH, "-o", s(&out), "--denoise"])
        .args(TINY)
        .env("MARCHER_OIDN", dir.path("no-such-library"))
        .output()
        .expect("run marcher");
    assert_code(&o, 2);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cannot denoise")
            && err.contains("pip install pyoidn")
            && err.contains("no-such-library"),
        "{err}"
    );
    assert!(!out.exists());
}
