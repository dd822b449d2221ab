//! The timeline: an animated scene's frames (scrub, play a low-resolution preview), its
//! keys (add one from the current view or a field's current value, move, delete), saved
//! with the scene as its `[animation]` table.
//!
//! The document's scene is the current frame's: going to a frame writes every track's value
//! there into it (`go_to`), so the panel shows and edits that frame's values and a key
//! takes what the panel or the view says. The animated fields' values outside the tracks
//! never show in a frame, so the scene saved is the animation's, whatever frame it was
//! saved at. An orbit is the exception: it turns the scene's own camera, which stays the
//! orbit's start and is turned only in the picture (`shown`).

use crate::document::Document;
use eframe::egui::{self, Ui};
use marcher_core::Scene;
use marcher_scene::animation::curve::Interpolation;
use marcher_scene::animation::{Animation, CameraKey, CameraTrack, Key, Timeline, Track};
use std::time::{Duration, Instant};

/// Which keys: the camera's or a track's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Keys {
    /// `[animation.camera]`.
    Camera,
    /// `[[animation.track]]` number i.
    Track(usize),
}

/// What the timeline panel holds between frames.
#[derive(Default)]
pub(crate) struct TimelineState {
    /// Playing, and when the frame shown was reached.
    pub(crate) playing: Option<Instant>,
    /// The field path typed to key.
    pub(crate) field: String,
    /// The key selected to move or delete.
    pub(crate) selected: Option<(Keys, usize)>,
}

/// The animation made ready over the document's scene, or why it cannot be. While keys
/// are being added, a track with fewer keys than its curve needs holds its keys (as
/// `step` does), so the timeline can be scrubbed to the frame of the next key; saving
/// refuses it (`check`).
fn timeline(doc: &Document) -> Result<Timeline, String> {
    let mut a = doc.animation.clone().ok_or("the scene has no animation")?;
    for t in &mut a.tracks {
        if t.keys.len() < t.interpolation.min_keys() {
            t.interpolation = Interpolation::Step;
        }
    }
    if let Some(c) = &mut a.camera
        && c.keys.len() < c.interpolation.min_keys()
    {
        c.interpolation = Interpolation::Step;
    }
    Timeline::new(&a, &doc.scene).map_err(|v| format!("{}: {}", v.field, v.message))
}

/// Why the document's animation cannot be saved as it is, if it cannot (a track with
/// fewer keys than its curve needs).
pub(crate) fn check(doc: &Document) -> Result<(), String> {
    match &doc.animation {
        None => Ok(()),
        Some(a) => Timeline::new(a, &doc.scene)
            .map(|_| ())
            .map_err(|v| format!("{}: {}", v.field, v.message)),
    }
}

/// The frame a key is at.
fn key_frame(frame: Option<f64>, time: Option<f64>, fps: f64) -> f64 {
    frame.or(time.map(|t| t * fps)).unwrap_or(0.0)
}

/// Moves the document to `frame` (clamped to the animation's): the scene takes every
/// track's value there, and the camera the camera keys' (an orbit's start stays). Not an
/// edit: a scene without unsaved changes stays so, and nothing is added to undo.
pub(crate) fn go_to(doc: &mut Document, frame: u32) -> Result<(), String> {
    if doc.animation.is_none() {
        return Ok(());
    }
    let t = timeline(doc)?;
    let frame = frame.min(t.frames() - 1);
    let mut scene = t
        .scene_at(frame as f64)
        .map_err(|v| format!("{}: {}", v.field, v.message))?;
    if doc.animation.as_ref().is_some_and(|a| a.orbit.is_some()) {
        scene.camera = doc.scene.camera.clone();
    }
    let clean = !doc.dirty();
    doc.scene = scene;
    doc.frame = frame;
    if clean {
        doc.saved = doc.scene.clone();
    }
    doc.history.moved_to(&doc.scene);
    Ok(())
}

/// The scene the picture shows: the document's, with an orbit's camera at the frame.
pub(crate) fn shown(doc: &Document) -> Scene {
    match &doc.animation {
        Some(a) if a.orbit.is_some() => match timeline(doc).and_then(|t| {
            t.scene_at(doc.frame as f64)
                .map_err(|v| format!("{}: {}", v.field, v.message))
        }) {
            Ok(s) => Scene {
                camera: s.camera,
                ..doc.scene.clone()
            },
            Err(_) => doc.scene.clone(),
        },
        _ => doc.scene.clone(),
    }
}

/// Puts `key` at the document's frame into `keys` (replacing one there), in frame order.
fn place<K>(keys: &mut Vec<K>, key: K, at: impl Fn(&K) -> f64, frame: f64) {
    keys.retain(|k| at(k) != frame);
    keys.push(key);
    keys.sort_by(|a, b| at(a).total_cmp(&at(b)));
}

/// Keys `field` (a dotted path) at the current frame with its value in the document's
/// scene, in its track (made, as a Catmull-Rom track, if there is none).
pub(crate) fn key_field(doc: &mut Document, field: &str) -> Result<(), String> {
    let field = field.trim();
    let value = marcher_scene::animation::field_value(&doc.scene, field)?
        .ok_or_else(|| format!("`{field}` is not set in this scene, so it has no value to key"))?;
    let frame = doc.frame as f64;
    let a = doc.animation.get_or_insert_with(Animation::default);
    let fps = a.fps;
    let i = match a.tracks.iter().position(|t| t.field == field) {
        Some(i) => i,
        None => {
            a.tracks.push(Track {
                field: field.to_string(),
                interpolation: Interpolation::default(),
                ease: Default::default(),
                looped: false,
                keys: Vec::new(),
            });
            a.tracks.len() - 1
        }
    };
    let key = Key {
        frame: Some(frame),
        time: None,
        value,
    };
    place(
        &mut a.tracks[i].keys,
        key,
        |k| key_frame(k.frame, k.time, fps),
        frame,
    );
    Ok(())
}

/// Keys the camera (eye, target, up) at the current frame from the view.
pub(crate) fn key_camera(doc: &mut Document) -> Result<(), String> {
    let frame = doc.frame as f64;
    let c = doc.scene.camera.clone();
    let a = doc.animation.get_or_insert_with(Animation::default);
    if a.orbit.is_some() {
        return Err("the camera orbits; it has no keys".into());
    }
    let fps = a.fps;
    let track = a.camera.get_or_insert_with(|| CameraTrack {
        interpolation: Interpolation::default(),
        ease: Default::default(),
        looped: false,
        keys: Vec::new(),
    });
    let key = CameraKey {
        frame: Some(frame),
        time: None,
        eye: c.eye,
        target: Some(c.target),
        up: Some(c.up),
    };
    place(
        &mut track.keys,
        key,
        |k| key_frame(k.frame, k.time, fps),
        frame,
    );
    Ok(())
}

/// The frames of `which`'s keys.
fn frames_of(a: &Animation, which: Keys) -> Vec<f64> {
    match which {
        Keys::Camera => a.camera.as_ref().map_or(Vec::new(), |c| {
            c.keys
                .iter()
                .map(|k| key_frame(k.frame, k.time, a.fps))
                .collect()
        }),
        Keys::Track(i) => a.tracks.get(i).map_or(Vec::new(), |t| {
            t.keys
                .iter()
                .map(|k| key_frame(k.frame, k.time, a.fps))
                .collect()
        }),
    }
}

/// Moves key `index` of `which` to `to`; refused where another key is there.
pub(crate) fn move_key(
    doc: &mut Document,
    which: Keys,
    index: usize,
    to: f64,
) -> Result<(), String> {
    let a = doc.animation.as_mut().ok_or("no animation")?;
    let frames = frames_of(a, which);
    if !to.is_finite() || to < 0.0 {
        return Err(format!("frame {to} is not a frame"));
    }
    if frames
        .iter()
        .enumerate()
        .any(|(j, &f)| j != index && f == to)
    {
        return Err(format!("there is a key at frame {to} already"));
    }
    let fps = a.fps;
    match which {
        Keys::Camera => {
            let c = a.camera.as_mut().ok_or("no camera keys")?;
            let k = c.keys.get_mut(index).ok_or("no such key")?;
            (k.frame, k.time) = (Some(to), None);
            c.keys.sort_by(|a, b| {
                key_frame(a.frame, a.time, fps).total_cmp(&key_frame(b.frame, b.time, fps))
            });
        }
        Keys::Track(i) => {
            let t = a.tracks.get_mut(i).ok_or("no such track")?;
            let k = t.keys.get_mut(index).ok_or("no such key")?;
            (k.frame, k.time) = (Some(to), None);
            t.keys.sort_by(|a, b| {
                key_frame(a.frame, a.time, fps).total_cmp(&key_frame(b.frame, b.time, fps))
            });
        }
    }
    Ok(())
}

/// Deletes key `index` of `which`; a track (or the camera's keys) left without keys goes.
pub(crate) fn delete_key(doc: &mut Document, which: Keys, index: usize) {
    let Some(a) = doc.animation.as_mut() else {
        return;
    };
    match which {
        Keys::Camera => {
            if let Some(c) = a.camera.as_mut() {
                if index < c.keys.len() {
                    c.keys.remove(index);
                }
                if c.keys.is_empty() {
                    a.camera = None;
                }
            }
        }
        Keys::Track(i) => {
            if let Some(t) = a.tracks.get_mut(i) {
                if index < t.keys.len() {
                    t.keys.remove(index);
                }
                if t.keys.is_empty() {
                    a.tracks.remove(i);
                }
            }
        }
    }
}

/// Plays: the next frame once its time has come (looping at the end). Returns whether it
/// moved.
pub(crate) fn play_step(doc: &mut Document, state: &mut TimelineState, now: Instant) -> bool {
    let (Some(since), Some(a)) = (state.playing, doc.animation.as_ref()) else {
        return false;
    };
    let step = Duration::from_secs_f64(1.0 / a.fps);
    if now.duration_since(since) < step {
        return false;
    }
    let frames = timeline(doc).map_or(1, |t| t.frames());
    let next = (doc.frame + 1) % frames;
    match go_to(doc, next) {
        Ok(()) => {
            state.playing = Some(now);
            true
        }
        Err(_) => {
            state.playing = None;
            false
        }
    }
}

/// Gives a still scene an animation to key: 48 frames at 24 fps, no tracks yet.
pub(crate) fn animate(doc: &mut Document) {
    if doc.animation.is_none() {
        doc.animation = Some(Animation {
            fps: 24.0,
            frames: Some(48),
            ..Animation::default()
        });
    }
}

/// The timeline panel. Returns a message for the status line where an action failed.
pub(crate) fn timeline_panel(
    ui: &mut Ui,
    doc: &mut Document,
    state: &mut TimelineState,
) -> Option<String> {
    let mut failed = None;
    let mut fail = |r: Result<(), String>| {
        if let Err(e) = r {
            failed = Some(e);
        }
    };
    if doc.animation.is_none() {
        return failed;
    }
    let valid = timeline(doc);
    let frames = valid.as_ref().map_or(1, |t| t.frames());
    ui.horizontal(|ui| {
        let playing = state.playing.is_some();
        if ui
            .button(if playing { "Pause" } else { "Play" })
            .on_hover_text("Play the frames at the animation's rate (the picture stays coarse while it moves)")
            .clicked()
        {
            state.playing = if playing { None } else { Some(Instant::now()) };
        }
        let mut frame = doc.frame;
        let slider = ui.add(egui::Slider::new(&mut frame, 0..=frames.saturating_sub(1)).text("frame"));
        if slider.changed() {
            fail(go_to(doc, frame));
        }
        let a = doc.animation.as_mut().expect("checked");
        ui.label("fps");
        ui.add(egui::DragValue::new(&mut a.fps).range(1.0..=120.0).speed(0.1));
        let mut count = a.frames.unwrap_or(frames);
        ui.label("frames");
        if ui.add(egui::DragValue::new(&mut count).range(1..=100_000)).changed() {
            a.frames = Some(count);
            a.duration = None;
        }
        if ui.button("Key camera").on_hover_text("Key the view (eye, target, up) at this frame").clicked() {
            fail(key_camera(doc));
        }
        ui.add(egui::TextEdit::singleline(&mut state.field).hint_text("fractal.c").desired_width(120.0));
        if ui
            .button("Key field")
            .on_hover_text("Key this field's value in the panel at this frame (a dotted path: fractal.c, light[0].color)")
            .clicked()
        {
            let field = state.field.clone();
            fail(key_field(doc, &field));
        }
    });
    if let Err(e) = valid.map(|_| ()).and_then(|_| check(doc)) {
        ui.colored_label(egui::Color32::from_rgb(230, 120, 90), e);
    }
    let a = doc.animation.clone().expect("checked");
    let mut rows: Vec<(Keys, String, Vec<f64>)> = Vec::new();
    if a.camera.is_some() {
        rows.push((Keys::Camera, "camera".into(), frames_of(&a, Keys::Camera)));
    }
    if a.orbit.is_some() {
        ui.label("camera: orbits");
    }
    for (i, t) in a.tracks.iter().enumerate() {
        rows.push((
            Keys::Track(i),
            t.field.clone(),
            frames_of(&a, Keys::Track(i)),
        ));
    }
    for (which, name, keys) in rows {
        ui.horizontal(|ui| {
            ui.label(name);
            if let Keys::Track(i) = which {
                let track = &mut doc.animation.as_mut().expect("checked").tracks[i];
                egui::ComboBox::from_id_salt(("interpolation", i))
                    .selected_text(track.interpolation.name())
                    .show_ui(ui, |ui| {
                        for kind in [
                            Interpolation::Step,
                            Interpolation::Linear,
                            Interpolation::CatmullRom,
                            Interpolation::Akima,
                        ] {
                            ui.selectable_value(&mut track.interpolation, kind, kind.name());
                        }
                    });
            }
            ui.label("keys at");
            for (k, f) in keys.iter().enumerate() {
                let selected = state.selected == Some((which, k));
                if ui
                    .selectable_label(selected, format!("{f}"))
                    .on_hover_text("A key: go to its frame, then move or delete it")
                    .clicked()
                {
                    state.selected = Some((which, k));
                    fail(go_to(doc, *f as u32));
                }
            }
            if let Some((w, k)) = state.selected
                && w == which
                && k < keys.len()
            {
                let mut to = keys[k];
                if ui
                    .add(
                        egui::DragValue::new(&mut to)
                            .range(0.0..=1e6)
                            .speed(0.2)
                            .prefix("move to "),
                    )
                    .changed()
                {
                    fail(move_key(doc, which, k, to.round()));
                    state.selected = frames_of(doc.animation.as_ref().expect("checked"), which)
                        .iter()
                        .position(|&f| f == to.round())
                        .map(|k| (which, k));
                }
                if ui.button("Delete key").clicked() {
                    delete_key(doc, which, k);
                    state.selected = None;
                }
            }
        });
    }
    failed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc_of(text: &str) -> Document {
        let (scene, t) = marcher_scene::parse_animated(text, "t.toml", None).unwrap();
        Document::animated(scene, t.map(|t| t.animation().clone()), None, false)
    }

    const MORPH: &str = "version = 1\n[fractal]\ntype = \"quat_julia\"\nc = [-0.2, 0.6, 0.2, 0.0]\n\
        [animation]\nframes = 11\n[[animation.track]]\nfield = \"fractal.c[0]\"\ninterpolation = \"linear\"\n\
        keys = [{ frame = 0, value = -0.2 }, { frame = 10, value = 0.3 }]\n";

    fn c0(doc: &Document) -> f64 {
        marcher_scene::animation::field_value(&doc.scene, "fractal.c[0]")
            .unwrap()
            .unwrap()
            .as_float()
            .unwrap()
    }

    #[test]
    fn going_to_a_frame_shows_its_values_without_an_edit() {
        let mut doc = doc_of(MORPH);
        assert!(!doc.dirty());
        go_to(&mut doc, 4).unwrap();
        assert!((c0(&doc) - 0.0).abs() < 1e-6, "{}", c0(&doc));
        assert!(!doc.dirty(), "scrubbing is not an edit");
        assert!(!doc.history.can_undo());
        go_to(&mut doc, 99).unwrap();
        assert_eq!(doc.frame, 10, "clamped to the last frame");
    }

    #[test]
    fn keys_are_added_from_the_scene_moved_and_deleted() {
        let mut doc = doc_of(MORPH);
        go_to(&mut doc, 5).unwrap();
        // The panel changes the value, a key takes it.
        let mut table = toml::Table::try_from(&doc.scene).unwrap();
        table["fractal"]["c"][0] = toml::Value::Float(0.9);
        doc.scene = toml::Value::Table(table).try_into().unwrap();
        key_field(&mut doc, "fractal.c[0]").unwrap();
        let t = &doc.animation.as_ref().unwrap().tracks[0];
        assert_eq!(t.keys.len(), 3);
        assert_eq!(t.keys[1].frame, Some(5.0));
        assert!(doc.dirty());
        go_to(&mut doc, 0).unwrap();
        go_to(&mut doc, 5).unwrap();
        assert!((c0(&doc) - 0.9).abs() < 1e-6, "the key holds: {}", c0(&doc));
        // Move it to frame 8, then delete it.
        move_key(&mut doc, Keys::Track(0), 1, 8.0).unwrap();
        assert!(
            move_key(&mut doc, Keys::Track(0), 1, 10.0)
                .unwrap_err()
                .contains("already")
        );
        let frames = frames_of(doc.animation.as_ref().unwrap(), Keys::Track(0));
        assert_eq!(frames, [0.0, 8.0, 10.0]);
        delete_key(&mut doc, Keys::Track(0), 1);
        assert_eq!(
            frames_of(doc.animation.as_ref().unwrap(), Keys::Track(0)),
            [0.0, 10.0]
        );
        // A new track from a typed path; an unknown one is refused.
        key_field(&mut doc, "camera.fov_y_deg").unwrap();
        assert_eq!(
            doc.animation.as_ref().unwrap().tracks[1].field,
            "camera.fov_y_deg"
        );
        assert!(key_field(&mut doc, "camera.nope").is_err());
        delete_key(&mut doc, Keys::Track(1), 0);
        assert_eq!(
            doc.animation.as_ref().unwrap().tracks.len(),
            1,
            "an empty track goes"
        );
    }

    #[test]
    fn camera_keys_come_from_the_view_and_an_orbit_turns_only_the_picture() {
        let mut doc = doc_of("version = 1\n[animation]\nframes = 20\n");
        doc.scene.camera.eye = [0.0, 0.0, 5.0];
        key_camera(&mut doc).unwrap();
        go_to(&mut doc, 19).unwrap();
        doc.scene.camera.eye = [5.0, 0.0, 0.0];
        key_camera(&mut doc).unwrap();
        go_to(&mut doc, 0).unwrap();
        assert_eq!(doc.scene.camera.eye, [0.0, 0.0, 5.0]);
        go_to(&mut doc, 19).unwrap();
        assert_eq!(doc.scene.camera.eye, [5.0, 0.0, 0.0]);

        let mut orbit = doc_of(
            "version = 1\n[camera]\neye = [0, 0, 3]\n[animation]\nframes = 4\n[animation.orbit]\n",
        );
        go_to(&mut orbit, 1).unwrap();
        assert_eq!(
            orbit.scene.camera.eye,
            [0.0, 0.0, 3.0],
            "the orbit's start stays"
        );
        let eye = shown(&orbit).camera.eye;
        assert!(
            (eye[0] - 3.0).abs() < 1e-9 && eye[2].abs() < 1e-9,
            "{eye:?}"
        );
        assert!(key_camera(&mut orbit).is_err());
    }

    #[test]
    fn playing_steps_at_the_frame_rate_and_loops() {
        let mut doc = doc_of(MORPH);
        let mut state = TimelineState::default();
        let t0 = Instant::now();
        state.playing = Some(t0);
        assert!(!play_step(
            &mut doc,
            &mut state,
            t0 + Duration::from_millis(10)
        ));
        assert!(play_step(
            &mut doc,
            &mut state,
            t0 + Duration::from_millis(40)
        ));
        assert_eq!(doc.frame, 1);
        go_to(&mut doc, 10).unwrap();
        let now = state.playing.unwrap() + Duration::from_millis(40);
        assert!(play_step(&mut doc, &mut state, now));
        assert_eq!(doc.frame, 0, "loops to the start");
    }

    #[test]
    fn the_animated_scene_is_saved_and_reads_back() {
        let dir =
            std::env::temp_dir().join(format!("marcher-view-timeline-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut doc = doc_of(MORPH);
        go_to(&mut doc, 7).unwrap();
        key_camera(&mut doc).unwrap();
        let path = dir.join("anim.toml");
        let e = doc.save_to(path.clone()).unwrap_err();
        assert!(e.contains("needs at least 2 keys"), "{e}");
        assert!(!path.exists());
        go_to(&mut doc, 2).unwrap();
        doc.scene.camera.eye = [0.5, 0.5, 3.0];
        key_camera(&mut doc).unwrap();
        go_to(&mut doc, 7).unwrap();
        doc.save_to(path.clone()).unwrap();
        assert!(!doc.dirty());
        let back = crate::files::open(&path).unwrap();
        assert_eq!(back.animation, doc.animation);
        let mut again = Document::animated(back.scene, back.animation, Some(path), true);
        go_to(&mut again, 7).unwrap();
        assert_eq!(
            again.scene, doc.scene,
            "frame 7 of the saved file is the frame shown"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn animate_gives_a_still_scene_a_timeline_to_key() {
        let mut doc = doc_of("version = 1\n");
        animate(&mut doc);
        assert_eq!(doc.animation.as_ref().unwrap().frames, Some(48));
        assert!(doc.dirty(), "an animation is a change to save");
        key_field(&mut doc, "camera.fov_y_deg").unwrap();
        go_to(&mut doc, 30).unwrap();
        assert_eq!(doc.frame, 30, "one key holds while the second is found");
    }

    #[test]
    fn the_panel_draws_for_a_still_and_an_animated_scene() {
        let ctx = egui::Context::default();
        for text in ["version = 1\n", MORPH] {
            let mut doc = doc_of(text);
            let mut state = TimelineState::default();
            ctx.run_ui(egui::RawInput::default(), |ui| {
                assert!(timeline_panel(ui, &mut doc, &mut state).is_none());
            })
            .drop_without_applying_deltas();
        }
    }
}
