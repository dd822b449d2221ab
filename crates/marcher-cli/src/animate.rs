//! `marcher animate`: an animated scene's frames as numbered PNGs, each written as
//! `marcher render --frame N` writes it, then a video (by the `ffmpeg` program) or a GIF.

use crate::{
    DeviceArg, Failure, Frame, LanesArg, RenderArgs, Run, bad_input, catch_interrupts, frame_of,
    load, runtime, shown, target_of,
};
use indicatif::{ProgressBar, ProgressStyle};
use marcher_render::RenderOptions;
use marcher_render::output::Target;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// The arguments of `marcher animate`.
#[derive(clap::Args)]
pub struct AnimateArgs {
    /// The animated scene: TOML with an `[animation]` table.
    scene: PathBuf,
    /// The folder of the frames, made if missing: frame_00000.png, frame_00001.png, … A
    /// frame already there with this very frame's scene embedded is kept, so a run that
    /// stopped goes on where it was.
    #[arg(short, long, value_name = "DIR")]
    output: PathBuf,
    /// The frames to render: A:B (A to B, both included), A: (to the end), :B, or N.
    #[arg(long, value_name = "A:B")]
    frames: Option<String>,
    /// Then encode the frames as an H.264 video (MP4, MOV or MKV by the name's extension),
    /// with the `ffmpeg` program found on PATH.
    #[arg(long, value_name = "OUT.mp4")]
    video: Option<PathBuf>,
    /// Then encode the frames as an animated GIF.
    #[arg(long, value_name = "OUT.gif")]
    gif: Option<PathBuf>,
    /// Image width in pixels (overrides the scene).
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels (overrides the scene).
    #[arg(long)]
    height: Option<u32>,
    /// N for N×N supersampling, or N paths per pixel with `[render] mode = "path"`
    /// (overrides the scene).
    #[arg(long)]
    samples: Option<u32>,
    /// Render threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Packet width (every choice gives the same frames; for measuring).
    #[arg(long, value_enum, default_value_t = LanesArg::Auto)]
    lanes: LanesArg,
    /// Where to render (see `marcher render --device`): with gpu, every frame must be one
    /// the GPU back end renders.
    #[arg(long, value_enum, default_value_t = DeviceArg::Auto)]
    device: DeviceArg,
    /// Denoise every frame with Intel Open Image Denoise (see `marcher render --denoise`).
    #[arg(long)]
    denoise: bool,
    /// No progress bar and no summary.
    #[arg(short, long)]
    quiet: bool,
}

/// The frames `spec` names (`A:B`, `A:`, `:B`, `N`) among `count`, both ends included.
fn frame_range(spec: Option<&str>, count: u32) -> Result<(u32, u32), String> {
    let last = count - 1;
    let Some(spec) = spec else {
        return Ok((0, last));
    };
    let number = |s: &str, default: u32| -> Result<u32, String> {
        match s.trim() {
            "" => Ok(default),
            t => t
                .parse()
                .map_err(|_| format!("`{t}` is not a frame number")),
        }
    };
    let (a, b) = match spec.split_once(':') {
        Some((a, b)) => (number(a, 0)?, number(b, last)?),
        None if spec.trim().is_empty() => return Err("names no frame".into()),
        None => {
            let n = number(spec, 0)?;
            (n, n)
        }
    };
    if a > b {
        return Err(format!("{a}:{b} runs backwards"));
    }
    if b > last {
        return Err(format!(
            "the animation has {count} frames (0 to {last}), so it has no frame {b}"
        ));
    }
    Ok((a, b))
}

/// Digits of the frame numbers in file names: 5, or more for longer animations.
fn digits(count: u32) -> usize {
    (count.saturating_sub(1)).to_string().len().max(5)
}

/// The file of frame `n`.
fn frame_path(dir: &Path, n: u32, width: usize) -> PathBuf {
    dir.join(format!("frame_{n:0width$}.png"))
}

/// Whether `path` is a PNG that carries exactly `toml` (a frame rendered before).
fn already_rendered(path: &Path, toml: &str) -> bool {
    marcher_scene::embedded_scene_in(path).is_ok_and(|t| t.as_deref() == Some(toml))
}

/// The `ffmpeg` program on PATH.
fn find_ffmpeg() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join("ffmpeg"))
        .find(|p| {
            use std::os::unix::fs::PermissionsExt;
            p.metadata()
                .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        })
}

/// A file output of the animation (the video, the GIF): refused unless it is a regular
/// file or a new one, since it is made beside itself and renamed into place.
fn file_output(path: &Path, flag: &str) -> Result<PathBuf, Failure> {
    match target_of(path)? {
        Target::Replace(p) => Ok(p),
        _ => Err(bad_input(format!(
            "--{flag}: {} is not a regular file; name a file to write",
            shown(path)
        ))),
    }
}

pub fn animate(args: AnimateArgs) -> Result<(), Failure> {
    let started = Instant::now();
    marcher_render::setup::check_threads(args.threads)
        .map_err(|e| bad_input(format!("--threads: {e}")))?;
    let pool = marcher_render::pool_of(args.threads.unwrap_or(0)).map_err(runtime)?;
    let loaded = load(&args.scene, args.quiet)?;
    let Some(timeline) = &loaded.timeline else {
        return Err(bad_input(format!(
            "{}: has no `[animation]` table, so it has no frames to render; `marcher render` renders a still",
            shown(&args.scene)
        )));
    };
    let count = timeline.frames();
    let (first, last) = frame_range(args.frames.as_deref(), count)
        .map_err(|e| bad_input(format!("--frames: {e}")))?;
    let ffmpeg = match &args.video {
        Some(_) => Some(find_ffmpeg().ok_or_else(|| {
            bad_input(
                "--video: the `ffmpeg` program is not on PATH; install it (Debian: apt-get install ffmpeg) or leave out --video (the frames and --gif need no ffmpeg)",
            )
        })?),
        None => None,
    };
    let video = args
        .video
        .as_deref()
        .map(|p| file_output(p, "video"))
        .transpose()?;
    let gif = args
        .gif
        .as_deref()
        .map(|p| file_output(p, "gif"))
        .transpose()?;
    // Every frame's scene is checked before the first is rendered.
    let render_args = |n: u32, output: PathBuf| RenderArgs {
        scene: args.scene.clone(),
        output,
        frame: Some(n),
        width: args.width,
        height: args.height,
        samples: args.samples,
        threads: args.threads,
        aovs: None,
        quiet: true,
        timings: false,
        lanes: args.lanes,
        resume: false,
        denoise: args.denoise,
        device: args.device,
    };
    let width = digits(count);
    let mut denoise = args.denoise;
    let lanes = (args.lanes != LanesArg::Auto).then_some("--lanes");
    for n in first..=last {
        let frame = frame_of(&loaded, &render_args(n, PathBuf::new()), Some(n))?;
        denoise |= frame.scene.output.denoise;
        if let (DeviceArg::Gpu, Some(what)) = (
            args.device,
            crate::cpu_only(&frame.scene, &frame.instants, lanes),
        ) {
            return Err(crate::refusal(&args.scene, &format!("{what} (frame {n})")));
        }
    }
    let opened = crate::open_gpu(args.device)?;
    if let (Some(gpu), false) = (&opened, args.quiet) {
        eprintln!("marcher: rendering on the GPU: {}", gpu.name());
    }
    let oidn = if denoise {
        Some(
            marcher_render::denoise::Oidn::load()
                .map_err(|e| bad_input(format!("{}: cannot denoise: {e}", shown(&args.scene))))?,
        )
    } else {
        None
    };
    std::fs::create_dir_all(&args.output).map_err(|e| {
        runtime(format!(
            "{}: cannot make the folder: {e}",
            shown(&args.output)
        ))
    })?;
    let outputs: Vec<(&Path, Target)> = [&video, &gif]
        .into_iter()
        .flatten()
        .map(|p| (p.as_path(), Target::Replace(p.clone())))
        .collect();
    let pairs: Vec<(&Path, &Target)> = outputs.iter().map(|(p, t)| (*p, t)).collect();
    crate::check_distinct(&loaded, &pairs)?;
    let stop = catch_interrupts()?;
    let bar = (!args.quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = ProgressBar::new((last - first + 1) as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} [{bar:40}] {pos}/{len} frames  ETA {eta}  {msg}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar
    });
    let (mut rendered, mut kept) = (0u32, 0u32);
    let mut render_time = Duration::ZERO;
    for n in first..=last {
        let path = frame_path(&args.output, n, width);
        let frame_args = render_args(n, path.clone());
        let Frame {
            scene,
            instants,
            toml,
        } = frame_of(&loaded, &frame_args, Some(n))?;
        if already_rendered(&path, &toml) {
            kept += 1;
        } else {
            let target = target_of(&path)?;
            let denoiser = if scene.output.denoise {
                oidn.as_ref()
            } else {
                None
            };
            let opts = RenderOptions {
                aovs: denoiser.is_some(),
                cancel: Some(&stop),
                lanes: args.lanes.into(),
                ..RenderOptions::default()
            };
            let reason = crate::cpu_only(&scene, &instants, lanes);
            let gpu = crate::use_gpu(opened.as_ref(), args.device, reason, &args.scene, true)?;
            let run = Run {
                args: &frame_args,
                scene: &scene,
                instants: &instants,
                toml: &toml,
                png: &target,
                oidn: denoiser,
                gpu,
            };
            let (elapsed, _, _) = pool.install(|| run.write_outputs(&opts, None))?;
            render_time += elapsed;
            rendered += 1;
        }
        if let Some(b) = &bar {
            b.inc(1);
            b.set_message(format!("frame {n}"));
        }
        if stop.load(Ordering::Relaxed) {
            return Err(Failure {
                code: 130,
                message: format!(
                    "interrupted after frame {n}; the frames written are kept, and running the same command again renders the rest"
                ),
            });
        }
    }
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if !args.quiet {
        let per_second = if render_time > Duration::ZERO {
            format!(
                ", {:.2} frames per second",
                rendered as f64 / render_time.as_secs_f64()
            )
        } else {
            String::new()
        };
        println!(
            "{}: frames {first} to {last}: {rendered} rendered, {kept} already there, {:.3} s{per_second}",
            shown(&args.output),
            started.elapsed().as_secs_f64()
        );
    }
    let frames: Vec<PathBuf> = (first..=last)
        .map(|n| frame_path(&args.output, n, width))
        .collect();
    if let (Some(ffmpeg), Some(out)) = (ffmpeg, &video) {
        encode_video(
            &ffmpeg,
            &args.output,
            first,
            &frames,
            timeline.fps(),
            width,
            out,
            &stop,
        )?;
        if !args.quiet {
            println!(
                "{}: {} frames at {} fps",
                shown(out),
                frames.len(),
                timeline.fps()
            );
        }
    }
    if let Some(out) = &gif {
        encode_gif(&frames, timeline.fps(), out, &stop)?;
        if !args.quiet {
            println!("{}: {} frames", shown(out), frames.len());
        }
    }
    Ok(())
}

/// The temporary sibling of `out` that an encoder writes before it is renamed into place
/// (its extension kept, for the programs that choose a format by it).
fn temporary_beside(out: &Path) -> PathBuf {
    let name = out.file_name().unwrap_or_default().to_string_lossy();
    let ext = out
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    out.with_file_name(format!(".{name}.{}.tmp{ext}", std::process::id()))
}

/// Runs ffmpeg over the frames into `out` (through a temporary file renamed into place).
#[allow(clippy::too_many_arguments)]
fn encode_video(
    ffmpeg: &Path,
    dir: &Path,
    first: u32,
    frames: &[PathBuf],
    fps: f64,
    width: usize,
    out: &Path,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<(), Failure> {
    let temp = temporary_beside(out);
    let pattern = dir.join(format!("frame_%0{width}d.png"));
    let mut child = std::process::Command::new(ffmpeg)
        .args(["-nostdin", "-y", "-loglevel", "error", "-framerate"])
        .arg(format!("{fps}"))
        .arg("-start_number")
        .arg(first.to_string())
        .arg("-i")
        .arg(&pattern)
        .arg("-frames:v")
        .arg(frames.len().to_string())
        // H.264 in 4:2:0 wants even sizes: an odd row or column is repeated.
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-c:v",
            "libx264",
            "-pix_fmt",
            "yuv420p",
            "-movflags",
            "+faststart",
        ])
        .arg(&temp)
        .stdin(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .map_err(|e| runtime(format!("--video: cannot run {}: {e}", ffmpeg.display())))?;
    let mut stderr = child.stderr.take().expect("piped");
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = std::io::Read::read_to_string(&mut stderr, &mut text);
        text
    });
    let status = loop {
        if let Some(status) = child
            .try_wait()
            .map_err(|e| runtime(format!("--video: {e}")))?
        {
            break status;
        }
        if stop.load(Ordering::Relaxed) {
            let _ = child.kill();
            let _ = child.wait();
            let _ = std::fs::remove_file(&temp);
            return Err(Failure {
                code: 130,
                message: format!("interrupted; {} was not written", shown(out)),
            });
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let said = reader.join().unwrap_or_default();
    if !status.success() {
        let _ = std::fs::remove_file(&temp);
        return Err(runtime(format!(
            "--video: ffmpeg failed ({status}): {}",
            said.trim()
        )));
    }
    std::fs::rename(&temp, out).map_err(|e| {
        let _ = std::fs::remove_file(&temp);
        runtime(format!("{}: cannot write: {e}", shown(out)))
    })
}

/// Encodes the frames as an animated GIF at `fps`, looping, through a staged file.
fn encode_gif(
    frames: &[PathBuf],
    fps: f64,
    out: &Path,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<(), Failure> {
    use image::codecs::gif::{GifEncoder, Repeat};
    let target = Target::Replace(out.to_path_buf());
    let delay = image::Delay::from_numer_denom_ms(1000, (fps.round() as u32).max(1));
    let written = marcher_render::output::stage(&target, Some(stop), |w| {
        let mut encoder = GifEncoder::new_with_speed(w, 10);
        encoder
            .set_repeat(Repeat::Infinite)
            .map_err(std::io::Error::other)?;
        for path in frames {
            if stop.load(Ordering::Relaxed) {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::Interrupted,
                    "interrupted",
                ));
            }
            let rgba = image::open(path)
                .map_err(|e| std::io::Error::other(format!("{}: {e}", shown(path))))?
                .to_rgba8();
            encoder
                .encode_frame(image::Frame::from_parts(rgba, 0, 0, delay))
                .map_err(std::io::Error::other)?;
        }
        Ok(())
    })
    .and_then(|(staged, _)| staged.commit());
    written.map(|_| ()).map_err(|e| {
        if e.kind() == std::io::ErrorKind::Interrupted {
            Failure {
                code: 130,
                message: format!("interrupted; {} was not written", shown(out)),
            }
        } else {
            runtime(format!("--gif: {}: cannot write: {e}", shown(out)))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges_include_both_ends() {
        assert_eq!(frame_range(None, 48), Ok((0, 47)));
        assert_eq!(frame_range(Some("10:20"), 48), Ok((10, 20)));
        assert_eq!(frame_range(Some("10:"), 48), Ok((10, 47)));
        assert_eq!(frame_range(Some(":3"), 48), Ok((0, 3)));
        assert_eq!(frame_range(Some("7"), 48), Ok((7, 7)));
        assert!(
            frame_range(Some("20:10"), 48)
                .unwrap_err()
                .contains("backwards")
        );
        assert!(
            frame_range(Some("40:48"), 48)
                .unwrap_err()
                .contains("no frame 48")
        );
        assert!(frame_range(Some("x:3"), 48).unwrap_err().contains("`x`"));
        assert_eq!(digits(48), 5);
        assert_eq!(digits(1_000_000), 6);
    }
}
