//! Progressive preview on a worker thread: every request is rendered by the engine
//! (`marcher_render::render`) as a series of passes — coarse, full resolution, then
//! antialiased — each shown as soon as it is done. A new request cancels the pass in
//! flight, except the coarse pass of the previous request while it is young: that pass is
//! short by construction and finishing it is what keeps the image moving while the camera
//! does.

use marcher_core::Scene;
use marcher_core::scene::RenderMode;
use marcher_render::{RenderError, RenderOptions};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Time the coarse pass should take; its downscale factor is picked to fit it.
pub const COARSE_BUDGET: Duration = Duration::from_millis(30);

/// A coarse pass running longer than this is cancelled by a new request like any other.
pub const COARSE_GRACE: Duration = Duration::from_millis(150);

/// Downscale factors the coarse pass may use.
pub const COARSE_SCALES: [u32; 9] = [2, 3, 4, 6, 8, 12, 16, 24, 32];

/// Downscale of the very first coarse pass, before anything has been measured.
pub const FIRST_SCALE: u32 = 8;

/// What to render: the scene at a display size, refined up to `max_samples`×`max_samples`.
#[derive(Clone, Debug)]
pub struct Request {
    /// The scene (its image size is replaced by the display size).
    pub scene: Scene,
    /// Display width in pixels.
    pub width: u32,
    /// Display height in pixels.
    pub height: u32,
    /// N of the last, N×N-sampled pass.
    pub max_samples: u32,
}

/// One pass of a request.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pass {
    /// Downscale factor (1 = full resolution).
    pub scale: u32,
    /// N for N×N samples per pixel.
    pub samples: u32,
    /// With the path tracer, the batch of paths this pass traces, (first, count): its frame
    /// shows the mean of every path from 0 to first + count, accumulated over the passes.
    pub paths: Option<(u32, u32)>,
}

impl Pass {
    /// Samples per pixel of the frame: N×N, or the paths accumulated.
    pub fn per_pixel(&self) -> u32 {
        match self.paths {
            None => self.samples * self.samples,
            Some((first, count)) => first + count,
        }
    }

    /// The film size of this pass for a display of `width`×`height`.
    pub fn size(&self, width: u32, height: u32) -> (u32, u32) {
        (
            width.div_ceil(self.scale).max(1),
            height.div_ceil(self.scale).max(1),
        )
    }
}

/// The passes of a request: a coarse pass at `coarse_scale` (none when that is 1), full
/// resolution, then 2×2 … `max_samples`×`max_samples` samples.
pub fn plan(coarse_scale: u32, max_samples: u32) -> Vec<Pass> {
    let mut passes = Vec::new();
    if coarse_scale > 1 {
        passes.push(Pass {
            scale: coarse_scale,
            samples: 1,
            paths: None,
        });
    }
    for samples in 1..=max_samples.max(1) {
        passes.push(Pass {
            scale: 1,
            samples,
            paths: None,
        });
    }
    passes
}

/// The passes of a path-traced request: a coarse pass of one path per pixel at
/// `coarse_scale` (none when that is 1), then batches of paths at full resolution, each as
/// many as all before it (1, 1, 2, 4, …), until `total` paths per pixel are accumulated, so
/// the picture keeps sharpening while nothing changes and each batch costs what the picture
/// already did.
pub fn plan_paths(coarse_scale: u32, total: u32) -> Vec<Pass> {
    let mut passes = Vec::new();
    if coarse_scale > 1 {
        passes.push(Pass {
            scale: coarse_scale,
            samples: 1,
            paths: Some((0, 1)),
        });
    }
    let total = total.max(1);
    let mut done = 0;
    while done < total {
        let count = done.max(1).min(total - done);
        passes.push(Pass {
            scale: 1,
            samples: 1,
            paths: Some((done, count)),
        });
        done += count;
    }
    passes
}

/// The smallest downscale whose pass is expected to fit [`COARSE_BUDGET`], given the
/// measured cost of one ray (`None` before any measurement).
pub fn coarse_scale(seconds_per_ray: Option<f64>, width: u32, height: u32) -> u32 {
    let Some(cost) = seconds_per_ray else {
        return FIRST_SCALE;
    };
    let budget = COARSE_BUDGET.as_secs_f64();
    COARSE_SCALES
        .into_iter()
        .find(|&s| {
            let (w, h) = Pass {
                scale: s,
                samples: 1,
                paths: None,
            }
            .size(width, height);
            cost * w as f64 * h as f64 <= budget
        })
        .unwrap_or(*COARSE_SCALES.last().expect("not empty"))
}

/// A finished pass, ready to show.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The request it belongs to (increasing).
    pub request: u64,
    /// Its pass.
    pub pass: Pass,
    /// Its index in the request's plan, and the plan's length.
    pub index: usize,
    /// Passes in the request's plan.
    pub passes: usize,
    /// Film size.
    pub width: u32,
    /// Film size.
    pub height: u32,
    /// RGBA bytes, row-major from the top, encoded as the scene's PNG would be.
    pub rgba: Vec<u8>,
    /// Distance along each pixel's ray to the surface; +∞ where it missed.
    pub depth: Vec<f32>,
    /// Time the engine took for this pass.
    pub render_time: Duration,
    /// The GPU that rendered it (its name); `None` for the CPU.
    pub device: Option<String>,
    /// Time from the request to this pass being ready.
    pub latency: Duration,
}

impl Frame {
    /// Whether this is the last pass of its request.
    pub fn is_last(&self) -> bool {
        self.index + 1 == self.passes
    }

    /// The depth at a point of the displayed image, given as fractions (0..1) of its width
    /// and height; `None` outside or where the ray missed.
    pub fn depth_at(&self, fx: f32, fy: f32) -> Option<f32> {
        if !(0.0..1.0).contains(&fx)
            || !(0.0..1.0).contains(&fy)
            || self.depth.len() != self.width as usize * self.height as usize
        {
            return None;
        }
        let x = ((fx * self.width as f32) as u32).min(self.width - 1);
        let y = ((fy * self.height as f32) as u32).min(self.height - 1);
        let d = self.depth[(y * self.width + x) as usize];
        d.is_finite().then_some(d)
    }
}

/// Turns a film into the frame's bytes, as the scene's 8-bit PNG would hold them.
fn frame_bytes(film: &marcher_render::Film, scene: &Scene) -> Vec<u8> {
    let transfer = scene.output.transfer();
    let mut rgba = Vec::with_capacity(film.color.len() * 4);
    for c in &film.color {
        rgba.extend_from_slice(&[
            marcher_render::display_u8(c[0], transfer),
            marcher_render::display_u8(c[1], transfer),
            marcher_render::display_u8(c[2], transfer),
            255,
        ]);
    }
    rgba
}

/// Folds a batch of `count` paths from path `first` (their mean in `film`) into the mean of
/// the paths before it (`mean`, restarted when `first` is 0), and leaves the mean of them
/// all in both.
fn accumulate(mean: &mut Vec<[f32; 3]>, film: &mut marcher_render::Film, first: u32, count: u32) {
    if first == 0 || mean.len() != film.color.len() {
        mean.clone_from(&film.color);
        return;
    }
    let (old, new) = (first as f32, count as f32);
    let total = old + new;
    for (m, c) in mean.iter_mut().zip(film.color.iter_mut()) {
        for i in 0..3 {
            m[i] = (m[i] * old + c[i] * new) / total;
        }
        *c = *m;
    }
}

struct Running {
    request: u64,
    first_pass: bool,
    started: Instant,
    cancel: Arc<AtomicBool>,
}

#[derive(Default)]
struct State {
    next_id: u64,
    pending: Option<(u64, Request, Instant)>,
    running: Option<Running>,
    latest: Option<Frame>,
    error: Option<String>,
    seconds_per_ray: Option<f64>,
    quit: bool,
}

struct Shared {
    state: Mutex<State>,
    wake: Condvar,
    rows_done: AtomicUsize,
    rows_total: AtomicUsize,
    notify: Box<dyn Fn() + Send + Sync>,
}

/// Where the worker renders: on the GPU opened (lazily, on the worker, so the window opens
/// at once) where the scene's features are all on it, else on the CPU.
enum Device {
    /// A hardware GPU where one is found.
    Auto,
    /// This GPU (the tests' lavapipe), opened already.
    Given(Box<marcher_gpu::Gpu>),
    /// The CPU only.
    Cpu,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        // A panic on the worker would poison the lock; the state stays usable.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// The preview renderer: owns the worker thread, which ends when this is dropped.
pub struct Previewer {
    shared: Arc<Shared>,
    worker: Option<JoinHandle<()>>,
}

impl Previewer {
    /// Starts the worker, rendering on a hardware GPU where one is found and renders the
    /// scene, else on the CPU; `notify` is called (from the worker) whenever a frame is
    /// ready.
    pub fn new(notify: impl Fn() + Send + Sync + 'static) -> Self {
        Self::start(notify, Device::Auto)
    }

    /// [`new`](Self::new) on the CPU only.
    pub fn cpu(notify: impl Fn() + Send + Sync + 'static) -> Self {
        Self::start(notify, Device::Cpu)
    }

    /// [`new`](Self::new) on `gpu` (where it renders the scene).
    pub fn on(gpu: marcher_gpu::Gpu, notify: impl Fn() + Send + Sync + 'static) -> Self {
        Self::start(notify, Device::Given(Box::new(gpu)))
    }

    fn start(notify: impl Fn() + Send + Sync + 'static, device: Device) -> Self {
        let shared = Arc::new(Shared {
            state: Mutex::new(State::default()),
            wake: Condvar::new(),
            rows_done: AtomicUsize::new(0),
            rows_total: AtomicUsize::new(0),
            notify: Box::new(notify),
        });
        let worker = {
            let shared = shared.clone();
            std::thread::Builder::new()
                .name("marcher-preview".into())
                .spawn(move || {
                    let gpu = match device {
                        Device::Auto => marcher_gpu::Gpu::new(true).ok(),
                        Device::Given(gpu) => Some(*gpu),
                        Device::Cpu => None,
                    };
                    work(&shared, gpu.as_ref())
                })
                .expect("the preview thread starts")
        };
        Previewer {
            shared,
            worker: Some(worker),
        }
    }

    /// Asks for a new picture; returns the request's id. The pass in flight is cancelled
    /// (see [`Previewer::tick`]).
    pub fn submit(&self, request: Request) -> u64 {
        let mut st = self.shared.lock();
        st.next_id += 1;
        let id = st.next_id;
        st.pending = Some((id, request, Instant::now()));
        Self::cancel_if_due(&st);
        drop(st);
        self.shared.wake.notify_all();
        id
    }

    fn cancel_if_due(st: &State) {
        if st.pending.is_none() {
            return;
        }
        if let Some(r) = &st.running
            && (!r.first_pass || r.started.elapsed() > COARSE_GRACE)
        {
            r.cancel.store(true, Ordering::Relaxed);
        }
    }

    /// Cancels a young coarse pass that has outlived [`COARSE_GRACE`] while a newer request
    /// waits; call it every frame while [`Previewer::busy`].
    pub fn tick(&self) {
        Self::cancel_if_due(&self.shared.lock());
    }

    /// Takes the newest finished frame, if there is one not taken yet.
    pub fn take_frame(&self) -> Option<Frame> {
        self.shared.lock().latest.take()
    }

    /// Takes the message of a render that failed, if any.
    pub fn take_error(&self) -> Option<String> {
        self.shared.lock().error.take()
    }

    /// Whether a request is waiting or being rendered.
    pub fn busy(&self) -> bool {
        let st = self.shared.lock();
        st.pending.is_some() || st.running.is_some()
    }

    /// The request being rendered (if any) and the share of the pass in flight done.
    pub fn progress(&self) -> Option<(u64, f32)> {
        let st = self.shared.lock();
        let r = st.running.as_ref()?;
        let total = self.shared.rows_total.load(Ordering::Relaxed).max(1);
        let done = self.shared.rows_done.load(Ordering::Relaxed);
        Some((r.request, done as f32 / total as f32))
    }
}

impl Drop for Previewer {
    fn drop(&mut self) {
        {
            let mut st = self.shared.lock();
            st.quit = true;
            if let Some(r) = &st.running {
                r.cancel.store(true, Ordering::Relaxed);
            }
        }
        self.shared.wake.notify_all();
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

/// The film of one pass: on `gpu` where it renders the scene (the path tracer's passes stay
/// on the CPU), else on the CPU; with the GPU's name where it rendered.
fn render_pass(
    gpu: Option<&marcher_gpu::Gpu>,
    scene: &Scene,
    opts: &RenderOptions,
) -> Result<(marcher_render::Film, Option<String>), PassError> {
    if let Some(gpu) = gpu.filter(|_| opts.paths.is_none() && marcher_gpu::supports(scene).is_ok())
    {
        return match gpu.render(scene, opts.aovs, opts.progress, opts.cancel) {
            Ok(film) => Ok((film, Some(gpu.name()))),
            Err(marcher_gpu::GpuError::Cancelled) => Err(PassError::Cancelled),
            Err(e) => Err(PassError::Failed(e.to_string())),
        };
    }
    match marcher_render::render(scene, opts) {
        Ok(film) => Ok((film, None)),
        Err(RenderError::Cancelled) => Err(PassError::Cancelled),
        Err(e) => Err(PassError::Failed(e.to_string())),
    }
}

/// Why a pass gave no film.
enum PassError {
    Cancelled,
    Failed(String),
}

fn work(shared: &Shared, gpu: Option<&marcher_gpu::Gpu>) {
    loop {
        let (id, request, asked) = {
            let mut st = shared.lock();
            loop {
                if st.quit {
                    return;
                }
                if let Some(p) = st.pending.take() {
                    break p;
                }
                st = shared.wake.wait(st).unwrap_or_else(|e| e.into_inner());
            }
        };
        let (w, h) = (request.width.max(1), request.height.max(1));
        let scale = coarse_scale(shared.lock().seconds_per_ray, w, h);
        let mut scene = request.scene;
        let passes = match scene.render.mode {
            RenderMode::Direct => plan(scale, request.max_samples),
            RenderMode::Path => plan_paths(scale, scene.render.samples),
        };
        // The path tracer's mean so far, at full resolution.
        let mut accumulated: Vec<[f32; 3]> = Vec::new();
        for (index, &pass) in passes.iter().enumerate() {
            let cancel = Arc::new(AtomicBool::new(false));
            {
                let mut st = shared.lock();
                if st.quit || (index > 0 && st.pending.is_some()) {
                    st.running = None;
                    break;
                }
                st.running = Some(Running {
                    request: id,
                    first_pass: index == 0,
                    started: Instant::now(),
                    cancel: cancel.clone(),
                });
            }
            let (fw, fh) = pass.size(w, h);
            scene.image.width = fw;
            scene.image.height = fh;
            scene.image.samples = pass.samples;
            shared.rows_done.store(0, Ordering::Relaxed);
            shared.rows_total.store(fh as usize, Ordering::Relaxed);
            let progress = |done: usize, _: usize| {
                shared.rows_done.fetch_max(done, Ordering::Relaxed);
            };
            let started = Instant::now();
            let result = render_pass(
                gpu,
                &scene,
                &RenderOptions {
                    aovs: true,
                    cancel: Some(&cancel),
                    progress: Some(&progress),
                    paths: pass.paths,
                    ..RenderOptions::default()
                },
            );
            let render_time = started.elapsed();
            let mut st = shared.lock();
            st.running = None;
            match result {
                Ok((mut film, device)) => {
                    let per_pixel = match pass.paths {
                        None => pass.samples * pass.samples,
                        Some((_, count)) => count,
                    };
                    let rays = fw as f64 * fh as f64 * per_pixel as f64;
                    st.seconds_per_ray = Some(render_time.as_secs_f64() / rays.max(1.0));
                    if let Some((first, count)) = pass.paths.filter(|_| pass.scale == 1) {
                        accumulate(&mut accumulated, &mut film, first, count);
                    }
                    let rgba = frame_bytes(&film, &scene);
                    let depth = film.aovs.map(|a| a.depth).unwrap_or_default();
                    st.latest = Some(Frame {
                        request: id,
                        pass,
                        index,
                        passes: passes.len(),
                        width: fw,
                        height: fh,
                        rgba,
                        depth,
                        render_time,
                        device,
                        latency: asked.elapsed(),
                    });
                    drop(st);
                    (shared.notify)();
                }
                Err(PassError::Cancelled) => break,
                Err(PassError::Failed(e)) => {
                    st.error = Some(e);
                    drop(st);
                    (shared.notify)();
                    break;
                }
            }
        }
        shared.lock().running = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc;

    fn small_scene() -> Scene {
        let mut s = Scene::default();
        s.march.max_steps = 128;
        s
    }

    fn request(scene: Scene, max_samples: u32) -> Request {
        Request {
            scene,
            width: 96,
            height: 72,
            max_samples,
        }
    }

    /// Waits for frames until the last pass of request `id`, returning all of them.
    fn frames_until_last(p: &Previewer, rx: &mpsc::Receiver<()>, id: u64) -> Vec<Frame> {
        let mut frames = Vec::new();
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            while let Some(f) = p.take_frame() {
                let last = f.request == id && f.is_last();
                frames.push(f);
                if last {
                    return frames;
                }
            }
            assert!(p.take_error().is_none());
            let left = deadline.saturating_duration_since(Instant::now());
            assert!(!left.is_zero(), "no final frame within a minute");
            let _ = rx.recv_timeout(left.min(Duration::from_millis(200)));
        }
    }

    #[test]
    fn the_plan_goes_coarse_then_full_then_antialiased() {
        let p = plan(4, 3);
        assert_eq!(
            p,
            [
                Pass {
                    scale: 4,
                    samples: 1,
                    paths: None
                },
                Pass {
                    scale: 1,
                    samples: 1,
                    paths: None
                },
                Pass {
                    scale: 1,
                    samples: 2,
                    paths: None
                },
                Pass {
                    scale: 1,
                    samples: 3,
                    paths: None
                },
            ]
        );
        assert_eq!(
            plan(1, 1),
            [Pass {
                scale: 1,
                samples: 1,
                paths: None
            }]
        );
        assert_eq!(
            Pass {
                scale: 3,
                samples: 1,
                paths: None
            }
            .size(640, 480),
            (214, 160)
        );
        assert_eq!(
            Pass {
                scale: 32,
                samples: 1,
                paths: None
            }
            .size(5, 5),
            (1, 1)
        );
    }

    #[test]
    fn the_path_plan_doubles_its_batches_up_to_the_scenes_paths_and_accumulates_their_mean() {
        let batches: Vec<_> = plan_paths(4, 10)
            .iter()
            .map(|p| (p.scale, p.paths))
            .collect();
        assert_eq!(
            batches,
            [
                (4, Some((0, 1))),
                (1, Some((0, 1))),
                (1, Some((1, 1))),
                (1, Some((2, 2))),
                (1, Some((4, 4))),
                (1, Some((8, 2))),
            ]
        );
        assert_eq!(plan_paths(1, 10).last().unwrap().per_pixel(), 10);
        // The running mean over batches is the mean of the paths: the batch of paths 0..1
        // was 1, the batch 1..4 averaged 3, so the four average 2.5.
        let film = |v: f32| marcher_render::Film {
            width: 1,
            height: 1,
            color: vec![[v; 3]],
            aovs: None,
        };
        let mut mean = Vec::new();
        let mut f = film(1.0);
        accumulate(&mut mean, &mut f, 0, 1);
        let mut f = film(3.0);
        accumulate(&mut mean, &mut f, 1, 3);
        assert_eq!((mean[0][0], f.color[0][0]), (2.5, 2.5));
    }

    #[test]
    fn a_path_traced_request_ends_with_the_engines_image_of_all_its_paths() {
        let (tx, rx) = mpsc::channel();
        let p = Previewer::cpu(move || {
            let _ = tx.send(());
        });
        let mut scene = small_scene();
        scene.render.mode = RenderMode::Path;
        scene.render.samples = 4;
        scene.render.bounces = 2;
        let id = p.submit(request(scene.clone(), 1));
        let frames = frames_until_last(&p, &rx, id);
        let last = frames.last().unwrap();
        assert_eq!(last.pass.per_pixel(), 4);
        // The batches 0..1, 1..2 and 2..4 accumulated are the four paths' mean, up to the
        // rounding of the running mean.
        (scene.image.width, scene.image.height) = (96, 72);
        let whole = marcher_render::render(&scene, &RenderOptions::default()).unwrap();
        let bytes = frame_bytes(&whole, &scene);
        let off = last
            .rgba
            .iter()
            .zip(&bytes)
            .filter(|(a, b)| a.abs_diff(**b) > 1)
            .count();
        assert_eq!(off, 0, "pixels off by more than one level");
    }

    /// On a GPU (any adapter: lavapipe in CI) every pass says so, and the last looks like
    /// the CPU engine's image of the scene.
    #[test]
    fn on_a_gpu_the_passes_say_so_and_end_with_the_cpus_picture() {
        let gpu = marcher_gpu::Gpu::new(false).expect("a GPU adapter (lavapipe in CI)");
        let name = gpu.name();
        let (tx, rx) = mpsc::channel();
        let p = Previewer::on(gpu, move || {
            let _ = tx.send(());
        });
        let mut scene = small_scene();
        let id = p.submit(request(scene.clone(), 1));
        let frames = frames_until_last(&p, &rx, id);
        assert!(
            frames
                .iter()
                .all(|f| f.device.as_deref() == Some(name.as_str()))
        );
        let last = frames.last().unwrap();
        (scene.image.width, scene.image.height, scene.image.samples) = (96, 72, 1);
        let cpu = frame_bytes(
            &marcher_render::render(&scene, &RenderOptions::default()).unwrap(),
            &scene,
        );
        let off = last
            .rgba
            .iter()
            .zip(&cpu)
            .filter(|(a, b)| a.abs_diff(**b) > 2)
            .count();
        assert!(
            off * 500 <= cpu.len(),
            "{off} of {} bytes differ by more than 2",
            cpu.len()
        );
    }

    #[test]
    fn the_coarse_scale_fits_the_budget() {
        assert_eq!(coarse_scale(None, 640, 480), FIRST_SCALE);
        // 1 µs a ray: 640×480 / 3² ≈ 34 000 rays = 34 ms is over, / 4² = 19 ms fits.
        assert_eq!(coarse_scale(Some(1e-6), 640, 480), 4);
        assert_eq!(coarse_scale(Some(1e-9), 640, 480), 2);
        assert_eq!(coarse_scale(Some(1.0), 640, 480), 32);
    }

    #[test]
    fn passes_arrive_in_order_and_the_last_is_the_engines_image() {
        let (tx, rx) = mpsc::channel();
        let p = Previewer::cpu(move || {
            let _ = tx.send(());
        });
        let scene = small_scene();
        let id = p.submit(request(scene.clone(), 2));
        let frames = frames_until_last(&p, &rx, id);
        // Frames may be overtaken by later ones before they are taken, but never reorder.
        assert!(frames.windows(2).all(|w| w[0].index < w[1].index));
        let last = frames.last().unwrap();
        assert_eq!((last.width, last.height, last.pass.samples), (96, 72, 2));
        let mut full = scene;
        full.image.width = 96;
        full.image.height = 72;
        full.image.samples = 2;
        let film = marcher_render::render(&full, &RenderOptions::default()).unwrap();
        assert_eq!(
            last.rgba,
            frame_bytes(&film, &full),
            "not the engine's picture"
        );
        assert!(last.depth.iter().any(|d| d.is_finite()), "depth of hits");
        assert!(
            last.depth_at(0.5, 0.5).is_some(),
            "the Julia set is in the middle"
        );
        assert!(last.depth_at(0.01, 0.01).is_none(), "the corner misses");
        assert!(last.depth_at(1.5, 0.5).is_none());
    }

    #[test]
    fn a_new_request_supersedes_the_old_one() {
        let (tx, rx) = mpsc::channel();
        let p = Previewer::cpu(move || {
            let _ = tx.send(());
        });
        // A slow first request (many samples), then at once a different one.
        let first = p.submit(request(small_scene(), 8));
        let mut other = small_scene();
        other.camera.eye = [0.0, 2.0, 2.0];
        let second = p.submit(request(other, 1));
        let frames = frames_until_last(&p, &rx, second);
        assert!(second > first);
        let last = frames.last().unwrap();
        assert_eq!(last.request, second);
        assert!(
            frames.iter().all(|f| f.request == second || f.index == 0),
            "only the young coarse pass of the old request may finish"
        );
        assert!(!p.busy() || p.progress().is_none_or(|(r, _)| r == second));
    }

    #[test]
    fn dropping_the_previewer_stops_a_long_render_promptly() {
        let p = Previewer::cpu(|| {});
        let mut scene = small_scene();
        scene.image.samples = 1;
        p.submit(Request {
            scene,
            width: 1200,
            height: 900,
            max_samples: 16,
        });
        std::thread::sleep(Duration::from_millis(50));
        let t = Instant::now();
        drop(p);
        assert!(
            t.elapsed() < Duration::from_secs(5),
            "took {:?}",
            t.elapsed()
        );
    }
}
