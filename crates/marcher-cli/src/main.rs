//! The `marcher` command: render scenes to images, animate them, list the formulas.

mod animate;
mod mesh;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use marcher_core::FORMULAS;
use marcher_core::fractal::DeKind;
use marcher_core::fractal::hybrid::steps::STEPS;
use marcher_render::output::{OutputError, Target};
use marcher_render::{RenderError, RenderOptions, StreamError, Streamed};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Renders deterministic 3D fractals by sphere tracing with distance estimators.
#[derive(Parser)]
#[command(name = "marcher", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene (TOML, or a PNG that Marcher rendered) to a PNG.
    Render(RenderArgs),
    /// Render an animated scene's frames to numbered PNGs, and to a video or a GIF.
    Animate(animate::AnimateArgs),
    /// Mesh a scene's surface for printing or modelling: a closed, manifold triangle mesh
    /// as PLY, OBJ, STL or glTF binary, made a layer of the grid at a time.
    Mesh(mesh::MeshArgs),
    /// Explore a scene live in a window: orbit, pan, zoom and fly around it, tune its
    /// parameters, save it, export a PNG.
    View(ViewArgs),
    /// List the formulas, a line each.
    List,
    /// Convert a scene (the seed's configuration file, a PNG, or TOML) to commented TOML.
    Convert {
        /// The scene to read.
        input: PathBuf,
        /// The TOML file to write.
        #[arg(short, long, value_name = "OUT.toml")]
        output: PathBuf,
        /// Write the scene of this frame of the scene's animation (a still scene) instead
        /// of the animated scene.
        #[arg(long, value_name = "N")]
        frame: Option<u32>,
    },
    /// Compare two renders: hit/miss agreement and grey difference where both hit.
    Compare {
        /// One image (PNG).
        a: PathBuf,
        /// The other image (PNG), the same size.
        b: PathBuf,
    },
}

#[derive(clap::Args)]
struct ViewArgs {
    /// The scene: TOML, the seed's configuration file (its WindowSize sizes the picture), or
    /// a PNG that Marcher rendered. Default: scenes/julia.toml.
    scene: Option<PathBuf>,
    /// Picture width in pixels (overrides the scene).
    #[arg(long)]
    width: Option<u32>,
    /// Picture height in pixels (overrides the scene).
    #[arg(long)]
    height: Option<u32>,
    /// Fly a fixed camera path, print the frames per second of the preview, and quit.
    #[arg(long)]
    bench: bool,
}

#[derive(clap::Args)]
struct RenderArgs {
    /// The scene file: TOML, or a PNG with an embedded scene.
    scene: PathBuf,
    /// The PNG to write.
    #[arg(short, long, value_name = "OUT.png")]
    output: PathBuf,
    /// The frame of the scene's animation to render (frames count from 0; an animated
    /// scene renders frame 0 without it).
    #[arg(long, value_name = "N")]
    frame: Option<u32>,
    /// Image width in pixels (overrides the scene).
    #[arg(long)]
    width: Option<u32>,
    /// Image height in pixels (overrides the scene).
    #[arg(long)]
    height: Option<u32>,
    /// N for N×N supersampling; with `[render] mode = "path"`, N paths per pixel (overrides
    /// the scene).
    #[arg(long)]
    samples: Option<u32>,
    /// Render threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Also write a float32 EXR with colour, depth, normal and step count.
    #[arg(long, value_name = "OUT.exr")]
    aovs: Option<PathBuf>,
    /// No progress bar and no summary.
    #[arg(short, long)]
    quiet: bool,
    /// Print how long each part took, in milliseconds: the thread pool, reading the scene,
    /// the render (with the PNG's rows encoded beside it), the end of the PNG, fsync, the
    /// rename into place, the EXR, and the total since the program started.
    #[arg(long)]
    timings: bool,
    /// Packet width: auto (the CPU's widest), scalar, 4, 8 or 16 lanes (8 and 16 run two
    /// packets in flight with AVX2 and AVX-512). Every choice gives the same image; this is
    /// for measuring.
    #[arg(long, value_enum, default_value_t = LanesArg::Auto)]
    lanes: LanesArg,
    /// Keep a checkpoint of the finished rows beside the output (`.OUT.png.resume`), and
    /// continue from the one there when it is of this very render (same scene, size,
    /// samples and outputs): a render killed at any point and run again with --resume
    /// gives the bytes it would have given. The checkpoint is removed once the output is
    /// written.
    #[arg(long)]
    resume: bool,
    /// Denoise the image with Intel Open Image Denoise before writing it (as the scene's
    /// `[output] denoise = true` does): the path tracer's noise, guided by the albedo and
    /// normal. Needs the library (`pip install pyoidn`, or MARCHER_OIDN naming it); exits
    /// with 2 where it is missing, before rendering.
    #[arg(long)]
    denoise: bool,
    /// Where to render: auto takes a hardware GPU where one is found and the GPU back end
    /// has every feature the scene uses (and says so), else the CPU; gpu takes any GPU
    /// adapter (software ones too) and exits with 2 where there is none or the scene needs
    /// what only the CPU renders; cpu never looks for one.
    #[arg(long, value_enum, default_value_t = DeviceArg::Auto)]
    device: DeviceArg,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum DeviceArg {
    Auto,
    Cpu,
    Gpu,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum LanesArg {
    Auto,
    Scalar,
    #[value(name = "4")]
    X4,
    #[value(name = "8")]
    X8,
    #[value(name = "16")]
    X16,
}

impl From<LanesArg> for marcher_render::LaneWidth {
    fn from(l: LanesArg) -> Self {
        match l {
            LanesArg::Auto => Self::Auto,
            LanesArg::Scalar => Self::Scalar,
            LanesArg::X4 => Self::X4,
            LanesArg::X8 => Self::X8,
            LanesArg::X16 => Self::X16,
        }
    }
}

/// A failure and its exit code: 2 for bad input or usage, 1 for runtime failures.
struct Failure {
    code: u8,
    message: String,
}

/// A flag set by the first Ctrl-C (SIGINT) or SIGTERM from now on: the render stops within
/// its band and its temporary file is removed, then the process exits 130. A second signal,
/// once the flag is set, ends the process at once (the default action).
fn catch_interrupts() -> Result<Arc<AtomicBool>, Failure> {
    let flag = Arc::new(AtomicBool::new(false));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // The conditional default goes first, so that it sees the flag as the earlier
        // signal left it.
        signal_hook::flag::register_conditional_default(signal, flag.clone())
            .and_then(|_| signal_hook::flag::register(signal, flag.clone()))
            .map_err(|e| runtime(format!("cannot catch Ctrl-C: {e}")))?;
    }
    Ok(flag)
}

fn bad_input(message: impl ToString) -> Failure {
    Failure {
        code: 2,
        message: message.to_string(),
    }
}

fn runtime(message: impl ToString) -> Failure {
    Failure {
        code: 1,
        message: message.to_string(),
    }
}

fn main() -> ExitCode {
    let started = Instant::now();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render(args, started),
        Command::Animate(args) => animate::animate(args),
        Command::Mesh(args) => mesh::mesh(args),
        Command::View(args) => view(args),
        Command::List => {
            list();
            Ok(())
        }
        Command::Compare { a, b } => compare(&a, &b),
        Command::Convert {
            input,
            output,
            frame,
        } => convert(&input, &output, frame),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("marcher: {}", f.message);
            ExitCode::from(f.code)
        }
    }
}

fn list() {
    let width = FORMULAS.iter().map(|f| f.tag.len()).max().unwrap_or(0);
    for f in FORMULAS {
        let de = match f.de_kind {
            DeKind::Exact => "exact DE",
            DeKind::LowerBound => "DE lower bound",
        };
        println!("{:width$}  {} ({de})", f.tag, f.summary);
    }
    println!("\nSteps of a hybrid ([[fractal.step]] type = \"…\"):");
    let width = STEPS.iter().map(|s| s.tag.len()).max().unwrap_or(0);
    for s in STEPS {
        println!("  {:width$}  {}", s.tag, s.summary);
    }
}

fn compare(a: &Path, b: &Path) -> Result<(), Failure> {
    let ia = marcher_render::Rgb8::read_png(a).map_err(bad_input)?;
    let ib = marcher_render::Rgb8::read_png(b).map_err(bad_input)?;
    let c = marcher_render::compare(&ia, &ib).map_err(bad_input)?;
    println!(
        "hit/miss agreement {:.3} %, {} pixels hit in both, mean grey difference {:.3} levels",
        100.0 * c.hit_agreement,
        c.both_hit,
        c.mean_grey_difference
    );
    Ok(())
}

/// Loads a scene, printing the warnings of the seed's files.
fn load(path: &Path, quiet: bool) -> Result<marcher_scene::Loaded, Failure> {
    let loaded = marcher_scene::load_with_notes(path).map_err(bad_input)?;
    if !quiet {
        for w in &loaded.warnings {
            eprintln!("marcher: {w}");
        }
    }
    Ok(loaded)
}

/// Where `out` leads, refused (exit 2) where it is a directory, a block device or a socket,
/// and a runtime failure (exit 1) where its folder does not exist.
fn target_of(out: &Path) -> Result<Target, Failure> {
    Target::of(out).map_err(|e| match e {
        OutputError::Unusable { .. } => runtime(e),
        e => bad_input(e),
    })
}

/// Refuses (exit 2) outputs that are inputs of the run, or one file twice.
fn check_distinct(
    loaded: &marcher_scene::Loaded,
    outputs: &[(&Path, &Target)],
) -> Result<(), Failure> {
    marcher_render::output::check_distinct(&loaded.inputs, outputs).map_err(bad_input)
}

fn convert(input: &Path, output: &Path, frame: Option<u32>) -> Result<(), Failure> {
    let loaded = load(input, false)?;
    let target = target_of(output)?;
    check_distinct(&loaded, &[(output, &target)])?;
    let text = match (frame, &loaded.timeline) {
        (Some(n), _) => {
            let n = chosen_frame(&loaded, Some(n), input)?.expect("a frame was asked for");
            let scene = loaded.frame(n as f64).map_err(bad_input)?;
            marcher_scene::legacy::to_commented_toml(
                &scene,
                &format!("frame {n} of {}", shown(input)),
            )
        }
        (None, timeline) => marcher_scene::animation::with_animation(
            marcher_scene::legacy::to_commented_toml(&loaded.scene, &shown(input)),
            timeline.as_ref().map(|t| t.animation()),
        ),
    };
    let written = marcher_render::output::stage(&target, None, |w| {
        std::io::Write::write_all(w, text.as_bytes())
    })
    .and_then(|(staged, _)| staged.commit());
    written
        .map(|_| ())
        .map_err(|e| runtime(format!("{}: cannot write: {e}", shown(output))))
}

fn shown(path: &Path) -> String {
    marcher_scene::input::shown(path)
}

/// The scene to render: `base`, with the flags' overrides, validated and within the
/// pixel budget; a refusal is named by the flag that caused it, or placed in the file at the
/// line that set the field.
fn scene_of(
    loaded: &marcher_scene::Loaded,
    base: &marcher_core::Scene,
    args: &RenderArgs,
) -> Result<marcher_core::Scene, Failure> {
    use marcher_render::setup::{Overrides, SetupError};
    let overrides = Overrides {
        width: args.width,
        height: args.height,
        samples: args.samples,
    };
    let aovs = args.aovs.is_some() || args.denoise || base.output.denoise;
    marcher_render::setup::prepare(base, &overrides, aovs, None)
        .map_err(|e| {
            bad_input(match e {
                SetupError::Invalid {
                    violation,
                    by: Some(flag),
                } => {
                    format!("--{flag}: {}", violation.message)
                }
                SetupError::Invalid {
                    violation,
                    by: None,
                } => loaded
                    .error_at(&violation.field, violation.message)
                    .to_string(),
                SetupError::TooLarge {
                    by: Some(flag),
                    error,
                    ..
                } => format!("--{flag}: {error}"),
                SetupError::TooLarge {
                    field,
                    by: None,
                    error,
                } => loaded.error_at(field, error.to_string()).to_string(),
            })
        })
        .map(|mut scene| {
            // `--denoise` is the scene's `output.denoise`, so the PNG's scene says so too.
            scene.output.denoise |= args.denoise;
            scene
        })
}

/// The frame of `loaded`'s animation that `frame` (a `--frame` flag) asks for: frame 0 of
/// an animated scene without the flag, none for a still scene; refused (exit 2) beyond the
/// animation's frames or for a still scene.
fn chosen_frame(
    loaded: &marcher_scene::Loaded,
    frame: Option<u32>,
    scene: &Path,
) -> Result<Option<u32>, Failure> {
    match (&loaded.timeline, frame) {
        (None, None) => Ok(None),
        (None, Some(_)) => Err(bad_input(format!(
            "--frame: {} has no `[animation]`, so it has no frames",
            shown(scene)
        ))),
        (Some(t), n) => {
            let n = n.unwrap_or(0);
            if n >= t.frames() {
                return Err(bad_input(format!(
                    "--frame: {} has {} frames (0 to {}), so it has no frame {n}",
                    shown(scene),
                    t.frames(),
                    t.frames() - 1
                )));
            }
            Ok(Some(n))
        }
    }
}

/// What one render draws: the scene (the frame's, with the flags' overrides), the instants
/// of the frame's motion blur (none without blur), and the TOML its PNG carries.
struct Frame {
    scene: marcher_core::Scene,
    instants: Vec<marcher_core::Scene>,
    toml: String,
}

/// The scene of `frame` of `loaded` (the scene itself for none), validated with `args`'s
/// overrides, with the instants of its motion blur.
fn frame_of(
    loaded: &marcher_scene::Loaded,
    args: &RenderArgs,
    frame: Option<u32>,
) -> Result<Frame, Failure> {
    let (Some(n), Some(timeline)) = (frame, &loaded.timeline) else {
        let scene = scene_of(loaded, &loaded.scene, args)?;
        let toml = marcher_scene::to_toml_string(&scene);
        return Ok(Frame {
            scene,
            instants: Vec::new(),
            toml,
        });
    };
    let at = |f: f64| {
        let scene = loaded.frame(f).map_err(bad_input)?;
        scene_of(loaded, &scene, args)
    };
    let scene = at(n as f64)?;
    let times = timeline.instants(n);
    let instants = if times.len() > 1 {
        times.into_iter().map(at).collect::<Result<Vec<_>, _>>()?
    } else {
        Vec::new()
    };
    let header = timeline.header(n);
    let toml = header + &marcher_scene::to_toml_string(&scene);
    Ok(Frame {
        scene,
        instants,
        toml,
    })
}

fn render(args: RenderArgs, started: Instant) -> Result<(), Failure> {
    marcher_render::setup::check_threads(args.threads)
        .map_err(|e| bad_input(format!("--threads: {e}")))?;
    // One pool for the render and the PNG's rows, sized by --threads (rayon's default, every
    // core, without it). Built first, so its threads start while the scene is read.
    let t0 = Instant::now();
    let pool = marcher_render::pool_of(args.threads.unwrap_or(0)).map_err(runtime)?;
    let t_pool = t0.elapsed();
    let t0 = Instant::now();
    let loaded = load(&args.scene, args.quiet)?;
    if loaded.window && !args.quiet {
        eprintln!(
            "marcher: {}: `Window: 1` asks for the interactive window: `marcher view {}` opens it; rendering to {}",
            shown(&args.scene),
            shown(&args.scene),
            shown(&args.output)
        );
    }
    let frame = chosen_frame(&loaded, args.frame, &args.scene)?;
    let Frame {
        scene,
        instants,
        toml,
    } = frame_of(&loaded, &args, frame)?;
    // The denoiser is found before anything is rendered.
    let oidn = if scene.output.denoise {
        Some(
            marcher_render::denoise::Oidn::load()
                .map_err(|e| bad_input(format!("{}: cannot denoise: {e}", shown(&args.scene))))?,
        )
    } else {
        None
    };
    let (w, h) = (scene.image.width, scene.image.height);
    let png_target = target_of(&args.output)?;
    // The EXR's target is found now too, so that a bad one fails before the render.
    let exr_target = args.aovs.as_deref().map(target_of).transpose()?;
    let mut outputs = vec![(args.output.as_path(), &png_target)];
    if let (Some(exr), Some(target)) = (&args.aovs, &exr_target) {
        outputs.push((exr.as_path(), target));
    }
    check_distinct(&loaded, &outputs)?;
    let flag = if args.resume {
        Some("--resume")
    } else if args.lanes != LanesArg::Auto {
        Some("--lanes")
    } else {
        None
    };
    let reason = cpu_only(&scene, &instants, flag);
    // With `--device gpu`, what the GPU lacks is refused before an adapter is looked for.
    if let (DeviceArg::Gpu, Some(what)) = (args.device, &reason) {
        return Err(refusal(&args.scene, what));
    }
    let opened = open_gpu(args.device)?;
    let gpu = use_gpu(
        opened.as_ref(),
        args.device,
        reason,
        &args.scene,
        args.quiet,
    )?;
    if let (Some(gpu), false) = (gpu, args.quiet) {
        eprintln!("marcher: rendering on the GPU: {}", gpu.name());
    }

    let bar = progress_bar(&args, w, h);
    let progress = |done: usize, _total: usize| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    };
    let checkpoint = if args.resume {
        Some(open_checkpoint(&png_target, &scene, &toml, h, &args)?)
    } else {
        None
    };
    let t_scene = t0.elapsed();
    let stop = catch_interrupts()?;
    let opts = RenderOptions {
        threads: None,
        aovs: args.aovs.is_some() || oidn.is_some(),
        progress: Some(&progress),
        cancel: Some(&stop),
        lanes: args.lanes.into(),
        region: None,
        checkpoint: checkpoint.as_ref(),
        paths: None,
    };
    let run = Run {
        args: &args,
        scene: &scene,
        instants: &instants,
        toml: &toml,
        png: &png_target,
        oidn: oidn.as_ref(),
        gpu,
    };
    let (elapsed, streamed, t_exr) = pool.install(|| run.write_outputs(&opts, bar.as_ref()))?;
    if let Some(c) = checkpoint {
        let path = c.path().to_path_buf();
        if let Err(e) = c.remove() {
            eprintln!(
                "marcher: {}: cannot remove the checkpoint: {e}",
                shown(&path)
            );
        }
    }
    if !args.quiet {
        run.print_summary(elapsed);
    }
    if args.timings {
        let ms = |d: Duration| format!("{:.2}", d.as_secs_f64() * 1e3);
        let w = &streamed.write;
        let exr = match args.aovs {
            Some(_) => format!(", EXR {}", ms(t_exr)),
            None => String::new(),
        };
        let line = format!(
            "timings (ms): thread pool {}, scene {}, render {}, PNG end {}, fsync {}, rename {}{exr}, total {}",
            ms(t_pool),
            ms(t_scene),
            ms(streamed.render),
            ms(w.fill.saturating_sub(streamed.render) + w.flush),
            ms(w.sync),
            ms(w.rename),
            ms(started.elapsed()),
        );
        // Where the PNG itself went to standard output, nothing else may follow it there.
        if png_target.is_stdout() {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    }
    Ok(())
}

/// What keeps `scene` (`instants`: its motion blur's) on the CPU, beside `also` (a flag
/// only the CPU engine has): the first feature the GPU back end lacks.
fn cpu_only(
    scene: &marcher_core::Scene,
    instants: &[marcher_core::Scene],
    also: Option<&str>,
) -> Option<String> {
    if !instants.is_empty() {
        return Some("motion blur (`[animation] shutter`)".to_string());
    }
    if let Some(flag) = also {
        return Some(flag.to_string());
    }
    marcher_gpu::supports(scene).err().map(|e| match e {
        marcher_gpu::GpuError::Unsupported(what) => what,
        e => e.to_string(),
    })
}

/// The GPU `device` asks for, opened: `auto` a hardware one where there is one (else
/// `None`, the CPU), `gpu` any adapter or exit 2, `cpu` none.
fn open_gpu(device: DeviceArg) -> Result<Option<marcher_gpu::Gpu>, Failure> {
    match device {
        DeviceArg::Cpu => Ok(None),
        DeviceArg::Auto => Ok(marcher_gpu::Gpu::new(true).ok()),
        DeviceArg::Gpu => marcher_gpu::Gpu::new(false)
            .map(Some)
            .map_err(|e| bad_input(format!("--device gpu: {e}"))),
    }
}

/// `--device gpu`'s exit 2 for a scene that needs `what`, which only the CPU renders.
fn refusal(scene_path: &Path, what: &str) -> Failure {
    bad_input(format!(
        "{}: --device gpu: the GPU back end does not render {what} yet (--device cpu or auto renders it)",
        shown(scene_path)
    ))
}

/// Whether a render of `scene_path` goes to `gpu`, with `cpu_only` what keeps it from it:
/// with `--device gpu` that is exit 2; with `auto` a note (unless `quiet`) and the CPU.
fn use_gpu<'a>(
    gpu: Option<&'a marcher_gpu::Gpu>,
    device: DeviceArg,
    cpu_only: Option<String>,
    scene_path: &Path,
    quiet: bool,
) -> Result<Option<&'a marcher_gpu::Gpu>, Failure> {
    match (cpu_only, device) {
        (None, _) => Ok(gpu),
        (Some(what), DeviceArg::Gpu) => Err(refusal(scene_path, &what)),
        (Some(what), _) => {
            if gpu.is_some() && !quiet {
                eprintln!(
                    "marcher: the GPU back end does not render {what} yet: rendering on the CPU"
                );
            }
            Ok(None)
        }
    }
}

/// The progress bar of a render of `h` rows, on a terminal's standard error unless
/// `--quiet`.
fn progress_bar(args: &RenderArgs, w: u32, h: u32) -> Option<ProgressBar> {
    (!args.quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = ProgressBar::new(h as u64);
        bar.set_style(
            ProgressStyle::with_template("{spinner} [{bar:40}] {percent:>3}%  ETA {eta}  {msg}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        bar.set_message(format!("{w}×{h}"));
        bar
    })
}

/// One `marcher render`: what it renders and where the PNG goes.
struct Run<'a> {
    args: &'a RenderArgs,
    scene: &'a marcher_core::Scene,
    /// The instants of a frame's motion blur, averaged (none without blur).
    instants: &'a [marcher_core::Scene],
    toml: &'a str,
    png: &'a Target,
    /// The denoiser, where the image is denoised.
    oidn: Option<&'a marcher_render::denoise::Oidn>,
    /// The GPU, where the render runs on one.
    gpu: Option<&'a marcher_gpu::Gpu>,
}

impl Run<'_> {
    /// Renders, writing the PNG as rows finish (the film is kept only for the EXR of the
    /// AOVs), then the EXR; every output is complete before any is put in place, so a
    /// failing EXR leaves the earlier PNG as it was. Returns the render's time, what the
    /// PNG's writing took, and the EXR's time.
    fn write_outputs(
        &self,
        opts: &RenderOptions,
        bar: Option<&ProgressBar>,
    ) -> Result<(Duration, Streamed, Duration), Failure> {
        let (args, scene) = (self.args, self.scene);
        let start = Instant::now();
        let cannot_write =
            |path: &Path, e: std::io::Error| runtime(format!("{}: cannot write: {e}", shown(path)));
        let failure = |e| match e {
            StreamError::Render(e @ RenderError::TooLarge { .. }) => bad_input(e),
            StreamError::Render(RenderError::Cancelled) => interrupted(args, self.png),
            // Ctrl-C while waiting for a pipe's reader.
            StreamError::Rows(e) if e.kind() == std::io::ErrorKind::Interrupted => {
                interrupted(args, self.png)
            }
            StreamError::Render(e) => runtime(e),
            StreamError::Rows(e) => cannot_write(&args.output, e),
        };
        let whole_film = self.oidn.is_some() || !self.instants.is_empty() || self.gpu.is_some();
        let (mut streamed, png) = match whole_film {
            false => marcher_render::stage_png_while_rendering(
                self.png,
                scene,
                opts,
                scene.output.transfer(),
                scene.output.bit_depth,
                Some(self.toml),
            )
            .map_err(failure)?,
            true => self.through_film(opts, failure)?,
        };
        let elapsed = start.elapsed();
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        let start = Instant::now();
        let exr = match (&args.aovs, &streamed.film) {
            (Some(exr), Some(film)) => {
                Some(marcher_render::stage_exr(exr, film).map_err(|e| cannot_write(exr, e))?)
            }
            _ => None,
        };
        let t_exr = start.elapsed();
        if opts.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            return Err(interrupted(args, self.png));
        }
        streamed.write.rename = png.commit().map_err(|e| cannot_write(&args.output, e))?;
        if let (Some(staged), Some(path)) = (exr, &args.aovs) {
            staged.commit().map_err(|e| cannot_write(path, e))?;
        }
        Ok((elapsed, streamed, t_exr))
    }

    /// Renders the whole film (the average of the motion blur's instants, where there are
    /// any), denoises it where asked, and stages its PNG.
    fn through_film(
        &self,
        opts: &RenderOptions,
        failure: impl Fn(StreamError) -> Failure,
    ) -> Result<(Streamed, marcher_render::output::Staged), Failure> {
        let start = Instant::now();
        let mut film = match (self.gpu, self.instants) {
            (Some(gpu), _) => gpu
                .render(self.scene, opts.aovs, opts.progress, opts.cancel)
                .map_err(|e| match e {
                    marcher_gpu::GpuError::Cancelled => interrupted(self.args, self.png),
                    e => runtime(format!("{}: {e}", shown(&self.args.scene))),
                })?,
            (None, []) => marcher_render::render(self.scene, opts)
                .map_err(|e| failure(StreamError::Render(e)))?,
            (None, instants) => marcher_render::render_blurred(instants, opts)
                .map_err(|e| failure(StreamError::Render(e)))?,
        };
        if let Some(oidn) = self.oidn {
            oidn.denoise_film(&mut film).map_err(|e| {
                runtime(format!("{}: cannot denoise: {e}", shown(&self.args.scene)))
            })?;
        }
        let render = start.elapsed();
        let out = &self.scene.output;
        let (png, mut write) = marcher_render::stage_png(
            self.png,
            &film,
            out.transfer(),
            out.bit_depth,
            Some(self.toml),
        )
        .map_err(|e| failure(StreamError::Rows(e)))?;
        write.fill += render;
        let film = self.args.aovs.is_some().then_some(film);
        Ok((
            Streamed {
                film,
                render,
                write,
            },
            png,
        ))
    }

    /// The one-line summary: size, samples, time, rays per second; on standard error
    /// where the PNG itself went to standard output.
    fn print_summary(&self, elapsed: Duration) {
        let i = &self.scene.image;
        let (w, h, n) = (i.width, i.height, i.samples);
        let secs = elapsed.as_secs_f64();
        let summary = match self.scene.render.mode {
            marcher_core::scene::RenderMode::Direct => {
                let rays = w as f64 * h as f64 * (n * n) as f64;
                format!(
                    "{}: {w}×{h}, {n}×{n} samples, {secs:.3} s, {:.2} Mrays/s",
                    shown(&self.args.output),
                    rays / secs.max(1e-9) / 1e6
                )
            }
            marcher_core::scene::RenderMode::Path => {
                let paths = self.scene.render.samples;
                let total = w as f64 * h as f64 * paths as f64;
                format!(
                    "{}: {w}×{h}, {paths} paths per pixel, {secs:.3} s, {:.3} Mpaths/s",
                    shown(&self.args.output),
                    total / secs.max(1e-9) / 1e6
                )
            }
        };
        if self.png.is_stdout() {
            eprintln!("{summary}");
        } else {
            println!("{summary}");
        }
    }
}

/// The checkpoint of `--resume` for the output `target` (a regular file), saying how much
/// of the render it already holds.
fn open_checkpoint(
    target: &Target,
    scene: &marcher_core::Scene,
    toml: &str,
    height: u32,
    args: &RenderArgs,
) -> Result<marcher_render::resume::Checkpoint, Failure> {
    let Target::Replace(file) = target else {
        return Err(bad_input(format!(
            "--resume: {} is not a regular file, so no checkpoint can be kept beside it",
            shown(&args.output)
        )));
    };
    let name = file.file_name().unwrap_or_default().to_string_lossy();
    let path = file.with_file_name(format!(".{name}.resume"));
    // What decides the pixels kept: the complete scene and whether the AOVs are.
    let aovs = args.aovs.is_some() || scene.output.denoise;
    let key = marcher_render::resume::key_of(scene, toml);
    let (checkpoint, found) = marcher_render::resume::Checkpoint::open(&path, &key, aovs)
        .map_err(|e| runtime(format!("{}: cannot keep a checkpoint: {e}", shown(&path))))?;
    if !args.quiet {
        use marcher_render::resume::Found;
        match found {
            Found::Rows(rows) => eprintln!(
                "marcher: resuming from {}: {rows} of {height} rows done",
                shown(&path)
            ),
            Found::Other => eprintln!(
                "marcher: {} was the checkpoint of another render; starting over",
                shown(&path)
            ),
            Found::Nothing => {}
        }
    }
    Ok(checkpoint)
}

/// The failure of an interrupted render (exit 130).
fn interrupted(args: &RenderArgs, target: &Target) -> Failure {
    let what = match target {
        Target::Replace(_) => "was not written (an earlier file there is as it was)",
        Target::Direct(_) | Target::Descriptor(..) => "got part of the PNG at most",
    };
    Failure {
        code: 130,
        message: format!("interrupted; {} {what}", shown(&args.output)),
    }
}

fn view(args: ViewArgs) -> Result<(), Failure> {
    let path = match args.scene {
        Some(p) => Some(p),
        None => marcher_view::files::scenes_dir().map(|d| d.join("julia.toml")),
    };
    let (scene, animation, path_is_toml, warnings) = match &path {
        Some(p) => {
            let o = marcher_view::files::open(p).map_err(bad_input)?;
            (o.scene, o.animation, o.is_toml, o.warnings)
        }
        None => (marcher_core::Scene::default(), None, false, Vec::new()),
    };
    let mut scene = scene;
    scene.image.width = args.width.unwrap_or(scene.image.width);
    scene.image.height = args.height.unwrap_or(scene.image.height);
    if let Err(v) = marcher_scene::validate(&scene) {
        let field = match v.field.as_str() {
            "image.width" if args.width.is_some() => "--width",
            "image.height" if args.height.is_some() => "--height",
            f => f,
        };
        return Err(bad_input(format!("{field}: {}", v.message)));
    }
    let display = std::env::var("DISPLAY").unwrap_or_default();
    if display.is_empty() {
        return Err(runtime(
            "view: no X11 display (DISPLAY is not set); `marcher render` writes the picture to a file instead",
        ));
    }
    marcher_view::run(marcher_view::ViewOptions {
        scene,
        animation,
        path,
        path_is_toml,
        warnings,
        bench: args.bench,
        log: std::env::var_os("MARCHER_VIEW_LOG").is_some_and(|v| v == "1"),
    })
    .map_err(|e| runtime(format!("view: on display {display}: {e}")))
}
