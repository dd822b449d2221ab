//! End-to-end tests of `marcher animate` and of `--frame`: frames as `render --frame`
//! writes them, resume after SIGKILL, ranges, refusals before any frame, GIF and video.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant, SystemTime};

mod common;
use common::{TempDir, assert_code, s, stderr, stdout};

fn marcher(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args(args)
        .output()
        .expect("run marcher")
}

/// A small animated Julia set: c moves on a spline, the camera orbits a quarter turn.
fn animated(frames: u32, size: (u32, u32)) -> String {
    format!(
        "version = 1\n\
         [image]\nwidth = {}\nheight = {}\n\
         [camera]\neye = [0.0, 0.6, 2.6]\nfov_y_deg = 45.0\n\
         [fractal]\ntype = \"quat_julia\"\nc = [-0.2, 0.6, 0.2, 0.0]\niterations = 8\n\
         [[light]]\ndirection = [1.0, 1.0, 1.0]\n\
         [animation]\nfps = 12\nframes = {frames}\n\
         [[animation.track]]\nfield = \"fractal.c\"\n\
         keys = [\n  {{ frame = 0, value = [-0.2, 0.6, 0.2, 0.0] }},\n  {{ frame = {}, value = [-0.3, 0.4, 0.3, 0.2] }},\n]\n\
         [animation.orbit]\ndegrees = 90\n",
        size.0,
        size.1,
        frames - 1
    )
}

fn frames_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = match fs::read_dir(dir) {
        Ok(r) => r
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect(),
        Err(_) => Vec::new(),
    };
    names.sort();
    names
}

#[test]
fn every_frame_has_the_bytes_of_render_frame_n_and_ranges_render_only_theirs() {
    let dir = TempDir::new("animate-frames");
    let scene = dir.write("anim.toml", animated(6, (32, 24)));
    let out = dir.path("frames");
    let o = marcher(&["animate", s(&scene), "-o", s(&out), "--frames", "2:4"]);
    assert_code(&o, 0);
    assert!(
        stdout(&o).contains("3 rendered, 0 already there"),
        "{}",
        stdout(&o)
    );
    assert_eq!(
        frames_in(&out),
        ["frame_00002.png", "frame_00003.png", "frame_00004.png"]
    );
    let o = marcher(&["animate", s(&scene), "-o", s(&out), "--threads", "1"]);
    assert_code(&o, 0);
    assert!(
        stdout(&o).contains("3 rendered, 3 already there"),
        "{}",
        stdout(&o)
    );
    assert_eq!(frames_in(&out).len(), 6);
    let still = dir.path("still.png");
    for n in [0, 3, 5] {
        let o = marcher(&[
            "render",
            s(&scene),
            "-o",
            s(&still),
            "--frame",
            &n.to_string(),
        ]);
        assert_code(&o, 0);
        assert_eq!(
            fs::read(&still).unwrap(),
            fs::read(out.join(format!("frame_{n:05}.png"))).unwrap(),
            "frame {n}"
        );
    }
    // The frames differ (the test can fail), and a frame's PNG renders back to itself.
    assert_ne!(
        fs::read(out.join("frame_00000.png")).unwrap(),
        fs::read(out.join("frame_00005.png")).unwrap()
    );
    let again = dir.path("again.png");
    assert_code(
        &marcher(&["render", s(&out.join("frame_00003.png")), "-o", s(&again)]),
        0,
    );
    let converted = dir.path("frame3.toml");
    assert_code(
        &marcher(&["convert", s(&scene), "-o", s(&converted), "--frame", "3"]),
        0,
    );
    let text = fs::read_to_string(&converted).unwrap();
    assert!(
        !text.contains("[animation]"),
        "a frame's scene is a still: {text}"
    );
    // Without --frame, an animated scene renders frame 0.
    assert_code(&marcher(&["render", s(&scene), "-o", s(&still)]), 0);
    assert_eq!(
        fs::read(&still).unwrap(),
        fs::read(out.join("frame_00000.png")).unwrap()
    );
    let o = marcher(&["render", s(&scene), "-o", s(&still), "--frame", "6"]);
    assert_code(&o, 2);
    assert!(
        stderr(&o).contains("has 6 frames (0 to 5)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_killed_animation_resumes_rendering_only_the_missing_frames() {
    let dir = TempDir::new("animate-kill");
    // Frames of about a tenth of a second each, so that the kill comes mid-run.
    let text = animated(12, (320, 240)).replace("[image]\n", "[image]\nsamples = 3\n");
    let scene = dir.write("anim.toml", text);
    let out = dir.path("frames");
    let mut child = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args([
            "animate",
            s(&scene),
            "-o",
            s(&out),
            "--quiet",
            "--threads",
            "1",
        ])
        .spawn()
        .expect("run marcher");
    let start = Instant::now();
    // Kill it (SIGKILL: no cleanup) once a few frames are done.
    while frames_in(&out)
        .iter()
        .filter(|n| n.starts_with("frame_"))
        .count()
        < 3
    {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no frames appeared"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "marcher ended too early"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done: Vec<(PathBuf, SystemTime)> = frames_in(&out)
        .iter()
        .filter(|n| n.starts_with("frame_"))
        .map(|n| {
            let p = out.join(n);
            let t = fs::metadata(&p).unwrap().modified().unwrap();
            (p, t)
        })
        .collect();
    assert!(done.len() < 12, "the kill came after the last frame");
    std::thread::sleep(Duration::from_millis(20));
    let o = marcher(&["animate", s(&scene), "-o", s(&out), "--threads", "1"]);
    assert_code(&o, 0);
    assert!(
        stdout(&o).contains(&format!(
            "{} rendered, {} already there",
            12 - done.len(),
            done.len()
        )),
        "{}",
        stdout(&o)
    );
    for (p, t) in &done {
        assert_eq!(
            fs::metadata(p).unwrap().modified().unwrap(),
            *t,
            "{} was rendered again",
            p.display()
        );
    }
    let expected: Vec<String> = (0..12).map(|n| format!("frame_{n:05}.png")).collect();
    assert_eq!(
        frames_in(&out),
        expected,
        "every frame, and no partial file"
    );
}

#[test]
fn bad_keyframes_are_refused_at_their_line_before_any_frame_renders() {
    let dir = TempDir::new("animate-bad");
    let good = animated(6, (16, 12));
    let out = dir.path("frames");
    for (bad, line_text, field, words) in [
        (
            good.replace("field = \"fractal.c\"", "field = \"fractal.cc\""),
            "field = \"fractal.cc\"",
            "animation.track[0].field",
            "is not a field of this scene",
        ),
        (
            good.replace("{ frame = 5,", "{ frame = -1,"),
            "{ frame = -1",
            "animation.track[0].keys[1]",
            "keys out of order",
        ),
        (
            good.replace("value = [-0.3, 0.4, 0.3, 0.2]", "value = \"far\""),
            "{ frame = 5",
            "animation.track[0].keys[1].value",
            "only numbers can be interpolated",
        ),
        (
            good.replace(
                "field = \"fractal.c\"",
                "field = \"fractal.c\"\ninterpolation = \"akima\"",
            ),
            "keys = [",
            "animation.track[0].keys",
            "needs at least 3 keys",
        ),
    ] {
        let scene = dir.write("anim.toml", &bad);
        let line = bad[..bad.find(line_text).unwrap()].matches('\n').count() + 1;
        let o = marcher(&["animate", s(&scene), "-o", s(&out)]);
        assert_code(&o, 2);
        let err = stderr(&o);
        assert!(
            err.contains(&format!("anim.toml:{line}:")),
            "line {line}: {err}"
        );
        assert!(
            err.contains(&format!("{field}: ")) && err.contains(words),
            "{err}"
        );
        assert!(
            !out.exists(),
            "nothing is written before the frames are checked"
        );
    }
    let still = dir.write("still.toml", "version = 1\n");
    let o = marcher(&["animate", s(&still), "-o", s(&out)]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("no `[animation]`"), "{}", stderr(&o));
    let o = marcher(&[
        "render",
        s(&still),
        "-o",
        s(&dir.path("x.png")),
        "--frame",
        "1",
    ]);
    assert_code(&o, 2);
}

#[test]
fn the_gif_decodes_to_the_frames() {
    let dir = TempDir::new("animate-gif");
    let scene = dir.write("anim.toml", animated(4, (20, 14)));
    let out = dir.path("frames");
    let gif = dir.path("anim.gif");
    assert_code(
        &marcher(&["animate", s(&scene), "-o", s(&out), "--gif", s(&gif)]),
        0,
    );
    use image::AnimationDecoder;
    let decoder =
        image::codecs::gif::GifDecoder::new(std::io::BufReader::new(fs::File::open(&gif).unwrap()))
            .unwrap();
    let frames = decoder.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 4);
    for (n, f) in frames.iter().enumerate() {
        assert_eq!(f.buffer().dimensions(), (20, 14));
        let (num, den) = f.delay().numer_denom_ms();
        assert!(
            (num as f64 / den as f64 - 1000.0 / 12.0).abs() < 10.0,
            "{num}/{den}"
        );
        // The colours are the frame's, up to the palette's quantisation.
        let png = image::open(out.join(format!("frame_{n:05}.png")))
            .unwrap()
            .to_rgba8();
        let diff: f64 = png
            .pixels()
            .zip(f.buffer().pixels())
            .map(|(a, b)| {
                (0..3)
                    .map(|k| (a[k] as f64 - b[k] as f64).abs())
                    .sum::<f64>()
            })
            .sum::<f64>()
            / (20.0 * 14.0 * 3.0);
        assert!(diff < 8.0, "frame {n}: mean difference {diff}");
    }
    assert!(
        !dir.entries().iter().any(|e| e.contains(".tmp")),
        "{:?}",
        dir.entries()
    );
}

/// `ffprobe`'s answer about the video's first stream: frames, width, height, rate.
fn probe(video: &Path) -> String {
    let o = Command::new("ffprobe")
        .args(["-v", "error", "-select_streams", "v:0", "-count_frames"])
        .args([
            "-show_entries",
            "stream=nb_read_frames,width,height,r_frame_rate",
        ])
        .args(["-of", "csv=p=0"])
        .arg(video)
        .output()
        .expect("run ffprobe");
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o).trim().to_string()
}

#[test]
fn the_video_has_the_frames_size_and_rate() {
    if Command::new("ffprobe").arg("-version").output().is_err() {
        eprintln!("skipped: ffmpeg is not installed here (scripts/test installs it as root)");
        return;
    }
    let dir = TempDir::new("animate-video");
    let scene = dir.write("anim.toml", animated(6, (33, 24)));
    let out = dir.path("frames");
    let video = dir.path("anim.mp4");
    let o = marcher(&["animate", s(&scene), "-o", s(&out), "--video", s(&video)]);
    assert_code(&o, 0);
    // Odd widths are padded to even ones for 4:2:0.
    assert_eq!(probe(&video), "34,24,12/1,6");
    assert!(
        !dir.entries().iter().any(|e| e.contains(".tmp")),
        "{:?}",
        dir.entries()
    );
}

#[test]
fn a_video_without_ffmpeg_is_refused_before_rendering() {
    let dir = TempDir::new("animate-no-ffmpeg");
    let scene = dir.write("anim.toml", animated(3, (16, 12)));
    let out = dir.path("frames");
    let empty = dir.path("bin");
    fs::create_dir(&empty).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_marcher"))
        .args([
            "animate",
            s(&scene),
            "-o",
            s(&out),
            "--video",
            s(&dir.path("a.mp4")),
        ])
        .env("PATH", &empty)
        .output()
        .unwrap();
    assert_code(&o, 2);
    assert!(
        stderr(&o).contains("`ffmpeg` program is not on PATH"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}
