//! Keyframed animation: the `[animation]` table of a scene file.
//!
//! An animation is the scene as written plus tracks: each sets one field, named by its
//! dotted path as the file writes it (`fractal.c`, `fractal.c[0]`, `light[0].color`,
//! `fractal.step[1].scale`), from keys at frames or times, through a curve
//! ([`curve::Interpolation`], eased at its ends, looped or not). The camera has a track of
//! its own (eye, target and up, the up vector carried along the path without flips) or an
//! orbit. A frame's scene ([`Timeline::scene_at`]) is an ordinary scene: the file's scene
//! with every track's value at that frame written into it, read back and validated as a
//! file is.
//!
//! **Why tracks write into the scene's TOML rather than into [`Scene`]:** a path reaches
//! every field a file can set, the formulas' parameters and a hybrid's steps included, with
//! no accessor per field, and the frame's scene is read by the one reader every file goes
//! through, so it is refused where a file with those values would be.

pub mod camera;
pub mod curve;

use crate::validate::Violation;
use camera::{CameraPath, OrbitPath};
use curve::{Curve, Ease, Interpolation};
use glam::DVec3;
use marcher_core::Scene;
use serde::{Deserialize, Serialize};

/// Most frames an animation may have.
pub const MAX_FRAMES: u32 = 1_000_000;
/// Most tracks an animation may have.
pub const MAX_TRACKS: usize = 1024;
/// Most keys an animation may have, its tracks' and the camera's together (each key's
/// scene is read and checked when the file is read).
pub const MAX_KEYS: usize = 10_000;
/// Most sub-frames a frame's motion blur may average.
pub const MAX_SHUTTER_SAMPLES: u32 = 64;

fn default_fps() -> f64 {
    30.0
}

fn one() -> u32 {
    1
}

fn is_one(n: &u32) -> bool {
    *n == 1
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// The `[animation]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Animation {
    /// Frames per second.
    #[serde(default = "default_fps")]
    pub fps: f64,
    /// How many frames (numbered from 0); or `duration`; or, with neither, up to the last
    /// key.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frames: Option<u32>,
    /// The length in seconds (frames = duration × fps, rounded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// Motion blur: the fraction of a frame's interval the shutter stays open (0: none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub shutter: f64,
    /// Motion blur: the instants averaged over the open shutter.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub shutter_samples: u32,
    /// The tracks (`[[animation.track]]`).
    #[serde(default, rename = "track", skip_serializing_if = "Vec::is_empty")]
    pub tracks: Vec<Track>,
    /// The camera's keys (`[animation.camera]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<CameraTrack>,
    /// The camera's orbit (`[animation.orbit]`), instead of keys.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orbit: Option<Orbit>,
}

impl Default for Animation {
    fn default() -> Self {
        Animation {
            fps: default_fps(),
            frames: None,
            duration: None,
            shutter: 0.0,
            shutter_samples: 1,
            tracks: Vec::new(),
            camera: None,
            orbit: None,
        }
    }
}

/// One field's keys.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Track {
    /// The field's dotted path, as the scene file writes it (`fractal.c[0]`).
    pub field: String,
    /// The curve through the keys.
    #[serde(default)]
    pub interpolation: Interpolation,
    /// Slowing down at the first and last keys.
    #[serde(default)]
    pub ease: Ease,
    /// Repeat the keys' span over and over.
    #[serde(default, rename = "loop", skip_serializing_if = "is_false")]
    pub looped: bool,
    /// The keys, in order.
    pub keys: Vec<Key>,
}

/// A value at a frame (or a time).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Key {
    /// The frame (fractions allowed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<f64>,
    /// The time in seconds, instead of `frame`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
    /// The field's value there: a number, an array of numbers, or (with `step`) any value
    /// the field takes.
    pub value: toml::Value,
}

/// The camera's keys.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraTrack {
    /// The curve through the eye and target points.
    #[serde(default)]
    pub interpolation: Interpolation,
    /// Slowing down at the first and last keys.
    #[serde(default)]
    pub ease: Ease,
    /// Repeat the keys' span.
    #[serde(default, rename = "loop", skip_serializing_if = "is_false")]
    pub looped: bool,
    /// The keys, in order.
    pub keys: Vec<CameraKey>,
}

/// Where the camera is at a frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraKey {
    /// The frame (fractions allowed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frame: Option<f64>,
    /// The time in seconds, instead of `frame`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
    /// The eye.
    pub eye: [f64; 3],
    /// The point looked at (default: the scene's `camera.target`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<[f64; 3]>,
    /// The up direction here (default: carried on from the key before).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub up: Option<[f64; 3]>,
}

/// The camera turning about an axis over the animation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Orbit {
    /// A point of the axis (default: the scene's `camera.target`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 3]>,
    /// The axis's direction.
    #[serde(default = "orbit_axis")]
    pub axis: [f64; 3],
    /// The angle turned over all the frames (frame `frames` would be frame 0 again, so
    /// 360 loops seamlessly).
    #[serde(default = "orbit_degrees")]
    pub degrees: f64,
}

fn orbit_axis() -> [f64; 3] {
    [0.0, 1.0, 0.0]
}

fn orbit_degrees() -> f64 {
    360.0
}

/// The `[animation]` table as TOML, to follow a scene's own text.
pub fn to_toml(animation: &Animation) -> String {
    #[derive(Serialize)]
    struct Wrapper<'a> {
        animation: &'a Animation,
    }
    toml::to_string(&Wrapper { animation }).expect("an animation always serialises")
}

/// A scene's TOML `text` followed by its `[animation]`, where it has one: the animated
/// scene's file.
pub fn with_animation(text: String, animation: Option<&Animation>) -> String {
    match animation {
        Some(a) => format!("{text}\n{}", to_toml(a)),
        None => text,
    }
}

/// One step of a field's path.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// `light[1].color` as `light`, `[1]`, `color`; `None` where it is not such a path.
fn parse_path(path: &str) -> Option<Vec<Step>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
        if key.is_empty()
            || !key
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return None;
        }
        out.push(Step::Key(key.to_string()));
        while !rest.is_empty() {
            let (index, after) = rest.split_once(']')?;
            out.push(Step::Index(index.parse().ok()?));
            rest = match after {
                "" => "",
                a => a.strip_prefix('[')?,
            };
        }
    }
    Some(out)
}

/// What a track's keys hold.
#[derive(Clone, Debug)]
enum Values {
    /// Numbers (one, or arrays of one length), on a curve; `integer` rounds them.
    Numbers {
        curve: Curve,
        integer: bool,
        array: bool,
    },
    /// Any values, each holding until the next key.
    Held {
        frames: Vec<f64>,
        values: Vec<toml::Value>,
        looped: bool,
    },
}

/// A track made ready: its path and its values.
#[derive(Clone, Debug)]
struct Compiled {
    field: String,
    path: Vec<Step>,
    values: Values,
}

/// How the camera moves.
#[derive(Clone, Debug)]
enum Motion {
    Keys(CameraPath),
    Orbit(OrbitPath),
}

/// An animation made ready to give each frame's scene.
#[derive(Clone, Debug)]
pub struct Timeline {
    frames: u32,
    fps: f64,
    shutter: f64,
    shutter_samples: u32,
    tracks: Vec<Compiled>,
    motion: Option<Motion>,
    /// The scene as written, as a TOML table (without its animation).
    base: toml::Table,
    /// The scene as written, for the files it has loaded.
    scene: Scene,
    /// The animation as written.
    animation: Animation,
}

fn fail<T>(field: impl Into<String>, message: impl Into<String>) -> Result<T, Violation> {
    Err(Violation {
        field: field.into(),
        message: message.into(),
    })
}

/// The frame of a key that gives `frame` or `time` (exactly one of them), at `field`.
fn key_frame(
    frame: Option<f64>,
    time: Option<f64>,
    fps: f64,
    field: &str,
) -> Result<f64, Violation> {
    let f = match (frame, time) {
        (Some(f), None) => f,
        (None, Some(t)) => t * fps,
        (Some(_), Some(_)) => return fail(field, "gives both `frame` and `time`; give one"),
        (None, None) => return fail(field, "gives neither `frame` nor `time`"),
    };
    if !f.is_finite() || f.abs() > MAX_FRAMES as f64 * 16.0 {
        return fail(field, format!("frame {f} is not a usable frame"));
    }
    Ok(f)
}

/// Checks that `frames` increase, naming the key at `prefix[i]` that does not.
fn check_order(frames: &[f64], prefix: &str) -> Result<(), Violation> {
    for i in 1..frames.len() {
        if frames[i] <= frames[i - 1] {
            return fail(
                format!("{prefix}[{i}]"),
                format!(
                    "keys out of order: this key's frame {} is not after the frame {} of the key before",
                    frames[i],
                    frames[i - 1]
                ),
            );
        }
    }
    Ok(())
}

/// The numbers of a key's value: one number, or an array of numbers.
fn numbers(v: &toml::Value) -> Option<(Vec<f64>, bool)> {
    let num = |v: &toml::Value| match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(x) => Some(*x),
        _ => None,
    };
    match v {
        toml::Value::Array(items) => Some((items.iter().map(num).collect::<Option<_>>()?, true)),
        v => num(v).map(|x| (vec![x], false)),
    }
}

fn type_name(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "a whole number",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a switch (true or false)",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// The value at `path` of `table`: `Ok(None)` where its last key is absent from a table
/// that exists (a field left at its default that the file does not write).
fn lookup<'a>(
    table: &'a toml::Table,
    path: &[Step],
    shown: &str,
) -> Result<Option<&'a toml::Value>, String> {
    let mut here: Option<&toml::Value> = None;
    let mut walked = String::new();
    for (n, step) in path.iter().enumerate() {
        let last = n + 1 == path.len();
        let next = match (step, here) {
            (Step::Key(k), None) => table.get(k),
            (Step::Key(k), Some(toml::Value::Table(t))) => t.get(k),
            (Step::Index(i), Some(toml::Value::Array(a))) => {
                let Some(v) = a.get(*i) else {
                    return Err(format!(
                        "`{walked}` has {} element{}, so `{shown}` is not one",
                        a.len(),
                        if a.len() == 1 { "" } else { "s" }
                    ));
                };
                Some(v)
            }
            (Step::Index(_), _) => {
                return Err(format!("`{walked}` is not an array, so it has no elements"));
            }
            (Step::Key(_), Some(_)) => {
                return Err(format!("`{walked}` is a value, not a table of fields"));
            }
        };
        match (step, next) {
            (_, Some(v)) => here = Some(v),
            (Step::Key(_), None) => {
                let known: Vec<&str> = match here {
                    None => table.keys().map(|s| s.as_str()).collect(),
                    Some(toml::Value::Table(t)) => t.keys().map(|s| s.as_str()).collect(),
                    _ => Vec::new(),
                };
                if last && !walked.is_empty() {
                    // Left out of the written scene (an unset optional field): the frame's
                    // reader says whether the table takes it.
                    return Ok(None);
                }
                return Err(format!(
                    "`{shown}` is not a field of this scene: {} has {}",
                    if walked.is_empty() {
                        "the scene".to_string()
                    } else {
                        format!("`{walked}`")
                    },
                    known
                        .iter()
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            (Step::Index(_), None) => unreachable!("handled above"),
        }
        match step {
            Step::Key(k) if walked.is_empty() => walked = k.clone(),
            Step::Key(k) => walked = format!("{walked}.{k}"),
            Step::Index(i) => walked = format!("{walked}[{i}]"),
        }
    }
    Ok(here)
}

/// Sets the value at `path` of `table` (which [`lookup`] found, or whose last key is
/// absent).
fn set(table: &mut toml::Table, path: &[Step], value: toml::Value) {
    let (last, head) = path.split_last().expect("a path has a step");
    let mut here: &mut toml::Value = match &head.first() {
        None => {
            if let Step::Key(k) = last {
                table.insert(k.clone(), value);
            }
            return;
        }
        Some(Step::Key(k)) => table.get_mut(k).expect("looked up"),
        Some(Step::Index(_)) => unreachable!("a path starts with a key"),
    };
    for step in &head[1..] {
        here = match (step, here) {
            (Step::Key(k), toml::Value::Table(t)) => t.get_mut(k).expect("looked up"),
            (Step::Index(i), toml::Value::Array(a)) => &mut a[*i],
            _ => unreachable!("looked up"),
        };
    }
    match (last, here) {
        (Step::Key(k), toml::Value::Table(t)) => {
            t.insert(k.clone(), value);
        }
        (Step::Index(i), toml::Value::Array(a)) => a[*i] = value,
        _ => unreachable!("looked up"),
    }
}

/// The value of `field` (a track's path) in `scene` as its file would write it; `None`
/// where the field is left out (an unset optional field). An error says why the path
/// names no field.
pub fn field_value(scene: &Scene, field: &str) -> Result<Option<toml::Value>, String> {
    let table = toml::Table::try_from(scene).map_err(|e| e.to_string())?;
    let path =
        parse_path(field.trim()).ok_or_else(|| format!("`{field}` is not a field's path"))?;
    Ok(lookup(&table, &path, field)?.cloned())
}

/// Fields no track may set, and why.
fn fixed(field: &str) -> Option<&'static str> {
    match field {
        "version" => Some("is the file's format"),
        "image" | "image.width" | "image.height" => Some("is one size for every frame"),
        "orbit_trap.texture" | "background.environment" => {
            Some("names a file, which is read once for every frame")
        }
        _ => None,
    }
}

impl Timeline {
    /// The timeline of `animation` over `scene` (the scene as written, validated, its files
    /// loaded): every track's field is found in the scene, its keys checked (in order,
    /// enough for the interpolation, of one shape, of the field's type), and the scene
    /// with each key's value alone is read back and validated. Errors name the field of
    /// the animation (`animation.track[1].keys[2].value`).
    pub fn new(animation: &Animation, scene: &Scene) -> Result<Timeline, Violation> {
        let a = animation;
        if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 1000.0) {
            return fail(
                "animation.fps",
                format!("must be above 0 and at most 1000 (got {})", a.fps),
            );
        }
        if !(0.0..=1.0).contains(&a.shutter) {
            return fail(
                "animation.shutter",
                format!(
                    "must be between 0 and 1, the fraction of a frame the shutter is open (got {})",
                    a.shutter
                ),
            );
        }
        if !(1..=MAX_SHUTTER_SAMPLES).contains(&a.shutter_samples) {
            return fail(
                "animation.shutter_samples",
                format!(
                    "must be between 1 and {MAX_SHUTTER_SAMPLES} (got {})",
                    a.shutter_samples
                ),
            );
        }
        if a.tracks.len() > MAX_TRACKS {
            return fail(
                "animation.track",
                format!(
                    "has {} tracks; at most {MAX_TRACKS} are allowed",
                    a.tracks.len()
                ),
            );
        }
        let keys = a.tracks.iter().map(|t| t.keys.len()).sum::<usize>()
            + a.camera.as_ref().map_or(0, |c| c.keys.len());
        if keys > MAX_KEYS {
            return fail(
                "animation",
                format!("has {keys} keys; at most {MAX_KEYS} are allowed"),
            );
        }
        let base = toml::Table::try_from(scene).expect("a scene always serialises");
        let mut timeline = Timeline {
            frames: 0,
            fps: a.fps,
            shutter: a.shutter,
            shutter_samples: a.shutter_samples,
            tracks: Vec::new(),
            motion: None,
            base,
            scene: scene.clone(),
            animation: animation.clone(),
        };
        let mut last_key: f64 = 0.0;
        for (t, track) in a.tracks.iter().enumerate() {
            let compiled = timeline.compile(track, t)?;
            last_key = last_key.max(match &compiled.values {
                Values::Numbers { curve, .. } => curve.last_frame(),
                Values::Held { frames, .. } => *frames.last().expect("checked"),
            });
            timeline.tracks.push(compiled);
        }
        timeline.motion = match (&a.camera, &a.orbit) {
            (Some(_), Some(_)) => {
                return fail(
                    "animation.orbit",
                    "the camera either follows its keys (`[animation.camera]`) or orbits; give one",
                );
            }
            (Some(cam), None) => {
                let path = timeline.camera_path(cam)?;
                last_key = last_key.max(path.1);
                Some(Motion::Keys(path.0))
            }
            (None, Some(_)) => None,
            (None, None) => None,
        };
        timeline.frames = match (a.frames, a.duration) {
            (Some(_), Some(_)) => {
                return fail(
                    "animation.duration",
                    "give `frames` or `duration`, not both",
                );
            }
            (Some(n), None) => n,
            (None, Some(d)) => {
                let n = (d * a.fps).round();
                if !(d.is_finite() && n >= 1.0 && n <= MAX_FRAMES as f64) {
                    return fail(
                        "animation.duration",
                        format!(
                            "gives {n} frames at {} frames per second; between 1 and {MAX_FRAMES} are allowed",
                            a.fps
                        ),
                    );
                }
                n as u32
            }
            (None, None) if a.orbit.is_some() => {
                return fail(
                    "animation.orbit",
                    "an orbit needs the animation's length: set `animation.frames` or `animation.duration`",
                );
            }
            (None, None) => (last_key.floor() as u32).saturating_add(1),
        };
        if !(1..=MAX_FRAMES).contains(&timeline.frames) {
            return fail(
                "animation.frames",
                format!(
                    "must be between 1 and {MAX_FRAMES} (got {})",
                    timeline.frames
                ),
            );
        }
        if let Some(o) = &a.orbit {
            let axis = DVec3::from(o.axis);
            if !(axis.is_finite() && axis.length() > 0.0) {
                return fail(
                    "animation.orbit.axis",
                    "must be a direction: finite, not all zero",
                );
            }
            let center = o.center.unwrap_or(scene.camera.target);
            if !(DVec3::from(center).is_finite() && o.degrees.is_finite()) {
                return fail("animation.orbit", "its center and degrees must be finite");
            }
            timeline.motion = Some(Motion::Orbit(OrbitPath {
                center: DVec3::from(center),
                axis: axis.normalize(),
                degrees: o.degrees,
                frames: timeline.frames as f64,
                eye: DVec3::from(scene.camera.eye),
                target: DVec3::from(scene.camera.target),
                up: DVec3::from(scene.camera.up),
            }));
        }
        Ok(timeline)
    }

    /// Track `t` made ready, its keys' scenes checked.
    fn compile(&self, track: &Track, t: usize) -> Result<Compiled, Violation> {
        let at = format!("animation.track[{t}]");
        let field = track.field.trim();
        let Some(path) = parse_path(field) else {
            return fail(
                format!("{at}.field"),
                format!(
                    "`{field}` is not a field's path: keys joined by dots, array elements as `[0]` (`camera.eye`, `fractal.c[0]`, `light[0].color`)"
                ),
            );
        };
        let top = match &path[0] {
            Step::Key(k) => k.as_str(),
            Step::Index(_) => unreachable!("a path starts with a key"),
        };
        if top == "animation" {
            return fail(
                format!("{at}.field"),
                "a track cannot set the animation itself",
            );
        }
        if let Some(why) = fixed(field).or_else(|| fixed(top)) {
            return fail(
                format!("{at}.field"),
                format!("`{field}` {why}, so it cannot be animated"),
            );
        }
        let current = lookup(&self.base, &path, field)
            .map_err(|m| Violation {
                field: format!("{at}.field"),
                message: m,
            })?
            .cloned();
        if let Some(v @ toml::Value::Table(_)) = &current {
            return fail(
                format!("{at}.field"),
                format!(
                    "`{field}` is {}; animate its fields one by one",
                    type_name(v)
                ),
            );
        }
        let need = track.interpolation.min_keys();
        if track.keys.len() < need {
            return fail(
                format!("{at}.keys"),
                format!(
                    "`{}` needs at least {need} key{}; this track has {}",
                    track.interpolation.name(),
                    if need == 1 { "" } else { "s" },
                    track.keys.len()
                ),
            );
        }
        if current.is_none() {
            // Absent from the written scene: an optional field left out, or no field at
            // all, which the reader tells apart.
            let mut probe = self.base.clone();
            set(&mut probe, &path, track.keys[0].value.clone());
            if let Err(v) = self.read(probe)
                && v.message.contains("unknown field")
            {
                return fail(
                    format!("{at}.field"),
                    format!("`{field}` is not a field of this scene: {}", v.message),
                );
            }
        }
        let mut frames = Vec::new();
        for (k, key) in track.keys.iter().enumerate() {
            frames.push(key_frame(
                key.frame,
                key.time,
                self.fps,
                &format!("{at}.keys[{k}]"),
            )?);
        }
        check_order(&frames, &format!("{at}.keys"))?;
        // The shape of the values: numbers of one length, or anything held.
        let parsed: Vec<Option<(Vec<f64>, bool)>> =
            track.keys.iter().map(|k| numbers(&k.value)).collect();
        let values = if parsed.iter().all(Option::is_some) {
            let parsed: Vec<(Vec<f64>, bool)> = parsed.into_iter().map(Option::unwrap).collect();
            let (len, array) = (parsed[0].0.len(), parsed[0].1);
            for (k, (v, is_array)) in parsed.iter().enumerate() {
                if v.len() != len || *is_array != array {
                    return fail(
                        format!("{at}.keys[{k}].value"),
                        format!(
                            "has {} where the first key has {}: every key of a track has one shape",
                            shape(v.len(), *is_array),
                            shape(len, array)
                        ),
                    );
                }
                if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                    return fail(
                        format!("{at}.keys[{k}].value"),
                        format!("{x} is not finite"),
                    );
                }
            }
            if array && len == 0 {
                return fail(format!("{at}.keys[0].value"), "is an empty array");
            }
            let integer = match &current {
                Some(toml::Value::Integer(_)) => true,
                Some(toml::Value::Float(_)) | None => false,
                Some(toml::Value::Array(items)) => {
                    if !array || items.len() != len {
                        return fail(
                            format!("{at}.keys[0].value"),
                            format!(
                                "`{field}` holds {} numbers, and this key's value is {}",
                                items.len(),
                                shape(len, array)
                            ),
                        );
                    }
                    items.iter().all(toml::Value::is_integer) && !items.is_empty()
                }
                Some(v) => {
                    return fail(
                        format!("{at}.keys[0].value"),
                        format!("`{field}` is {}, not a number", type_name(v)),
                    );
                }
            };
            if matches!(
                current,
                Some(toml::Value::Integer(_)) | Some(toml::Value::Float(_))
            ) && array
            {
                return fail(
                    format!("{at}.keys[0].value"),
                    format!("`{field}` is one number, and this key's value is an array"),
                );
            }
            Values::Numbers {
                curve: Curve::new(
                    frames
                        .into_iter()
                        .zip(parsed.into_iter().map(|p| p.0))
                        .collect(),
                    track.interpolation,
                    track.ease,
                    track.looped,
                ),
                integer,
                array,
            }
        } else {
            if track.interpolation != Interpolation::Step {
                let k = track
                    .keys
                    .iter()
                    .position(|k| numbers(&k.value).is_none())
                    .expect("one is not numeric");
                return fail(
                    format!("{at}.keys[{k}].value"),
                    format!(
                        "is {}: only numbers can be interpolated; `interpolation = \"step\"` holds other values from key to key",
                        type_name(&track.keys[k].value)
                    ),
                );
            }
            if let Some(cur) = &current {
                for (k, key) in track.keys.iter().enumerate() {
                    if std::mem::discriminant(cur) != std::mem::discriminant(&key.value) {
                        return fail(
                            format!("{at}.keys[{k}].value"),
                            format!(
                                "is {}, but `{field}` is {}",
                                type_name(&key.value),
                                type_name(cur)
                            ),
                        );
                    }
                }
            }
            Values::Held {
                frames,
                values: track.keys.iter().map(|k| k.value.clone()).collect(),
                looped: track.looped,
            }
        };
        let compiled = Compiled {
            field: field.to_string(),
            path,
            values,
        };
        // Each key's value alone, read back and validated as a file's would be.
        for (k, key) in track.keys.iter().enumerate() {
            let frame = key_frame(key.frame, key.time, self.fps, "")?;
            let mut table = self.base.clone();
            set(&mut table, &compiled.path, compiled.value_at(frame));
            self.read(table).map_err(|v| Violation {
                field: format!("{at}.keys[{k}].value"),
                message: format!("sets `{}`, which {}", v.field, v.message),
            })?;
        }
        Ok(compiled)
    }

    /// The camera's keyed path, and its last key's frame.
    fn camera_path(&self, cam: &CameraTrack) -> Result<(CameraPath, f64), Violation> {
        let at = "animation.camera";
        let need = cam.interpolation.min_keys();
        if cam.keys.len() < need {
            return fail(
                format!("{at}.keys"),
                format!(
                    "`{}` needs at least {need} key{}; the camera has {}",
                    cam.interpolation.name(),
                    if need == 1 { "" } else { "s" },
                    cam.keys.len()
                ),
            );
        }
        let mut keys = Vec::new();
        for (k, key) in cam.keys.iter().enumerate() {
            let field = format!("{at}.keys[{k}]");
            let frame = key_frame(key.frame, key.time, self.fps, &field)?;
            let target = key.target.unwrap_or(self.scene.camera.target);
            let finite = |v: &[f64; 3]| v.iter().all(|x| x.is_finite());
            if !finite(&key.eye) || !finite(&target) || key.up.is_some_and(|u| !finite(&u)) {
                return fail(field, "its eye, target and up must be finite");
            }
            if DVec3::from(key.eye) == DVec3::from(target) {
                return fail(field, "its eye is at its target, so it looks nowhere");
            }
            if key.up.is_some_and(|u| DVec3::from(u).length() == 0.0) {
                return fail(format!("{field}.up"), "must not be all zero");
            }
            keys.push((frame, key.eye, target, key.up));
        }
        let frames: Vec<f64> = keys.iter().map(|k| k.0).collect();
        check_order(&frames, &format!("{at}.keys"))?;
        let last = *frames.last().expect("at least one key");
        Ok((
            CameraPath::new(
                &keys,
                cam.interpolation,
                cam.ease,
                cam.looped,
                self.scene.camera.up,
            ),
            last,
        ))
    }

    /// The animation as written.
    pub fn animation(&self) -> &Animation {
        &self.animation
    }

    /// The number of frames.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Frames per second.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// Motion blur: the fraction of a frame the shutter is open and the instants averaged.
    pub fn shutter(&self) -> (f64, u32) {
        (self.shutter, self.shutter_samples)
    }

    /// The instants a frame's motion blur averages (the frame itself without blur): spread
    /// evenly over the open shutter, centred on the frame.
    pub fn instants(&self, frame: u32) -> Vec<f64> {
        let f = frame as f64;
        if self.shutter == 0.0 || self.shutter_samples <= 1 {
            return vec![f];
        }
        let n = self.shutter_samples;
        (0..n)
            .map(|i| f + self.shutter * ((i as f64 + 0.5) / n as f64 - 0.5))
            .collect()
    }

    /// The comment that opens the TOML a frame's PNG carries: which frame it is, and its
    /// motion blur (so a frame rendered with other blur is not taken for this one).
    pub fn header(&self, frame: u32) -> String {
        if self.instants(frame).len() > 1 {
            format!(
                "# frame {frame} of an animation, with motion blur: the shutter open {} of a frame, {} instants averaged\n",
                self.shutter, self.shutter_samples
            )
        } else {
            format!("# frame {frame} of an animation\n")
        }
    }

    /// The scene at `frame` (any real number: fractions are the instants of motion blur):
    /// the scene as written with every track's value there, validated. An error names the
    /// track that set the refused field where one did.
    pub fn scene_at(&self, frame: f64) -> Result<Scene, Violation> {
        let mut table = self.base.clone();
        for track in &self.tracks {
            set(&mut table, &track.path, track.value_at(frame));
        }
        if let Some(motion) = &self.motion {
            let (eye, target, up) = match motion {
                Motion::Keys(p) => p.at(frame),
                Motion::Orbit(o) => o.at(frame),
            };
            let camera = table
                .get_mut("camera")
                .and_then(toml::Value::as_table_mut)
                .expect("a written scene has a camera");
            let array = |v: [f64; 3]| toml::Value::Array(v.map(toml::Value::Float).to_vec());
            camera.insert("eye".into(), array(eye));
            camera.insert("target".into(), array(target));
            camera.insert("up".into(), array(up));
        }
        self.read(table).map_err(|v| {
            let track = self.tracks.iter().position(|t| {
                v.field == t.field
                    || v.field.starts_with(&format!("{}.", t.field))
                    || v.field.starts_with(&format!("{}[", t.field))
                    || t.field.starts_with(&format!("{}[", v.field))
            });
            let camera = v.field.starts_with("camera.") && self.motion.is_some();
            let field = match (track, camera) {
                (Some(i), _) => format!("animation.track[{i}]"),
                (None, true) => "animation.camera".to_string(),
                (None, false) => v.field.clone(),
            };
            Violation {
                field,
                message: format!("at frame {frame}, `{}` {}", v.field, v.message),
            }
        })
    }

    /// The scene of a written table: read as a file is, its loaded files taken from the
    /// scene as written, validated.
    fn read(&self, table: toml::Table) -> Result<Scene, Violation> {
        let mut scene: Scene =
            toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| {
                    let message = e.message().trim().to_string();
                    match message.split_once(": ") {
                        Some((path, rest)) if !path.contains(' ') => Violation {
                            field: path.to_string(),
                            message: rest.to_string(),
                        },
                        _ => Violation {
                            field: "animation".into(),
                            message,
                        },
                    }
                })?;
        scene.orbit_trap.texture_image = self.scene.orbit_trap.texture_image.clone();
        scene.background.environment_image = self.scene.background.environment_image.clone();
        crate::validate(&scene)?;
        Ok(scene)
    }
}

fn shape(len: usize, array: bool) -> String {
    match (array, len) {
        (false, _) => "one number".into(),
        (true, 1) => "an array of 1 number".into(),
        (true, n) => format!("an array of {n} numbers"),
    }
}

impl Compiled {
    /// The track's value at `frame`, as TOML.
    fn value_at(&self, frame: f64) -> toml::Value {
        match &self.values {
            Values::Numbers {
                curve,
                integer,
                array,
            } => {
                let v = curve.at(frame);
                let one = |x: f64| {
                    if *integer {
                        toml::Value::Integer(x.round() as i64)
                    } else {
                        toml::Value::Float(x)
                    }
                };
                if *array {
                    toml::Value::Array(v.into_iter().map(one).collect())
                } else {
                    one(v[0])
                }
            }
            Values::Held {
                frames,
                values,
                looped,
            } => {
                let (first, last) = (frames[0], *frames.last().expect("a key"));
                let frame = if *looped && last > first {
                    first + (frame - first).rem_euclid(last - first)
                } else {
                    frame
                };
                let i = frames.partition_point(|&f| f <= frame).saturating_sub(1);
                values[i].clone()
            }
        }
    }
}

#[cfg(test)]
mod tests;
