//! The native half of the `marcher` Python package (`marcher._marcher`): scenes, rendering
//! into numpy arrays, PNG output and the formula list, all over the same engine as the
//! `marcher` command. No rendering logic lives here: it converts, releases the GIL, and
//! calls `marcher-scene` and `marcher-render`.

mod mesh;

use marcher_core::Scene as CoreScene;
use marcher_core::fractal::DeKind;
use marcher_core::fractal::hybrid::steps::{STEPS, Step};
use marcher_core::params::{ParamKind, ParamValue};
use marcher_core::{FORMULAS, Fractal};
use marcher_render::{Film, Region, RenderError, RenderOptions};
use marcher_scene::animation::Timeline;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

pyo3::create_exception!(
    marcher,
    SceneError,
    PyValueError,
    "A scene that could not be read or is not valid; the message names the file, line and field."
);

/// Widest preview `Scene._repr_png_` renders.
const PREVIEW_WIDTH: u32 = 640;

/// The name dict-built scenes go by in messages.
const DICT_NAME: &str = "scene dict";

fn scene_error(e: marcher_scene::SceneError) -> PyErr {
    SceneError::new_err(e.to_string())
}

/// A Marcher scene: the fractal, camera, lights, colouring and image settings, and its
/// animation where it has one.
#[pyclass(name = "Scene", module = "marcher", frozen, eq)]
#[derive(Clone)]
struct PyScene {
    /// The scene as written.
    inner: CoreScene,
    /// Its `[animation]`, made ready.
    timeline: Option<Arc<Timeline>>,
}

impl PartialEq for PyScene {
    fn eq(&self, other: &Self) -> bool {
        self.inner == other.inner
            && self.timeline.as_ref().map(|t| t.animation())
                == other.timeline.as_ref().map(|t| t.animation())
    }
}

impl PyScene {
    fn still(inner: CoreScene) -> Self {
        PyScene {
            inner,
            timeline: None,
        }
    }

    /// The scene to render where no frame is named: frame 0 of an animation (as `marcher
    /// render` renders it), else the scene itself.
    fn drawn(&self) -> PyResult<CoreScene> {
        match &self.timeline {
            None => Ok(self.inner.clone()),
            Some(t) => t.scene_at(0.0).map_err(violation),
        }
    }

    /// The timeline, or an error naming `what` needs one.
    fn timeline(&self, what: &str) -> PyResult<&Timeline> {
        self.timeline.as_deref().ok_or_else(|| {
            SceneError::new_err(format!(
                "{what}: the scene has no [animation], so it has no frames"
            ))
        })
    }

    /// Frame `n`, checked against the animation's length.
    fn frame_number(&self, n: i64, what: &str) -> PyResult<u32> {
        let t = self.timeline(what)?;
        match u32::try_from(n) {
            Ok(n) if n < t.frames() => Ok(n),
            _ => Err(PyValueError::new_err(format!(
                "{what}: the animation has {} frames (0 to {}), so it has no frame {n}",
                t.frames(),
                t.frames() - 1
            ))),
        }
    }
}

fn violation(v: marcher_scene::Violation) -> PyErr {
    SceneError::new_err(format!("{}: {}", v.field, v.message))
}

#[pymethods]
impl PyScene {
    /// Reads a scene file: TOML, a PNG rendered by Marcher, or the seed's configuration
    /// and scene files. The seed files' warnings become Python warnings.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let loaded = py
            .detach(|| marcher_scene::load_with_notes(&path))
            .map_err(scene_error)?;
        let category = py.get_type::<PyUserWarning>();
        for w in &loaded.warnings {
            let msg = std::ffi::CString::new(w.to_string()).unwrap_or_default();
            PyErr::warn(py, &category, &msg, 1)?;
        }
        Ok(PyScene {
            inner: loaded.scene,
            timeline: loaded.timeline.map(Arc::new),
        })
    }

    /// Parses scene TOML; `name` stands for the text in error messages. Relative texture
    /// paths are read from the current folder.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn from_toml(text: &str, name: &str) -> PyResult<Self> {
        marcher_scene::parse_animated(text, name, None)
            .map(|(inner, timeline)| PyScene {
                inner,
                timeline: timeline.map(Arc::new),
            })
            .map_err(scene_error)
    }

    /// Builds a scene from a dict with the same schema as the TOML files (every key
    /// optional; `None` values are left out).
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let table = dict_to_table(d, "")?;
        let text = toml::to_string(&table)
            .map_err(|e| SceneError::new_err(format!("{DICT_NAME}: {e}")))?;
        marcher_scene::parse_animated(&text, DICT_NAME, None)
            .map(|(inner, timeline)| PyScene {
                inner,
                timeline: timeline.map(Arc::new),
            })
            .map_err(|e| match e {
                // Line and column of generated text mean nothing to the dict's author.
                marcher_scene::SceneError::Invalid { field, message, .. } => {
                    SceneError::new_err(match field {
                        Some(f) => format!("{DICT_NAME}: {f}: {message}"),
                        None => format!("{DICT_NAME}: {message}"),
                    })
                }
                e => scene_error(e),
            })
    }

    /// The complete scene as TOML (every field written); `from_toml` reads it back to an
    /// equal scene.
    fn to_toml(&self) -> String {
        marcher_scene::animation::with_animation(
            marcher_scene::to_toml_string(&self.inner),
            self.timeline.as_ref().map(|t| t.animation()),
        )
    }

    /// The complete scene as a dict of the TOML schema; `from_dict` reads it back to an
    /// equal scene.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let text = self.to_toml();
        let table: toml::Table = text
            .parse()
            .map_err(|e| PyRuntimeError::new_err(format!("scene TOML did not parse: {e}")))?;
        // Through serde: the TOML table's strings, numbers, booleans, arrays and tables
        // become Python's (the scene schema has no dates).
        pythonize::pythonize(py, &table)
            .map_err(|e| PyRuntimeError::new_err(format!("scene as a dict: {e}")))?
            .cast_into::<PyDict>()
            .map_err(|e| PyRuntimeError::new_err(format!("scene as a dict: {e}")))
    }

    /// Writes the scene as TOML, atomically.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let text = self.to_toml();
        py.detach(|| marcher_render::write_bytes_atomically(&path, text.as_bytes()))
            .map_err(|e| {
                pyo3::exceptions::PyOSError::new_err(format!(
                    "{}: cannot write: {e}",
                    path.display()
                ))
            })
    }

    /// Image width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.inner.image.width
    }

    /// Image height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.inner.image.height
    }

    /// Samples per pixel side (n × n per pixel).
    #[getter]
    fn samples(&self) -> u32 {
        self.inner.image.samples
    }

    /// The fractal's scene-file tag.
    #[getter]
    fn fractal(&self) -> &'static str {
        self.inner.fractal.tag()
    }

    /// Whether the scene has an `[animation]`.
    #[getter]
    fn animated(&self) -> bool {
        self.timeline.is_some()
    }

    /// The animation's number of frames (1 for a still scene).
    #[getter]
    fn frames(&self) -> u32 {
        self.timeline.as_ref().map_or(1, |t| t.frames())
    }

    /// The animation's frames per second (None for a still scene).
    #[getter]
    fn fps(&self) -> Option<f64> {
        self.timeline.as_ref().map(|t| t.fps())
    }

    /// The still scene of frame `n` of the animation, as `marcher convert --frame n`
    /// writes it.
    fn frame(&self, n: i64) -> PyResult<PyScene> {
        let n = self.frame_number(n, "frame")?;
        let t = self.timeline("frame")?;
        t.scene_at(n as f64).map(PyScene::still).map_err(violation)
    }

    /// The TOML that frame `n`'s PNG carries (what `marcher animate` compares to resume).
    fn _frame_toml(&self, n: i64) -> PyResult<String> {
        let n = self.frame_number(n, "frame")?;
        let t = self.timeline("frame")?;
        let still = t.scene_at(n as f64).map_err(violation)?;
        Ok(t.header(n) + &marcher_scene::to_toml_string(&still))
    }

    fn __repr__(&self) -> String {
        let i = &self.inner.image;
        let frames = match &self.timeline {
            Some(t) => format!(", {} frames at {} fps", t.frames(), t.fps()),
            None => String::new(),
        };
        format!(
            "<marcher.Scene {} {}×{}, {}×{} samples{frames}>",
            self.inner.fractal.tag(),
            i.width,
            i.height,
            i.samples,
            i.samples
        )
    }

    /// Pickles as its TOML, so scenes travel to Dask workers.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let ctor = py.get_type::<PyScene>().getattr("from_toml")?;
        let args = (slf.get().to_toml(), "<pickled scene>");
        (ctor, args).into_pyobject(py)
    }

    /// The scene rendered as PNG (at most 640 pixels wide), for Jupyter.
    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut scene = self.drawn()?;
        if scene.image.width > PREVIEW_WIDTH {
            let h = (scene.image.height as u64 * PREVIEW_WIDTH as u64 / scene.image.width as u64)
                .max(1);
            scene.image.width = PREVIEW_WIDTH;
            scene.image.height = h as u32;
        }
        let film = render_cancellable(py, std::slice::from_ref(&scene), None, false, None)?;
        let toml = marcher_scene::to_toml_string(&scene);
        // Shown on a display: sRGB, with the scene's tone mapping.
        let transfer = marcher_core::scene::Transfer {
            encoding: marcher_core::scene::Encoding::Srgb,
            tone_map: scene.output.tone_map,
        };
        let bytes = marcher_render::png_bytes(&film, transfer, 8, Some(&toml))
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(PyBytes::new(py, &bytes))
    }
}

/// Runs `work` on a thread of its own with the GIL released, checking for signals every
/// 20 ms: on Ctrl-C the flag `work` was given is set, `work` is waited for (it stops at its
/// next check of the flag) and the signal's exception is raised.
pub(crate) fn cancellable<R: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> R + Send,
) -> PyResult<R> {
    let cancel = AtomicBool::new(false);
    std::thread::scope(|s| {
        let (tx, rx) = mpsc::channel();
        let cancel = &cancel;
        s.spawn(move || {
            let _ = tx.send(work(cancel));
        });
        let mut rx = rx;
        loop {
            // The receiver is moved in and out: it may be sent to, not shared.
            let (back, got) = py.detach(move || {
                let got = rx.recv_timeout(Duration::from_millis(20));
                (rx, got)
            });
            rx = back;
            match got {
                Ok(r) => return Ok(r),
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if let Err(e) = py.check_signals() {
                        cancel.store(true, Ordering::Relaxed);
                        let _ = py.detach(move || rx.recv());
                        return Err(e);
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(PyRuntimeError::new_err("the worker thread stopped"));
                }
            }
        }
    })
}

/// Renders `scenes` (the instants of one frame, averaged) with the GIL released, stopping
/// at the next row on Ctrl-C.
fn render_cancellable(
    py: Python<'_>,
    scenes: &[CoreScene],
    threads: Option<usize>,
    aovs: bool,
    region: Option<Region>,
) -> PyResult<Film> {
    let result = cancellable(py, |cancel| {
        let opts = RenderOptions {
            threads,
            aovs,
            cancel: Some(cancel),
            region,
            ..Default::default()
        };
        marcher_render::render_blurred(scenes, &opts)
    })?;
    result.map_err(|e| match e {
        RenderError::TooLarge { .. } | RenderError::BadRegion { .. } => {
            PyValueError::new_err(e.to_string())
        }
        e => PyRuntimeError::new_err(e.to_string()),
    })
}

/// Renders a scene into a float32 numpy array of shape (height, width, 3) in linear light.
/// `width`, `height` and `samples` override the scene's; `threads` defaults to every core;
/// `region = (x, y, w, h)` renders only that rectangle of the image (its pixels are those
/// of the whole render, bit for bit). With `aovs=True` the result is a dict of `color`,
/// `depth` (H, W; +inf where the ray missed), `normal` (H, W, 3) and `steps` (H, W, uint32).
/// `device` is `"cpu"` (the default: the same bits on every machine), `"gpu"` (any GPU
/// adapter, or a ValueError where there is none or the scene needs what only the CPU
/// renders) or `"auto"` (a hardware GPU where there is one and it renders the scene).
#[pyfunction]
#[pyo3(signature = (scene, width = None, height = None, samples = None, threads = None, aovs = false, region = None, device = "cpu"))]
#[allow(clippy::too_many_arguments)]
fn render<'py>(
    py: Python<'py>,
    scene: &PyScene,
    width: Option<i64>,
    height: Option<i64>,
    samples: Option<i64>,
    threads: Option<i64>,
    aovs: bool,
    region: Option<(i64, i64, i64, i64)>,
    device: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let device: marcher_gpu::DeviceChoice = device
        .parse()
        .map_err(|e: String| PyValueError::new_err(format!("device: {e}")))?;
    let width = width.map(|v| whole("width", v)).transpose()?;
    let height = height.map(|v| whole("height", v)).transpose()?;
    let samples = samples.map(|v| whole("samples", v)).transpose()?;
    let region = match region {
        Some((x, y, w, h)) => Some((
            whole("region", x)?,
            whole("region", y)?,
            whole("region", w)?,
            whole("region", h)?,
        )),
        None => None,
    };
    let region = region.map(|(x, y, width, height)| Region {
        x,
        y,
        width,
        height,
    });
    let overrides = marcher_render::setup::Overrides {
        width,
        height,
        samples,
    };
    let s = marcher_render::setup::prepare(&scene.drawn()?, &overrides, aovs, region.as_ref())
        .map_err(|e| match e {
            marcher_render::setup::SetupError::Invalid { .. } => SceneError::new_err(e.to_string()),
            marcher_render::setup::SetupError::TooLarge { .. } => {
                PyValueError::new_err(e.to_string())
            }
        })?;
    let threads = match threads {
        Some(t) if t < 1 => {
            return Err(PyValueError::new_err(format!(
                "threads: must be between 1 and {}, got {t}",
                marcher_render::setup::MAX_THREADS
            )));
        }
        t => t.map(|t| usize::try_from(t).unwrap_or(usize::MAX)),
    };
    marcher_render::setup::check_threads(threads)
        .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
    let film = match gpu_for(device, &s, region.is_some())? {
        Some(gpu) => cancellable(py, |cancel| gpu.render(&s, aovs, None, Some(cancel)))?
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
        None => render_cancellable(py, std::slice::from_ref(&s), threads, aovs, region)?,
    };
    film_to_numpy(py, film)
}

/// The GPU `device` picks for `scene`, opened once per process (its compiled pipelines
/// kept): `None` renders on the CPU.
fn gpu_for(
    device: marcher_gpu::DeviceChoice,
    scene: &CoreScene,
    region: bool,
) -> PyResult<Option<&'static marcher_gpu::Gpu>> {
    use marcher_gpu::{DeviceChoice, Gpu, GpuError};
    use std::sync::OnceLock;
    static ANY: OnceLock<Result<Gpu, String>> = OnceLock::new();
    static HARDWARE: OnceLock<Result<Gpu, String>> = OnceLock::new();
    let cpu_only = if region {
        Some("regions (`region=`)".to_string())
    } else {
        marcher_gpu::supports(scene).err().map(|e| match e {
            GpuError::Unsupported(what) => what,
            e => e.to_string(),
        })
    };
    match device {
        DeviceChoice::Cpu => Ok(None),
        DeviceChoice::Gpu => {
            if let Some(what) = cpu_only {
                return Err(PyValueError::new_err(format!(
                    "device=\"gpu\": the GPU back end does not render {what} yet"
                )));
            }
            match ANY.get_or_init(|| Gpu::new(false).map_err(|e| e.to_string())) {
                Ok(gpu) => Ok(Some(gpu)),
                Err(e) => Err(PyValueError::new_err(format!("device=\"gpu\": {e}"))),
            }
        }
        DeviceChoice::Auto => {
            match HARDWARE.get_or_init(|| Gpu::new(true).map_err(|e| e.to_string())) {
                Ok(gpu) if cpu_only.is_none() => Ok(Some(gpu)),
                _ => Ok(None),
            }
        }
    }
}

/// Renders frame `frame` of an animated scene to the PNG `path` (atomically), exactly as
/// `marcher animate` and `marcher render --frame` write it: the frame's scene embedded, its
/// motion blur averaged, denoised where the scene asks (with the OIDN `library`, else found
/// as `marcher render --denoise` finds it).
#[pyfunction]
#[pyo3(signature = (scene, frame, path, threads = None, library = None))]
fn render_frame(
    py: Python<'_>,
    scene: &PyScene,
    frame: i64,
    path: PathBuf,
    threads: Option<usize>,
    library: Option<PathBuf>,
) -> PyResult<()> {
    let n = scene.frame_number(frame, "frame")?;
    let timeline = scene.timeline("frame")?;
    marcher_render::setup::check_threads(threads)
        .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
    let at = |f: f64| -> PyResult<CoreScene> {
        let s = timeline.scene_at(f).map_err(violation)?;
        let aovs = s.output.denoise;
        marcher_render::setup::prepare(&s, &Default::default(), aovs, None)
            .map_err(|e| SceneError::new_err(e.to_string()))
    };
    let still = at(n as f64)?;
    let times = timeline.instants(n);
    let scenes = if times.len() > 1 {
        times.into_iter().map(at).collect::<PyResult<Vec<_>>>()?
    } else {
        vec![still.clone()]
    };
    let denoise = still.output.denoise;
    let mut film = render_cancellable(py, &scenes, threads, denoise, None)?;
    let toml = timeline.header(n) + &marcher_scene::to_toml_string(&still);
    let out = &still.output;
    py.detach(|| -> Result<(), String> {
        if denoise {
            let oidn = match &library {
                Some(p) => marcher_render::denoise::Oidn::open(p),
                None => marcher_render::denoise::Oidn::load(),
            }
            .map_err(|e| format!("cannot denoise: {e}"))?;
            oidn.denoise_film(&mut film)
                .map_err(|e| format!("cannot denoise: {e}"))?;
        }
        marcher_render::write_png(&path, &film, out.transfer(), out.bit_depth, Some(&toml))
            .map_err(|e| format!("{}: cannot write: {e}", path.display()))
    })
    .map_err(pyo3::exceptions::PyOSError::new_err)
}

/// The scene TOML embedded in a PNG Marcher wrote (None for a PNG without one), read
/// from its chunks before the image.
#[pyfunction]
fn embedded_scene(py: Python<'_>, path: PathBuf) -> PyResult<Option<String>> {
    py.detach(|| marcher_scene::embedded_scene_in(&path))
        .map_err(scene_error)
}

/// `v` as a pixel count or coordinate, or an error naming the argument.
fn whole(name: &str, v: i64) -> PyResult<u32> {
    u32::try_from(v).map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: must be a whole number from 0 to {}, got {v}",
            u32::MAX
        ))
    })
}

fn film_to_numpy<'py>(py: Python<'py>, film: Film) -> PyResult<Bound<'py, PyAny>> {
    let (w, h) = (film.width as usize, film.height as usize);
    let color = PyArray1::from_vec(py, film.color.into_iter().flatten().collect())
        .reshape([h, w, 3])?
        .into_any();
    let Some(a) = film.aovs else {
        return Ok(color);
    };
    let d = PyDict::new(py);
    d.set_item("color", color)?;
    d.set_item("depth", PyArray1::from_vec(py, a.depth).reshape([h, w])?)?;
    d.set_item(
        "normal",
        PyArray1::from_vec(py, a.normal.into_iter().flatten().collect()).reshape([h, w, 3])?,
    )?;
    d.set_item("steps", PyArray1::from_vec(py, a.steps).reshape([h, w])?)?;
    d.set_item("ao", PyArray1::from_vec(py, a.ao).reshape([h, w])?)?;
    d.set_item(
        "albedo",
        PyArray1::from_vec(py, a.albedo.into_iter().flatten().collect()).reshape([h, w, 3])?,
    )?;
    Ok(d.into_any())
}

/// Writes a linear-light float image of shape (H, W, 3) as PNG, atomically. With a scene,
/// its output settings (encoding, bit depth) apply and the scene is embedded, exactly as
/// `marcher render` writes it; without, 8-bit sRGB.
#[pyfunction]
#[pyo3(signature = (path, image, scene = None))]
fn save_png(
    py: Python<'_>,
    path: PathBuf,
    image: PyReadonlyArray3<'_, f32>,
    scene: Option<&PyScene>,
) -> PyResult<()> {
    let shape = image.shape();
    if shape[2] != 3 {
        return Err(PyValueError::new_err(format!(
            "image: expected shape (height, width, 3), got {shape:?}"
        )));
    }
    let (h, w) = (shape[0], shape[1]);
    let (Ok(width), Ok(height)) = (u32::try_from(w), u32::try_from(h)) else {
        return Err(PyValueError::new_err("image: too large"));
    };
    if w == 0 || h == 0 {
        return Err(PyValueError::new_err("image: has no pixels"));
    }
    let view = image.as_array();
    let color: Vec<[f32; 3]> = view
        .rows()
        .into_iter()
        .map(|px| [px[0], px[1], px[2]])
        .collect();
    let film = Film {
        width,
        height,
        color,
        aovs: None,
    };
    let written = match scene {
        Some(s) => py.detach(|| marcher_render::setup::write_scene_png(&path, &film, &s.inner)),
        None => py.detach(|| {
            let srgb = marcher_core::scene::Encoding::Srgb.into();
            marcher_render::write_png(&path, &film, srgb, 8, None)
        }),
    };
    written.map_err(|e| {
        pyo3::exceptions::PyOSError::new_err(format!("{}: cannot write: {e}", path.display()))
    })
}

/// Every formula: name, one-line summary, whether its distance is exact, and its
/// parameters with kind, range, default and documentation.
#[pyfunction]
fn fractals(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let out = PyList::empty(py);
    for f in FORMULAS {
        let d = PyDict::new(py);
        d.set_item("name", f.tag)?;
        d.set_item("summary", f.summary)?;
        d.set_item("exact", matches!(f.de_kind, DeKind::Exact))?;
        let defaults = Fractal::from_tag(f.tag);
        let get = |name: &str| defaults.as_ref().and_then(|fr| fr.get(name));
        d.set_item("params", param_list(py, f.params, get)?)?;
        if f.tag == "hybrid" {
            // The step library: what a `[[fractal.step]]` table's `type` may be.
            let steps = PyList::empty(py);
            for s in STEPS {
                let sd = PyDict::new(py);
                sd.set_item("name", s.tag)?;
                sd.set_item("summary", s.summary)?;
                let step = Step::from_tag(s.tag);
                let get = |name: &str| step.as_ref().and_then(|st| st.get(name));
                sd.set_item("params", param_list(py, s.params, get)?)?;
                steps.append(sd)?;
            }
            d.set_item("steps", steps)?;
        }
        out.append(d)?;
    }
    Ok(out)
}

/// Parameters as dicts of name, doc, kind, range and default (`default` gives it).
fn param_list<'py>(
    py: Python<'py>,
    params: &[marcher_core::params::ParamInfo],
    default: impl Fn(&str) -> Option<ParamValue>,
) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for p in params {
        let pd = PyDict::new(py);
        pd.set_item("name", p.name)?;
        pd.set_item("doc", p.doc)?;
        let kind = match p.kind {
            ParamKind::Float => "float".to_string(),
            ParamKind::Int => "int".to_string(),
            ParamKind::Bool => "bool".to_string(),
            ParamKind::Vector(n) => format!("vector{n}"),
        };
        pd.set_item("kind", kind)?;
        pd.set_item("min", p.min)?;
        pd.set_item("max", p.max)?;
        pd.set_item(
            "default",
            default(p.name).map(|v| param_to_py(py, &v)).transpose()?,
        )?;
        out.append(pd)?;
    }
    Ok(out)
}

fn param_to_py<'py>(py: Python<'py>, v: &ParamValue) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        ParamValue::Float(x) => x.into_pyobject(py)?.into_any(),
        ParamValue::Int(x) => x.into_pyobject(py)?.into_any(),
        ParamValue::Bool(x) => PyBool::new(py, *x).to_owned().into_any(),
        ParamValue::Vector(xs) => PyList::new(py, xs)?.into_any(),
    })
}

/// A dict of the TOML schema as a TOML table. Not through serde (as `to_dict` is): a
/// `None` value means "the default" and is left out, numpy scalars and arrays are taken as
/// their Python values, and every error names the path of the key it concerns.
fn dict_to_table(d: &Bound<'_, PyDict>, path: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "{DICT_NAME}: {}keys must be strings, got {}",
                if path.is_empty() {
                    String::new()
                } else {
                    format!("{path}: ")
                },
                k.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?;
        let here = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        if v.is_none() {
            continue;
        }
        t.insert(key, py_to_value(&v, &here)?);
    }
    Ok(t)
}

fn py_to_value(v: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return v.extract::<i64>().map(toml::Value::Integer).map_err(|_| {
            SceneError::new_err(format!("{DICT_NAME}: {path}: integer out of range"))
        });
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_str()?.to_owned()));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return dict_to_table(d, path).map(toml::Value::Table);
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, item) in v.try_iter()?.enumerate() {
            items.push(py_to_value(&item?, &format!("{path}[{i}]"))?);
        }
        return Ok(toml::Value::Array(items));
    }
    // numpy scalars and arrays.
    if let Ok(list) = v.call_method0("tolist")
        && !list.is(v)
    {
        return py_to_value(&list, path);
    }
    Err(PyTypeError::new_err(format!(
        "{DICT_NAME}: {path}: cannot hold a {}",
        v.get_type().name()?
    )))
}

/// The native module `marcher._marcher`; the `marcher` package re-exports it.
/// Denoises `color` (H, W, 3) float32 linear HDR with Open Image Denoise, guided by
/// `albedo` and `normal` of the same shape; `library` is the OIDN library to open (else it
/// is looked for as `marcher render --denoise` looks). Returns a new array.
#[pyfunction]
#[pyo3(signature = (color, albedo, normal, library = None))]
fn denoise<'py>(
    py: Python<'py>,
    color: PyReadonlyArray3<'py, f32>,
    albedo: PyReadonlyArray3<'py, f32>,
    normal: PyReadonlyArray3<'py, f32>,
    library: Option<std::path::PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let shape = color.shape().to_vec();
    if shape.len() != 3 || shape[2] != 3 {
        return Err(PyValueError::new_err(format!(
            "color: expected shape (height, width, 3), got {shape:?}"
        )));
    }
    for (name, a) in [("albedo", &albedo), ("normal", &normal)] {
        if a.shape() != shape.as_slice() {
            return Err(PyValueError::new_err(format!(
                "{name}: expected the colour's shape {shape:?}, got {:?}",
                a.shape()
            )));
        }
    }
    let (h, w) = (shape[0], shape[1]);
    let (Ok(height), Ok(width)) = (u32::try_from(h), u32::try_from(w)) else {
        return Err(PyValueError::new_err("the image is too large"));
    };
    let pixels = |a: &PyReadonlyArray3<'py, f32>| -> PyResult<Vec<[f32; 3]>> {
        let flat = a
            .as_slice()
            .map_err(|_| PyValueError::new_err("arrays must be contiguous"))?;
        Ok(flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    };
    let (mut out, albedo, normal) = (pixels(&color)?, pixels(&albedo)?, pixels(&normal)?);
    let done = py.detach(|| {
        let oidn = match library {
            Some(path) => marcher_render::denoise::Oidn::open(&path),
            None => marcher_render::denoise::Oidn::load(),
        }?;
        oidn.denoise(width, height, &mut out, &albedo, &normal)
    });
    done.map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(PyArray1::from_vec(py, out.into_iter().flatten().collect())
        .reshape([h, w, 3])?
        .into_any())
}

#[pymodule]
fn _marcher(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScene>()?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(render_frame, m)?)?;
    m.add_function(wrap_pyfunction!(embedded_scene, m)?)?;
    m.add_function(wrap_pyfunction!(save_png, m)?)?;
    m.add_function(wrap_pyfunction!(fractals, m)?)?;
    m.add_function(wrap_pyfunction!(denoise, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::mesh, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::mesh_layers, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::_mesh_part, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::save_mesh, m)?)?;
    m.add("SceneError", m.py().get_type::<SceneError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
