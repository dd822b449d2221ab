//! Marcher's CPU engine: renders a [`Scene`] on a rayon pool into a [`Film`] (linear colour
//! plus optional AOVs), and encodes films as PNG (8/16-bit, sRGB or linear, the scene
//! embedded) and EXR (float32 colour, depth, normal, steps). Files are written under a
//! temporary name and renamed into place only once complete.
#![warn(missing_docs)]

mod compare;
pub mod denoise;
mod encode;
mod film;
mod handoff;
pub mod output;
pub mod resume;
pub mod setup;
mod simd;

pub use compare::{Comparison, Rgb8, compare};
pub use encode::{
    Streamed, display_u8, encode_u8, linear_to_srgb, png_bytes, stage_exr, stage_png,
    stage_png_while_rendering, write_bytes_atomically, write_exr, write_png,
    write_png_while_rendering,
};
pub use film::{Aovs, Film};
pub use output::WriteTimes;
pub use simd::LaneWidth;

use marcher_core::{Kernel, Scene};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Most pixels in one image: a budget checked before anything is allocated.
pub const MAX_PIXELS: u64 = 1 << 28;

/// Why a render did not produce a film.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The image would exceed the pixel budget.
    #[error(
        "a {width}×{height} image needs {need} of memory for its buffers; the limit is {MAX_PIXELS} pixels (about {limit})",
        need = human_bytes(*.bytes), limit = human_bytes(MAX_PIXELS * film::bytes_per_pixel(*.aovs))
    )]
    TooLarge {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
        /// Bytes the buffers would take.
        bytes: u64,
        /// Whether AOV buffers were asked for.
        aovs: bool,
    },
    /// The render was cancelled.
    #[error("the render was cancelled")]
    Cancelled,
    /// The region does not lie inside the image.
    #[error(
        "the region {}×{} at ({}, {}) does not fit in the {width}×{height} image",
        region.width, region.height, region.x, region.y
    )]
    BadRegion {
        /// The region asked for.
        region: Region,
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
    },
    /// The thread pool could not be built.
    #[error("could not start {} render threads: {message}", asked_threads(*.threads))]
    Threads {
        /// Threads asked for (0: rayon's default).
        threads: usize,
        /// The system's message.
        message: String,
    },
}

/// `threads` for a message: the count, or rayon's default for 0.
fn asked_threads(threads: usize) -> String {
    match threads {
        0 => "the default number of".to_string(),
        n => n.to_string(),
    }
}

/// Formats a byte count for people (`1.5 GiB`).
pub fn human_bytes(b: u64) -> String {
    let units = ["bytes", "KiB", "MiB", "GiB", "TiB", "PiB"];
    let mut v = b as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{b} bytes")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

/// How to run a render.
#[derive(Default, Clone, Copy)]
pub struct RenderOptions<'a> {
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Also keep depth, normal and step-count buffers.
    pub aovs: bool,
    /// Called from the workers with (rows done, rows in all) as bands of rows complete.
    pub progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
    /// Set to stop the render early; it then returns [`RenderError::Cancelled`].
    pub cancel: Option<&'a AtomicBool>,
    /// The packet width (see [`LaneWidth`]); every choice gives the same image.
    pub lanes: LaneWidth,
    /// Render only this rectangle of the scene's image (a tile); the film is the
    /// rectangle's size and its pixels are bitwise those of the whole image.
    pub region: Option<Region>,
    /// Take the bands this checkpoint holds from it instead of rendering them, and add
    /// every band rendered to it (see [`resume`]): the same pixels either way.
    pub checkpoint: Option<&'a resume::Checkpoint>,
    /// With the path tracer: trace only the paths `first..first + count` of each pixel (and
    /// give their mean), a batch of a progressive render; `None` traces the scene's
    /// `0..render.samples`.
    pub paths: Option<(u32, u32)>,
}

/// A rectangle of pixels of the scene's image, from its top-left corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// Refuses images beyond [`MAX_PIXELS`] before anything is allocated.
pub fn check_budget(width: u32, height: u32, aovs: bool) -> Result<(), RenderError> {
    let pixels = width as u64 * height as u64;
    if pixels > MAX_PIXELS {
        return Err(RenderError::TooLarge {
            width,
            height,
            bytes: pixels * film::bytes_per_pixel(aovs),
            aovs,
        });
    }
    Ok(())
}

/// Renders `scene` (validated by `marcher-scene`). Each pixel is a pure function of the
/// scene and its coordinates, so the film is the same for any thread count.
pub fn render(scene: &Scene, opts: &RenderOptions) -> Result<Film, RenderError> {
    render_inner(scene, opts, None, true)
        .map(|film| film.expect("the film is kept"))
        .map_err(|e| match e {
            StreamError::Render(e) => e,
            StreamError::Rows(e) => unreachable!("no row sink to fail: {e}"),
        })
}

/// Renders the instants of one frame's motion blur (`scenes`, in order) and averages
/// their films in linear light, summed in that order, so the film is the same on any
/// thread count. The AOVs, where asked for, are the middle instant's. One scene is
/// [`render`]'s film itself.
pub fn render_blurred(scenes: &[Scene], opts: &RenderOptions) -> Result<Film, RenderError> {
    let middle = scenes.len() / 2;
    let mut sum: Option<Film> = None;
    let mut aovs = None;
    for (i, scene) in scenes.iter().enumerate() {
        let one = RenderOptions {
            aovs: opts.aovs && i == middle,
            ..*opts
        };
        let mut film = render(scene, &one)?;
        if i == middle {
            aovs = film.aovs.take();
        }
        match &mut sum {
            None => sum = Some(film),
            Some(total) => {
                for (t, c) in total.color.iter_mut().zip(&film.color) {
                    for k in 0..3 {
                        t[k] += c[k];
                    }
                }
            }
        }
    }
    let mut film = sum.expect("a frame has at least one instant");
    if scenes.len() > 1 {
        let n = scenes.len() as f32;
        for c in &mut film.color {
            for k in c.iter_mut() {
                *k /= n;
            }
        }
    }
    film.aovs = aovs;
    Ok(film)
}

/// What receives a streaming render's rows: each row's linear colour, top to bottom.
pub type RowSink<'a> = dyn FnMut(&[[f32; 3]]) -> std::io::Result<()> + Send + 'a;

/// Why a streaming render stopped.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// The render itself failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The row sink failed; the render was stopped.
    #[error(transparent)]
    Rows(std::io::Error),
}

/// Renders like [`render`], and hands each row's colour to `rows`, top to bottom, as soon
/// as it and every row above it are done — so the rows can be encoded while the rest
/// renders (see [`write_png_while_rendering`]). `rows` runs on the render's workers, one
/// at a time (the one that finished the next band in order, or the one already writing),
/// while the others go on rendering. An error from `rows` stops the render and is
/// returned. `rows` must not wait on work in the render's own thread pool.
pub fn render_streaming(
    scene: &Scene,
    opts: &RenderOptions,
    rows: &mut RowSink<'_>,
) -> Result<Film, StreamError> {
    render_inner(scene, opts, Some(rows), true).map(|film| film.expect("the film is kept"))
}

/// [`render_streaming`] without keeping a film: each band of rows is rendered into a
/// buffer of its own, handed to `rows` and freed, so the image is never held whole (and
/// no memory the size of the image is faulted in). No AOVs are kept.
pub(crate) fn stream_rows(
    scene: &Scene,
    opts: &RenderOptions,
    rows: &mut RowSink<'_>,
) -> Result<(), StreamError> {
    render_inner(scene, opts, Some(rows), false).map(|_| ())
}

/// How many finished bands per render thread may wait for a streaming render's row sink
/// before the workers that finish more wait for it too (a sink slower than the render,
/// such as a slow disk, would otherwise hold the whole image in waiting bands).
const WAITING_BANDS_PER_THREAD: usize = 4;

/// Calls its function when dropped by a panic's unwinding (and not otherwise).
pub(crate) struct OnUnwind<F: Fn()>(pub(crate) F);

impl<F: Fn()> Drop for OnUnwind<F> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            (self.0)();
        }
    }
}

/// Runs one worker per thread of the current pool, each taking the next band from `queue`
/// until it is empty or `stopped`, rendering it with `work`, then handing it to `done`.
fn take_bands<B: Send>(
    queue: &std::sync::Mutex<std::vec::IntoIter<B>>,
    stopped: &(dyn Fn() -> bool + Sync),
    work: &(dyn Fn(&mut B) + Sync),
    done: &(dyn Fn(B) + Sync),
) {
    let next = || queue.lock().unwrap_or_else(|e| e.into_inner()).next();
    rayon::scope(|s| {
        for _ in 0..rayon::current_num_threads().max(1) {
            s.spawn(|_| {
                while let Some(mut b) = next().filter(|_| !stopped()) {
                    work(&mut b);
                    done(b);
                }
            });
        }
    });
}

/// The rectangle `opts` renders, checked against the image and the pixel budget.
pub(crate) fn checked_region(scene: &Scene, opts: &RenderOptions) -> Result<Region, RenderError> {
    let (w, h) = (scene.image.width, scene.image.height);
    let region = opts.region.unwrap_or(Region {
        x: 0,
        y: 0,
        width: w,
        height: h,
    });
    let fits = |start: u32, len: u32, all: u32| start.checked_add(len).is_some_and(|e| e <= all);
    if region.width == 0
        || region.height == 0
        || !fits(region.x, region.width, w)
        || !fits(region.y, region.height, h)
    {
        return Err(RenderError::BadRegion {
            region,
            width: w,
            height: h,
        });
    }
    check_budget(region.width, region.height, opts.aovs)?;
    Ok(region)
}

/// A rayon pool of `threads` threads, or `None` (use the current pool) for `None`: what
/// [`RenderOptions::threads`] asks for.
pub fn thread_pool(threads: Option<usize>) -> Result<Option<rayon::ThreadPool>, RenderError> {
    threads.map(pool_of).transpose()
}

/// A rayon pool of `threads` threads (0: rayon's default, every core or
/// `RAYON_NUM_THREADS`), for callers that run more than the render in it.
pub fn pool_of(threads: usize) -> Result<rayon::ThreadPool, RenderError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RenderError::Threads {
            threads,
            message: e.to_string(),
        })
}

/// Fills the rows of a band that starts at image row `y0`, pixels `xs`: from the
/// checkpoint where it holds them, else rendered (and then saved to the checkpoint, unless
/// a cancel cut the band short).
fn fill_band(
    kernel: &Kernel,
    opts: &RenderOptions,
    xs: (u32, u32),
    y0: u32,
    rows: &mut [film::Row<'_>],
    cancelled: &dyn Fn() -> bool,
) {
    let width = (xs.1 - xs.0) as usize;
    let restored = opts
        .checkpoint
        .and_then(|c| c.restore(y0, rows.len() as u32, width as u32));
    if let Some(values) = &restored {
        for (row, values) in rows.iter_mut().zip(values.chunks(width.max(1))) {
            row.set_run(0, values);
        }
        return;
    }
    // With a checkpoint the band's pixels are kept for it too.
    let mut kept = opts
        .checkpoint
        .map(|_| vec![marcher_core::PixelValue::default(); width * rows.len()]);
    simd::render_band(
        kernel,
        y0,
        rows.len() as u32,
        xs,
        opts.lanes,
        // A cancel is seen within the band, at its next tile or sample.
        opts.cancel,
        &mut |x, r, run| {
            rows[r].set_run(x, run);
            if let Some(k) = &mut kept {
                k[r * width + x..][..run.len()].copy_from_slice(run);
            }
        },
    );
    // A band cut short by a cancel is incomplete: it is not saved.
    if let (Some(c), Some(k)) = (opts.checkpoint, kept)
        && !cancelled()
    {
        c.save(y0, rows.len() as u32, &k);
    }
}

fn render_inner(
    scene: &Scene,
    opts: &RenderOptions,
    sink: Option<&mut RowSink<'_>>,
    keep_film: bool,
) -> Result<Option<Film>, StreamError> {
    let region = checked_region(scene, opts)?;
    let pool = thread_pool(opts.threads)?;
    let kernel = match opts.paths {
        None => Kernel::new(scene),
        Some((first, count)) => Kernel::new(scene).with_path_samples(first, count),
    };
    // Without a film (streaming only) each band gets a buffer of its own (`Band::owned`).
    let mut film = keep_film.then(|| Film::new(region.width, region.height, opts.aovs));
    let xs = (region.x, region.x + region.width);
    let rows_done = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let cancelled = || opts.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
    let stopped = || cancelled() || stop.load(Ordering::Relaxed);
    let total = region.height as usize;
    // Bands of rows start at multiples of the band height in the whole image, so a region's
    // rows are grouped as the whole image's are (each pixel is a function of its
    // coordinates alone either way, as lanes never mix).
    let band = simd::band_rows(opts.lanes);
    let len = |y: u32| band - (region.y + y) % band;
    let bands = match &mut film {
        Some(f) => f.bands(len),
        None => film::Band::owned(region.width, region.height, len),
    };
    // The workers take bands top to bottom from one queue, so bands finish nearly in
    // order and a row sink waits on few of them.
    let queue = std::sync::Mutex::new(bands.into_iter());
    let work = |b: &mut film::Band<'_>| {
        // A panic here (or in `progress`) stops the other workers at their band: the band
        // it leaves out would hold every later one back from the sink until the end.
        let _stop_on_panic = OnUnwind(|| stop.store(true, Ordering::Relaxed));
        let (y0, rows) = (region.y + b.y, b.len());
        b.with_rows(|rows| fill_band(&kernel, opts, xs, y0, rows, &cancelled));
        let done_rows = rows_done.fetch_add(rows, Ordering::Relaxed) + rows;
        if let Some(p) = opts.progress {
            p(done_rows, total);
        }
    };
    let in_pool = |f: &(dyn Fn() + Sync)| match &pool {
        None => f(),
        Some(p) => p.install(f),
    };
    let mut sink_error = None;
    match sink {
        None => in_pool(&|| take_bands(&queue, &stopped, &work, &|_| {})),
        Some(sink) => {
            // With a film the waiting bands are views of it, costing nothing, so none
            // waits for room (see `handoff`).
            let threads = pool
                .as_ref()
                .map_or_else(rayon::current_num_threads, |p| p.current_num_threads());
            let most_waiting = if keep_film {
                usize::MAX
            } else {
                WAITING_BANDS_PER_THREAD * threads.max(1)
            };
            let handoff = handoff::Handoff::new(sink, most_waiting, &stop);
            in_pool(&|| take_bands(&queue, &stopped, &work, &|b| handoff.deliver(b, &stopped)));
            sink_error = handoff.into_error();
        }
    }
    if cancelled() {
        return Err(RenderError::Cancelled.into());
    }
    if let Some(e) = sink_error {
        return Err(StreamError::Rows(e));
    }
    Ok(film)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::{Condvar, Mutex};
    use std::time::Duration;

    /// A 64×480 julia scene (120 bands of the widest packets), the band height, and the
    /// rows a 2-thread render holds at most while its sink is busy: the writer's band,
    /// `WAITING_BANDS_PER_THREAD` per thread waiting, and the other worker's in hand.
    fn tall_scene() -> (marcher_core::Scene, usize, usize) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/julia.toml");
        let mut s = marcher_scene::load(&path).unwrap();
        (s.image.width, s.image.height) = (64, 480);
        let band = simd::band_rows(LaneWidth::Auto) as usize;
        let most = (WAITING_BANDS_PER_THREAD * 2 + 2) * band;
        assert!(
            most + 2 * band < 480,
            "the image is too short to show the bound"
        );
        (s, band, most)
    }

    /// Options for a 2-thread render that reports its progress to `progress`.
    fn two_threads<'a>(progress: &'a (dyn Fn(usize, usize) + Sync)) -> RenderOptions<'a> {
        RenderOptions {
            threads: Some(2),
            progress: Some(progress),
            ..Default::default()
        }
    }

    /// Rows rendered so far, as the progress callback reports them, and a wait for more.
    struct Rendered {
        rows: Mutex<usize>,
        more: Condvar,
    }

    impl Rendered {
        fn new() -> Self {
            Rendered {
                rows: Mutex::new(0),
                more: Condvar::new(),
            }
        }

        fn progress(&self, rows: usize) {
            let mut r = self.rows.lock().unwrap();
            *r = rows.max(*r);
            self.more.notify_all();
        }

        fn now(&self) -> usize {
            *self.rows.lock().unwrap()
        }

        /// Waits until `enough` rows are rendered or `time` passes: (rows, timed out).
        fn wait(&self, enough: usize, time: Duration) -> (usize, bool) {
            let (r, t) = self
                .more
                .wait_timeout_while(self.rows.lock().unwrap(), time, |r| *r < enough)
                .unwrap();
            (*r, t.timed_out())
        }
    }

    /// While the row sink is busy the other workers go on rendering instead of waiting for
    /// it, but only so far: at most `WAITING_BANDS_PER_THREAD` bands per thread wait for
    /// it, beside the one each worker has in hand. Here the sink's first call holds on
    /// until the other worker has rendered two more bands, then watches it stop.
    #[test]
    fn a_slow_row_sink_holds_no_worker_until_bands_pile_up() {
        let (s, band, most) = tall_scene();
        let rendered = Rendered::new();
        let progress = |rows: usize, _| rendered.progress(rows);
        let opts = two_threads(&progress);
        let mut seen = None;
        let mut rows = 0;
        stream_rows(&s, &opts, &mut |_| {
            if seen.is_none() {
                // Rows rendered before the sink began (more than the bound only where the
                // first band's worker was held up while the other raced ahead unchecked).
                let before = rendered.now();
                let ahead = (before + 2 * band <= most)
                    .then(|| rendered.wait(before + 2 * band, Duration::from_secs(20)));
                let bound = most.max(before + band);
                let held = rendered.wait(bound + 1, Duration::from_millis(500));
                seen = Some((before, ahead, bound, held));
            }
            rows += 1;
            Ok(())
        })
        .unwrap();
        let (before, ahead, bound, (held, went_on)) = seen.unwrap();
        if let Some((ahead, blocked)) = ahead {
            assert!(
                !blocked,
                "the other worker waited for the sink: {ahead} rows rendered, {before} before it"
            );
        }
        assert!(
            went_on && held <= bound,
            "{held} rows rendered ahead of a busy sink, more than {bound}"
        );
        assert_eq!(rows, 480, "rows lost");
    }

    /// With a film kept, the waiting bands are views of it and cost nothing, so a slow sink
    /// holds no worker at all: the whole image renders while its first call waits.
    #[test]
    fn with_a_film_a_slow_row_sink_holds_no_worker() {
        let (s, _, _) = tall_scene();
        let rendered = Rendered::new();
        let progress = |rows: usize, _| rendered.progress(rows);
        let opts = two_threads(&progress);
        let mut first = None;
        render_streaming(&s, &opts, &mut |_| {
            first.get_or_insert_with(|| rendered.wait(480, Duration::from_secs(20)));
            Ok(())
        })
        .unwrap();
        assert_eq!(first, Some((480, false)), "workers waited for the sink");
    }

    /// A row sink that panics makes the render panic, rather than leave the workers that
    /// wait for room waiting for ever.
    #[test]
    fn a_panicking_row_sink_panics_the_render_instead_of_hanging_it() {
        let (s, band, most) = tall_scene();
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let rendered = Rendered::new();
            let progress = |rows: usize, _| rendered.progress(rows);
            let opts = two_threads(&progress);
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                stream_rows(&s, &opts, &mut |_| {
                    // Let the other worker fill the waiting bands first.
                    rendered.wait(most, Duration::from_secs(20));
                    panic!("the sink broke");
                })
            }));
            let _ = tx.send((outcome.is_err(), rendered.now()));
        });
        let (panicked, rows) = rx
            .recv_timeout(Duration::from_secs(60))
            .expect("the render hung after its sink panicked");
        assert!(panicked, "the sink's panic did not reach the caller");
        assert!(
            rows >= most - band,
            "the waiting bands were never full: {rows} rows"
        );
    }

    /// A panic while rendering a band (here in the progress callback) stops the other
    /// workers at their band instead of letting them render the rest of the image. The
    /// other worker waits until the panic has unwound out of the callback, then goes on
    /// slowly (1 ms a band), so it would render most of the image if nothing stopped it.
    #[test]
    fn a_panic_in_a_band_stops_the_other_workers() {
        let (s, band, _) = tall_scene();
        struct Unwound<'a>(&'a (Mutex<bool>, Condvar));
        impl Drop for Unwound<'_> {
            fn drop(&mut self) {
                *self.0.0.lock().unwrap_or_else(|e| e.into_inner()) = true;
                self.0.1.notify_all();
            }
        }
        let unwound = (Mutex::new(false), Condvar::new());
        let first = AtomicBool::new(true);
        let after = AtomicUsize::new(0);
        let progress = |_, _| {
            if first.swap(false, Ordering::Relaxed) {
                let _unwound = Unwound(&unwound);
                panic!("a band broke");
            }
            let flag = unwound.0.lock().unwrap_or_else(|e| e.into_inner());
            drop(
                unwound
                    .1
                    .wait_timeout_while(flag, Duration::from_secs(20), |u| !*u)
                    .unwrap_or_else(|e| e.into_inner()),
            );
            after.fetch_add(1, Ordering::Relaxed);
            std::thread::sleep(Duration::from_millis(1));
        };
        let opts = two_threads(&progress);
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            stream_rows(&s, &opts, &mut |_| Ok(()))
        }));
        assert!(outcome.is_err(), "the panic did not reach the caller");
        let (after, bands) = (after.into_inner(), 480 / band);
        assert!(
            after <= bands / 4,
            "{after} of {bands} bands rendered after the panic"
        );
    }

    /// A render cancelled from its row sink writes no band after the one being written,
    /// even with bands waiting.
    #[test]
    fn a_cancel_stops_the_writer_at_its_band() {
        let (s, band, _) = tall_scene();
        let rendered = Rendered::new();
        let progress = |rows: usize, _| rendered.progress(rows);
        let cancel = AtomicBool::new(false);
        let opts = RenderOptions {
            cancel: Some(&cancel),
            ..two_threads(&progress)
        };
        let mut rows = 0;
        let mut waiting = 0;
        let e = stream_rows(&s, &opts, &mut |_| {
            if rows == 0 {
                // Less this band and the other worker's, reported but maybe not yet waiting.
                waiting = rendered.wait(5 * band, Duration::from_secs(20)).0 / band - 2;
                cancel.store(true, Ordering::Relaxed);
            }
            rows += 1;
            Ok(())
        })
        .unwrap_err();
        assert!(
            matches!(e, StreamError::Render(RenderError::Cancelled)),
            "{e}"
        );
        assert!(waiting >= 3, "only {waiting} bands were waiting");
        assert_eq!(rows, band, "rows written after the cancel");
    }

    /// A pool that could not start names the count asked for, or rayon's default for 0.
    #[test]
    fn a_thread_pool_failure_names_the_threads_asked_for() {
        let e = |threads| {
            RenderError::Threads {
                threads,
                message: "no".into(),
            }
            .to_string()
        };
        assert_eq!(e(3), "could not start 3 render threads: no");
        assert_eq!(
            e(0),
            "could not start the default number of render threads: no"
        );
    }
}
