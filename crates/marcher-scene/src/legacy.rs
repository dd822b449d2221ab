//! The seed's own files, read as they are: the configuration file (`Scene: …`,
//! `DistanceEstimator: 3`, …) and the scene file it names (`LIGHT`, `CAMERA`, `SP`,
//! `ATTENUATION`). See `docs/legacy-format.md` for every key and the camera model.
//!
//! The syntax is tolerant: `Key: value` or `Key value`; vectors as `(x, y, z)`, `x, y, z`
//! or `x y z`; `#` and `//` comments; blank lines; CRLF; keys in any order and any case.
//! Unknown keys are warnings with their line; bad values are errors with the file, the
//! line, the key and the expected form.

use crate::schema::{self, Range, Value};
use crate::{Format, Loaded, SceneError};
use marcher_core::Scene;
use marcher_core::fractal::combine::{Combination, Member, Operation, Transform};
use marcher_core::fractal::{
    Fractal, quat_julia::QuatJulia, sierpinski::Sierpinski, spheres::Spheres,
};
use marcher_core::scene::{EpsilonMode, Light, LightKind, TrapMode};
use std::path::{Path, PathBuf};

/// A key the reader did not understand, kept going past.
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    /// The file.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// What was skipped.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: warning: {}", self.file, self.line, self.message)
    }
}

const CONFIG_KEYS: [&str; 15] = [
    "scene",
    "window",
    "windowsize",
    "shadow",
    "antialiasingsidesamples",
    "raymarchingiterations",
    "epsilonofdistanceestimator",
    "distanceestimator",
    "activateot",
    "ottype",
    "rotationbf",
    "rotationaf",
    "scalepoint",
    "fractalc",
    "fractalc2",
];
const SCENE_KEYS: [&str; 4] = ["light", "camera", "sp", "attenuation"];

/// One meaningful line: its number, its key (as written) and the rest.
#[derive(Clone, Copy)]
struct Line<'a> {
    number: usize,
    key: &'a str,
    value: &'a str,
}

fn lines(text: &str) -> impl Iterator<Item = Line<'_>> {
    text.lines().enumerate().filter_map(|(i, raw)| {
        let raw = raw.strip_suffix('\r').unwrap_or(raw);
        let code = raw.split("//").next().unwrap_or("");
        let code = code.split('#').next().unwrap_or("").trim();
        if code.is_empty() {
            return None;
        }
        let end = code
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(code.len());
        let (key, rest) = code.split_at(end);
        let value = rest
            .trim_start()
            .strip_prefix([':', '='])
            .unwrap_or(rest)
            .trim();
        Some(Line {
            number: i + 1,
            key,
            value,
        })
    })
}

/// Whether `text` is one of the seed's files (configuration or scene), judged by content.
pub fn is_legacy(text: &str) -> bool {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let Some(first) = lines(text).next() else {
        return false;
    };
    let key = first.key.to_ascii_lowercase();
    (CONFIG_KEYS.contains(&key.as_str()) || SCENE_KEYS.contains(&key.as_str()))
        && !first.value.starts_with('=')
        && !text.lines().any(|l| l.trim_start().starts_with('['))
}

struct Reader<'a> {
    file: &'a str,
}

impl Reader<'_> {
    fn error(&self, line: &Line, message: String) -> SceneError {
        SceneError::Invalid {
            file: self.file.into(),
            line: line.number,
            column: 1,
            field: Some(line.key.to_string()),
            message,
        }
    }

    /// The numbers of `line`, exactly `counts` of them (one of the allowed counts).
    fn numbers(&self, line: &Line, counts: &[usize], form: &str) -> Result<Vec<f64>, SceneError> {
        let cleaned: String = line
            .value
            .chars()
            .map(|c| if "()[],;".contains(c) { ' ' } else { c })
            .collect();
        let mut out = Vec::new();
        for word in cleaned.split_whitespace() {
            match word.parse::<f64>() {
                Ok(v) if v.is_finite() => out.push(v),
                _ => {
                    return Err(
                        self.error(line, format!("`{word}` is not a number; expected {form}"))
                    );
                }
            }
        }
        if !counts.contains(&out.len()) {
            let what = match line.value {
                "" => "no value".to_string(),
                _ => format!("{} numbers", out.len()),
            };
            return Err(self.error(line, format!("expected {form}, got {what}")));
        }
        Ok(out)
    }

    fn integer(&self, line: &Line, lo: i64, hi: i64, form: &str) -> Result<i64, SceneError> {
        let v = self.numbers(line, &[1], form)?[0];
        if v.fract() != 0.0 || v < lo as f64 || v > hi as f64 {
            return Err(self.error(line, format!("expected {form}, got {v}")));
        }
        Ok(v as i64)
    }

    fn switch(&self, line: &Line) -> Result<bool, SceneError> {
        Ok(self.integer(line, 0, 1, "0 or 1")? == 1)
    }

    /// A whole number in the range of the scene field at `path`, which `line` sets.
    fn whole(&self, line: &Line, path: &str) -> Result<u32, SceneError> {
        let r = range_of(path);
        let form = format!("a whole number from {} to {}", r.min, r.max);
        Ok(self.integer(line, r.min as i64, r.max as i64, &form)? as u32)
    }
}

/// The valid range of the scene field at `path`, from its description.
fn range_of(path: &str) -> Range {
    schema::scene_field(path)
        .valid_range()
        .unwrap_or_else(|| panic!("`{path}` is described with a range"))
}

/// The image size of a `WindowSize` line, checked against the fields it sets.
fn window_size(r: &Reader, line: &Line) -> Result<(u32, u32), SceneError> {
    let v = line.value.replace(['x', 'X'], " ");
    let l = Line { value: &v, ..*line };
    let n = r.numbers(&l, &[2], "a width and a height, e.g. `WindowSize: 800 600`")?;
    let (w, h) = (range_of("image.width"), range_of("image.height"));
    let ok = |x: f64, range: Range| x.fract() == 0.0 && range.contains(x);
    if !ok(n[0], w) || !ok(n[1], h) {
        let sizes = if w == h {
            format!("a width and a height from {} to {}", w.min, w.max)
        } else {
            format!(
                "a width from {} to {} and a height from {} to {}",
                w.min, w.max, h.min, h.max
            )
        };
        return Err(r.error(&l, format!("expected {sizes}, got {} {}", n[0], n[1])));
    }
    Ok((n[0] as u32, n[1] as u32))
}

/// The absolute epsilon of an `EpsilonOfDistanceEstimator` line, in the range the seed's
/// key allows.
fn epsilon(r: &Reader, line: &Line) -> Result<f64, SceneError> {
    let e = r.numbers(line, &[1], "a positive number, e.g. `0.001`")?[0];
    let field = schema::scene_field("march.epsilon");
    let range = field
        .seed
        .or(field.valid_range())
        .expect("epsilon has a range");
    if !range.contains(e) {
        return Err(r.error(
            line,
            format!("expected a number {}, got {e}", range.phrase(false)),
        ));
    }
    Ok(e)
}

/// The number of orbit-trap modes, which the seed's `OTType` numbers from 0.
fn trap_modes() -> usize {
    match &schema::scene_field("orbit_trap.mode").value {
        Value::Choice(c) => c.names.len(),
        _ => unreachable!("orbit_trap.mode is a choice"),
    }
}

fn v3(v: &[f64]) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

fn c4(v: &[f64]) -> [f32; 4] {
    let mut c = [0.0f32; 4];
    for (o, x) in c.iter_mut().zip(v) {
        *o = *x as f32;
    }
    c
}

/// The settings of a configuration file, before they become a scene.
struct Config {
    scene: Option<(PathBuf, usize)>,
    window: bool,
    size: Option<(u32, u32)>,
    shadow: Option<bool>,
    samples: Option<u32>,
    iterations: Option<u32>,
    epsilon: Option<f64>,
    estimator: u32,
    trap: Option<bool>,
    trap_type: Option<(u32, usize)>,
    rotation_before: [f32; 3],
    rotation_after: [f32; 3],
    scale_point: Option<[f32; 3]>,
    c: Option<[f32; 4]>,
    c2: Option<[f32; 4]>,
}

/// Reads a configuration file (or a bare scene file) at `path` with content `text`; the
/// scene file it names is read from the disk (a regular file of at most
/// [`MAX_TEXT_BYTES`](crate::input::MAX_TEXT_BYTES)).
pub fn read(path: &Path, text: &str) -> Result<Loaded, SceneError> {
    read_with(path, text, |p| {
        let bytes = crate::input::read_regular(p, crate::input::MAX_TEXT_BYTES, "scene file")
            .map_err(|e| e.to_string())?;
        String::from_utf8(bytes).map_err(|_| "not UTF-8 text".to_string())
    })
}

/// [`read`] with the scene file that the configuration names read by `read_scene` (which
/// says in words why it could not be): the reader without the disk, for tests and fuzzing.
pub fn read_with(
    path: &Path,
    text: &str,
    read_scene: impl FnOnce(&Path) -> Result<String, String>,
) -> Result<Loaded, SceneError> {
    let name = crate::input::shown(path);
    let dir = path.parent().unwrap_or(Path::new(""));
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut read = Reading::new(name.clone());
    for line in lines(text) {
        read.config_line(&line, dir)?;
    }
    let mut inputs = vec![path.to_path_buf()];
    if let Some((scene_path, number)) = read.cfg.scene.clone() {
        let scene_text = read_scene(&scene_path).map_err(|e| SceneError::Invalid {
            file: name.clone(),
            line: number,
            column: 1,
            field: Some("Scene".into()),
            message: format!(
                "cannot read the scene file {}: {}",
                crate::input::shown(&scene_path),
                crate::input::shorten(&e)
            ),
        })?;
        inputs.push(scene_path.clone());
        read.scene_file(&crate::input::shown(&scene_path), &scene_text)?;
    } else if !read.scene_lines_here {
        read.warnings.push(Warning {
            file: name.clone(),
            line: 1,
            message: "no `Scene:` file named: the default camera and one default light".into(),
        });
        read.scene.lights.push(Light::default());
    }
    apply(&read.cfg, &mut read.scene, dir, &name)?;
    read.finish(inputs)
}

/// A configuration file being read: its settings, the scene its lines and its scene
/// file's lines build, and what was said and where along the way.
struct Reading {
    name: String,
    cfg: Config,
    scene: Scene,
    scene_lines_here: bool,
    camera: Option<CameraAspect>,
    origins: Vec<Origin>,
    warnings: Vec<Warning>,
}

impl Reading {
    fn new(name: String) -> Self {
        let mut scene = Scene::default();
        scene.lights.clear();
        Reading {
            name,
            cfg: Config {
                scene: None,
                window: false,
                size: None,
                shadow: None,
                samples: None,
                iterations: None,
                epsilon: None,
                estimator: 3,
                trap: None,
                trap_type: None,
                rotation_before: [0.0; 3],
                rotation_after: [0.0; 3],
                scale_point: None,
                c: None,
                c2: None,
            },
            scene,
            scene_lines_here: false,
            camera: None,
            origins: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// One line of the configuration file (in folder `dir`).
    #[rustfmt::skip]
    fn config_line(&mut self, line: &Line<'_>, dir: &Path) -> Result<(), SceneError> {
        let name = self.name.clone();
        let r = Reader { file: &name };
        let line = *line;
        let key = line.key.to_ascii_lowercase();
        match key.as_str() {
            "scene" => {
                let p = line.value.trim_matches(['"', '\'']);
                if p.is_empty() {
                    return Err(r.error(&line, "expected the scene file's path, e.g. `Scene: scene.txt`".into()));
                }
                self.cfg.scene = Some((dir.join(p), line.number));
            }
            "window" => self.cfg.window = r.switch(&line)?,
            "windowsize" => {
                self.cfg.size = Some(window_size(&r, &line)?);
                self.origins.push(Origin {
                    prefix: "image".into(),
                    file: name.clone(),
                    line: line.number,
                });
            }
            "shadow" => self.cfg.shadow = Some(r.switch(&line)?),
            "antialiasingsidesamples" => {
                self.cfg.samples = Some(r.whole(&line, "image.samples")?);
                self.origins.push(Origin {
                    prefix: "image.samples".into(),
                    file: name.clone(),
                    line: line.number,
                });
            }
            "raymarchingiterations" => self.cfg.iterations = Some(r.whole(&line, "march.max_steps")?),
            "epsilonofdistanceestimator" => self.cfg.epsilon = Some(epsilon(&r, &line)?),
            "distanceestimator" => {
                self.cfg.estimator = r.integer(
                    &line,
                    0,
                    4,
                    "0 (tetrahedron), 1 (tetrahedron with rotations), 2 (infinite spheres), 3 (Julia set) or 4 (mix of Julia sets)",
                )? as u32
            }
            "activateot" => self.cfg.trap = Some(r.switch(&line)?),
            "ottype" => {
                let last = trap_modes() as i64 - 1;
                let n = r.integer(&line, 0, last, &format!("an orbit-trap type from 0 to {last}"))?;
                self.cfg.trap_type = Some((n as u32, line.number));
            }
            "rotationbf" => self.cfg.rotation_before = c4(&r.numbers(&line, &[3], "three Euler angles in degrees")?)[..3].try_into().unwrap(),
            "rotationaf" => self.cfg.rotation_after = c4(&r.numbers(&line, &[3], "three Euler angles in degrees")?)[..3].try_into().unwrap(),
            "scalepoint" => self.cfg.scale_point = Some(c4(&r.numbers(&line, &[3], "a point `(x, y, z)`")?)[..3].try_into().unwrap()),
            "fractalc" => self.cfg.c = Some(c4(&r.numbers(&line, &[2, 4], "2 numbers (re, im) or 4 (re, i, j, k)")?)),
            "fractalc2" => self.cfg.c2 = Some(c4(&r.numbers(&line, &[2, 4], "2 numbers (re, im) or 4 (re, i, j, k)")?)),
            "light" | "camera" | "sp" | "attenuation" => {
                self.scene_lines_here = true;
                self.camera = scene_line(&r, &line, &key, &mut self.scene, &mut self.origins)?.or(self.camera.take());
            }
            _ => self.warnings.push(Warning { file: name.clone(), line: line.number, message: format!("unknown key `{}` skipped", line.key) }),
        }
        Ok(())
    }

    /// The scene file `scene_name` that the configuration names, with content `text`.
    fn scene_file(&mut self, scene_name: &str, text: &str) -> Result<(), SceneError> {
        let sr = Reader { file: scene_name };
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        for line in lines(text) {
            let key = line.key.to_ascii_lowercase();
            if SCENE_KEYS.contains(&key.as_str()) {
                self.camera = scene_line(&sr, &line, &key, &mut self.scene, &mut self.origins)?
                    .or(self.camera.take());
            } else {
                self.warnings.push(Warning {
                    file: scene_name.to_string(),
                    line: line.number,
                    message: format!("unknown key `{}` skipped", line.key),
                });
            }
        }
        Ok(())
    }

    /// The scene read, with a warning where the camera's aspect is not the image's, once
    /// it validates (a failure named at the line that set the field).
    fn finish(mut self, inputs: Vec<PathBuf>) -> Result<Loaded, SceneError> {
        let scene = &self.scene;
        if let Some(cam) = self.camera.take() {
            let image = scene.image.width as f64 / scene.image.height as f64;
            if (cam.aspect / image - 1.0).abs() > 0.01 {
                self.warnings.push(Warning {
                    file: cam.file,
                    line: cam.line,
                    message: format!(
                        "|u|/|v| = {:.3} but the image is {}×{} ({image:.3}): the vertical field of view is kept and pixels stay square",
                        cam.aspect, scene.image.width, scene.image.height
                    ),
                });
            }
        }
        if let Err(v) = crate::validate(&self.scene) {
            // Name the line that set the field; the configuration's own values are checked
            // as they are read, so what is left came from a scene line.
            return Err(locate(&self.origins, &self.name, &v.field, v.message));
        }
        Ok(Loaded {
            scene: self.scene,
            format: Format::Seed,
            warnings: self.warnings,
            window: self.cfg.window,
            inputs,
            timeline: None,
            source: crate::Source::Seed {
                file: self.name,
                origins: self.origins,
            },
        })
    }
}

/// Where a CAMERA line set the image plane's width-to-height ratio |u|/|v|.
struct CameraAspect {
    file: String,
    line: usize,
    aspect: f64,
}

/// The error for `field`, at the last line that set it (or the start of `file`).
pub(crate) fn locate(origins: &[Origin], file: &str, field: &str, message: String) -> SceneError {
    let origin = origins.iter().rev().find(|o| field.starts_with(&o.prefix));
    let (file, line) = origin.map_or((file.to_string(), 1), |o| (o.file.clone(), o.line));
    SceneError::Invalid {
        file,
        line,
        column: 1,
        field: Some(field.to_string()),
        message,
    }
}

/// Which line set the scene fields under `prefix`, for validation messages.
#[derive(Clone, Debug)]
pub(crate) struct Origin {
    prefix: String,
    file: String,
    line: usize,
}

/// One LIGHT, CAMERA, SP or ATTENUATION line into `scene`, remembering its `origins`; a
/// CAMERA line reports its aspect.
fn scene_line(
    r: &Reader,
    line: &Line,
    key: &str,
    scene: &mut Scene,
    origins: &mut Vec<Origin>,
) -> Result<Option<CameraAspect>, SceneError> {
    let prefix = match key {
        "light" => format!("light[{}]", scene.lights.len()),
        "camera" => "camera".into(),
        "sp" => "material".into(),
        _ => "lighting.attenuation".into(),
    };
    origins.push(Origin {
        prefix,
        file: r.file.to_string(),
        line: line.number,
    });
    match key {
        "light" => {
            let most = range_of("light").max as usize;
            if scene.lights.len() == most {
                return Err(r.error(
                    line,
                    format!("at most {most} lights, and this is light {}", most + 1),
                ));
            }
            let n = r.numbers(
                line,
                &[7],
                "a position, a diffuse colour and a radius: `(x, y, z), (r, g, b), radius`",
            )?;
            let mut light = Light {
                kind: LightKind::Point,
                position: Some(v3(&n[0..3])),
                color: v3(&n[3..6]),
                ..Light::default()
            };
            // A negative radius becomes the least a point light may have (hard shadows).
            let least = schema::LIGHT
                .field("radius", &light)
                .and_then(|f| f.valid_range())
                .expect("a point light's radius has a range")
                .min;
            light.radius = n[6].max(least);
            scene.lights.push(light);
        }
        "camera" => {
            let n = r.numbers(line, &[10], "a position, a u vector, a v vector and an eye length: `(x, y, z), (ux, uy, uz), (vx, vy, vz), length`")?;
            let (p, u, v, eye) = (
                glam::DVec3::from_slice(&n[0..3]),
                glam::DVec3::from_slice(&n[3..6]),
                glam::DVec3::from_slice(&n[6..9]),
                n[9],
            );
            if !(eye > 0.0 && v.cross(u).normalize().is_finite())
                || u.length() == 0.0
                || v.length() == 0.0
                || u.cross(v).length() < 1e-9 * u.length() * v.length()
            {
                return Err(r.error(line, "expected a positive eye length and u, v vectors that are neither zero nor parallel".into()));
            }
            // The image plane is centred on the position, u reaching its right edge and v its top
            // edge; the eye sits `eye` behind it, so the view direction is v × u.
            let forward = v.cross(u).normalize();
            scene.camera.eye = (p - forward * eye).to_array();
            scene.camera.target = p.to_array();
            scene.camera.up = v.to_array();
            scene.camera.fov_y_deg = 2.0 * (v.length() / eye).atan().to_degrees();
            return Ok(Some(CameraAspect {
                file: r.file.to_string(),
                line: line.number,
                aspect: u.length() / v.length(),
            }));
        }
        "sp" => {
            let n = r.numbers(line, &[8], "an ambient colour, a diffuse colour, a specular reflection and a specular exponent: `(r, g, b), (r, g, b), ks, n`")?;
            scene.material.ambient = v3(&n[0..3]);
            scene.material.diffuse = v3(&n[3..6]);
            scene.material.specular = [n[6]; 3];
            scene.material.exponent = n[7];
            scene.material.specular_model = marcher_core::scene::SpecularModel::Phong;
        }
        _ => {
            let n = r.numbers(
                line,
                &[3],
                "a colour `(r, g, b)`: the fraction of light kept per unit distance",
            )?;
            scene.lighting.attenuation = v3(&n);
        }
    }
    Ok(None)
}

/// The configuration's settings into `scene`.
fn apply(cfg: &Config, scene: &mut Scene, dir: &Path, name: &str) -> Result<(), SceneError> {
    if let Some((w, h)) = cfg.size {
        scene.image.width = w;
        scene.image.height = h;
    }
    if let Some(s) = cfg.shadow {
        scene.lighting.shadows = s;
    }
    if let Some(n) = cfg.samples {
        scene.image.samples = n;
    }
    if let Some(n) = cfg.iterations {
        scene.march.max_steps = n;
    }
    if let Some(e) = cfg.epsilon {
        scene.march.epsilon_mode = EpsilonMode::Absolute;
        scene.march.epsilon = e;
    }
    let julia = |c: Option<[f32; 4]>| {
        let default = QuatJulia::default();
        Fractal::QuatJulia(QuatJulia {
            c: c.unwrap_or(default.c),
            ..default
        })
    };
    let tetra = |rotate: bool| {
        let d = Sierpinski::default();
        Fractal::Sierpinski(Sierpinski {
            scale_point: cfg.scale_point.unwrap_or(d.scale_point),
            rotation_before_deg: if rotate {
                cfg.rotation_before
            } else {
                [0.0; 3]
            },
            rotation_after_deg: if rotate { cfg.rotation_after } else { [0.0; 3] },
            ..d
        })
    };
    scene.fractal = match cfg.estimator {
        0 => tetra(false),
        1 => tetra(true),
        2 => Fractal::Spheres(Spheres::default()),
        3 => julia(cfg.c),
        _ => {
            let at = |x: f32| Transform {
                offset: [x, 0.0, 0.0],
                ..Default::default()
            };
            let members = vec![
                Member::new(julia(cfg.c), at(-0.75)),
                Member::new(julia(cfg.c2), at(0.75)),
            ];
            Fractal::Combine(
                Combination::new(Operation::Union, members).expect("two Julia sets combine"),
            )
        }
    };
    if cfg.trap == Some(true) {
        let trap = &mut scene.orbit_trap;
        trap.enabled = true;
        let (n, line) = cfg.trap_type.unwrap_or((0, 1));
        trap.mode = TrapMode::from_number(n).expect("checked range");
        if trap.mode == TrapMode::Planes {
            // Distances to the coordinate planes are small: spread them over the palette.
            trap.scale = 6.0;
        }
        if trap.mode == TrapMode::Texture {
            // The seed reads `Texture.png` beside the program; here, beside the configuration.
            let path = dir.join("Texture.png");
            let absolute = std::path::absolute(&path).unwrap_or(path.clone());
            trap.texture = Some(absolute.display().to_string());
            crate::load_resources(scene, None).map_err(|v| SceneError::Invalid {
                file: name.into(),
                line,
                column: 1,
                field: Some("OTType".into()),
                message: v.message,
            })?;
        }
    }
    Ok(())
}

/// Where each table of a converted scene came from, as comments.
const SOURCES: [(&str, &str); 9] = [
    ("[image]", "WindowSize, AntialiasingSideSamples"),
    (
        "[camera]",
        "CAMERA: the eye is `eye length` behind the image plane's centre; up = v",
    ),
    (
        "[march]",
        "RayMarchingIterations, EpsilonOfDistanceEstimator (absolute)",
    ),
    (
        "[fractal]",
        "DistanceEstimator, FractalC, FractalC2, RotationBF, RotationAF, Scalepoint",
    ),
    (
        "[material]",
        "SP: ambient, diffuse, specular reflection, specular exponent",
    ),
    ("[lighting]", "Shadow, ATTENUATION"),
    ("[[light]]", "LIGHT: position, diffuse colour, radius"),
    (
        "[orbit_trap]",
        "ActivateOT, OTType (4: Texture.png beside the configuration)",
    ),
    (
        "[[fractal.member]]",
        "the mix of two Julia sets (DistanceEstimator 4)",
    ),
];

/// The scene of a legacy file as TOML, with a header naming `source` and a comment on
/// each table saying which of the seed's keys it holds.
pub fn to_commented_toml(scene: &Scene, source: &str) -> String {
    let mut out = format!(
        "# Converted by `marcher convert` from {source}.\n\
         # It renders the same image; every field is spelled out (see docs/scene-format.md).\n\n"
    );
    for line in crate::to_toml_string(scene).lines() {
        match SOURCES.iter().find(|(header, _)| line.trim() == *header) {
            Some((_, from)) => out.push_str(&format!("{line}  # from {from}\n")),
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    out
}
