use crate::{SceneError, parse_animated};

const BASE: &str = "version = 1\n\
[image]\nwidth = 64\nheight = 48\n\
[camera]\neye = [0.0, 0.0, 3.0]\n\
[fractal]\ntype = \"quat_julia\"\nc = [-0.2, 0.6, 0.2, 0.0]\niterations = 10\n\
[[light]]\ncolor = [1.0, 1.0, 1.0]\n";

fn timeline(animation: &str) -> Result<crate::animation::Timeline, SceneError> {
    let src = format!("{BASE}{animation}");
    parse_animated(&src, "anim.toml", None).map(|(_, t)| t.expect("an animation"))
}

/// The error's line, column, field and message.
fn refused(animation: &str) -> (usize, usize, String, String) {
    match timeline(animation) {
        Err(SceneError::Invalid {
            line,
            column,
            field,
            message,
            ..
        }) => (line, column, field.unwrap_or_default(), message),
        Err(e) => panic!("{e}"),
        Ok(_) => panic!("accepted:\n{animation}"),
    }
}

/// The 1-based line of `needle` in the whole file.
fn line_of(animation: &str, needle: &str) -> usize {
    let src = format!("{BASE}{animation}");
    src[..src.find(needle).expect("in the text")]
        .lines()
        .count()
        + 1
}

#[test]
fn tracks_set_fields_of_every_kind_by_their_paths() {
    let t = timeline(
        "[animation]\nfps = 24\nframes = 25\n\
         [[animation.track]]\nfield = \"fractal.c\"\ninterpolation = \"linear\"\n\
         keys = [{ frame = 0, value = [-0.2, 0.6, 0.2, 0.0] }, { frame = 24, value = [0.0, 0.4, 0.2, 0.2] }]\n\
         [[animation.track]]\nfield = \"light[0].color[1]\"\ninterpolation = \"step\"\n\
         keys = [{ frame = 0, value = 1.0 }, { time = 0.5, value = 0.25 }]\n\
         [[animation.track]]\nfield = \"fractal.iterations\"\ninterpolation = \"linear\"\n\
         keys = [{ frame = 0, value = 4 }, { frame = 24, value = 12 }]\n\
         [[animation.track]]\nfield = \"lighting.shadows\"\ninterpolation = \"step\"\n\
         keys = [{ frame = 0, value = true }, { frame = 20, value = false }]\n",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(t.frames(), 25);
    let s = t.scene_at(12.0).unwrap();
    let text = crate::to_toml_string(&s);
    assert!(text.contains("c = [-0.1, 0.5, 0.2, 0.1]"), "{text}");
    assert_eq!(
        s.lights[0].color,
        [1.0, 0.25, 1.0],
        "time 0.5 s is frame 12"
    );
    assert_eq!(t.scene_at(11.0).unwrap().lights[0].color, [1.0, 1.0, 1.0]);
    assert!(text.contains("iterations = 8"), "{text}");
    assert!(s.lighting.shadows);
    assert!(!t.scene_at(20.0).unwrap().lighting.shadows);
    // Keys hold beyond their ends.
    assert_eq!(
        crate::to_toml_string(&t.scene_at(40.0).unwrap()),
        crate::to_toml_string(&t.scene_at(24.0).unwrap())
    );
}

#[test]
fn the_number_of_frames_comes_from_frames_duration_or_the_last_key() {
    let track = "[[animation.track]]\nfield = \"camera.fov_y_deg\"\n\
                 keys = [{ frame = 0, value = 40 }, { frame = 30, value = 60 }]\n";
    assert_eq!(
        timeline(&format!("[animation]\n{track}")).unwrap().frames(),
        31
    );
    let t = timeline(&format!("[animation]\nfps = 25\nduration = 2\n{track}")).unwrap();
    assert_eq!(t.frames(), 50);
    assert_eq!(t.fps(), 25.0);
}

#[test]
fn the_camera_follows_its_keys_or_orbits() {
    let t = timeline(
        "[animation]\nframes = 40\n[animation.camera]\n\
         keys = [{ frame = 0, eye = [0, 0, 3] }, { frame = 20, eye = [3, 0, 0] }, { frame = 39, eye = [0, 0, -3], target = [0, 0.5, 0] }]\n",
    )
    .unwrap();
    assert_eq!(t.scene_at(20.0).unwrap().camera.eye, [3.0, 0.0, 0.0]);
    assert_eq!(t.scene_at(39.0).unwrap().camera.target, [0.0, 0.5, 0.0]);
    let t = timeline("[animation]\nframes = 8\n[animation.orbit]\ndegrees = 90\n").unwrap();
    let eye = t.scene_at(8.0).unwrap().camera.eye;
    assert!(
        (eye[0] - 3.0).abs() < 1e-12 && eye[2].abs() < 1e-12,
        "{eye:?}"
    );
}

#[test]
fn motion_blur_spreads_instants_over_the_open_shutter() {
    let t = timeline(
        "[animation]\nframes = 10\nshutter = 0.5\nshutter_samples = 4\n[animation.orbit]\n",
    )
    .unwrap();
    assert_eq!(t.instants(2), [1.8125, 1.9375, 2.0625, 2.1875]);
    let t = timeline("[animation]\nframes = 10\n[animation.orbit]\n").unwrap();
    assert_eq!(t.instants(2), [2.0]);
}

#[test]
fn an_unknown_field_is_refused_at_its_line_naming_what_there_is() {
    let a = "[animation]\n[[animation.track]]\nfield = \"camera.position\"\n\
             keys = [{ frame = 0, value = [0, 0, 1] }, { frame = 9, value = [0, 0, 2] }]\n";
    let (line, column, field, message) = refused(a);
    assert_eq!((line, column), (line_of(a, "field ="), 1));
    assert_eq!(field, "animation.track[0].field");
    assert!(
        message.contains("`camera.position` is not a field") && message.contains("`eye`"),
        "{message}"
    );
    let (_, _, _, message) = refused(&a.replace("camera.position", "light[3].color"));
    assert!(message.contains("`light` has 1 element"), "{message}");
    let (_, _, _, message) = refused(&a.replace("camera.position", "camera..eye"));
    assert!(message.contains("not a field's path"), "{message}");
    let (_, _, _, message) = refused(&a.replace("camera.position", "image.width"));
    assert!(message.contains("one size for every frame"), "{message}");
}

#[test]
fn a_value_of_the_wrong_type_or_shape_is_refused_at_its_key() {
    let a = "[animation]\n[[animation.track]]\nfield = \"camera.eye\"\n\
             keys = [\n{ frame = 0, value = [0, 0, 3] },\n{ frame = 9, value = [0, 2] },\n]\n";
    let (line, _, field, message) = refused(a);
    assert_eq!(line, line_of(a, "{ frame = 9"));
    assert_eq!(field, "animation.track[0].keys[1].value");
    assert!(
        message.contains("an array of 2 numbers where the first key has an array of 3"),
        "{message}"
    );
    let a = "[animation]\n[[animation.track]]\nfield = \"camera.fov_y_deg\"\n\
             keys = [{ frame = 0, value = 40 }, { frame = 9, value = \"wide\" }]\n";
    let (_, _, field, message) = refused(a);
    assert_eq!(field, "animation.track[0].keys[1].value");
    assert!(
        message.contains("only numbers can be interpolated"),
        "{message}"
    );
    let a = "[animation]\n[[animation.track]]\nfield = \"lighting.shadows\"\ninterpolation = \"step\"\n\
             keys = [{ frame = 0, value = true }, { frame = 9, value = 3 }]\n";
    let (_, _, _, message) = refused(a);
    assert!(
        message.contains("is a whole number, but `lighting.shadows` is a switch"),
        "{message}"
    );
    // A key whose value the field refuses: the scene's own check, at the key.
    let a = "[animation]\n[[animation.track]]\nfield = \"camera.fov_y_deg\"\n\
             keys = [{ frame = 0, value = 40 }, { frame = 9, value = 400 }]\n";
    let (_, _, field, message) = refused(a);
    assert_eq!(field, "animation.track[0].keys[1].value");
    assert!(message.starts_with("sets `camera.fov_y_deg`"), "{message}");
}

#[test]
fn keys_out_of_order_or_too_few_are_refused() {
    let a = "[animation]\n[[animation.track]]\nfield = \"camera.fov_y_deg\"\n\
             keys = [\n{ frame = 0, value = 40 },\n{ frame = 30, value = 50 },\n{ frame = 20, value = 60 },\n]\n";
    let (line, column, field, message) = refused(a);
    assert_eq!((line, column), (line_of(a, "{ frame = 20"), 1));
    assert_eq!(field, "animation.track[0].keys[2]");
    assert!(message.contains("keys out of order"), "{message}");
    let a = "[animation]\n[[animation.track]]\nfield = \"camera.fov_y_deg\"\ninterpolation = \"akima\"\n\
             keys = [{ frame = 0, value = 40 }, { frame = 30, value = 50 }]\n";
    let (_, _, field, message) = refused(a);
    assert_eq!(field, "animation.track[0].keys");
    assert!(
        message.contains("`akima` needs at least 3 keys; this track has 2"),
        "{message}"
    );
    let a = "[animation]\n[[animation.track]]\nfield = \"camera.fov_y_deg\"\n\
             keys = [{ frame = 0, time = 1, value = 40 }, { frame = 30, value = 50 }]\n";
    assert!(refused(a).3.contains("both `frame` and `time`"));
    let a = "[animation]\nframes = 4\n[animation.orbit]\n[animation.camera]\nkeys = [{ frame = 0, eye = [0, 0, 3] }, { frame = 3, eye = [0, 1, 3] }]\n";
    assert!(refused(a).3.contains("either follows its keys"));
    assert!(
        refused("[animation]\n[animation.orbit]\n")
            .3
            .contains("needs the animation's length")
    );
    assert!(refused("[animation]\nfps = 0\n").3.contains("above 0"));
    assert!(
        refused("[animation]\nframe = 3\n")
            .3
            .contains("unknown field")
    );
}

#[test]
fn an_interpolated_value_out_of_range_names_the_frame_and_the_track() {
    // The keys' colours are all in range, but the spline through them carries the green
    // component on below 0 after the middle key (its neighbours are unequally far): that
    // is found where the frame is made, and named by frame and track.
    let t = timeline(
        "[animation]\n[[animation.track]]\nfield = \"material.diffuse\"\n\
         keys = [{ frame = 0, value = [0, 1, 0] }, { frame = 10, value = [0.5, 0, 0] }, { frame = 20, value = [2, 1, 0] }]\n",
    )
    .unwrap();
    let bad = (0..=200)
        .map(|k| k as f64 * 0.1)
        .find_map(|f| t.scene_at(f).err());
    let v = bad.expect("the spline dips below 0 after the middle key");
    assert_eq!(v.field, "animation.track[0]");
    assert!(
        v.message.starts_with("at frame 1") && v.message.contains("`material.diffuse`"),
        "{}",
        v.message
    );
}

#[test]
fn an_animation_survives_writing_and_reading_back() {
    let a = "[animation]\nfps = 24\nframes = 48\nshutter = 0.5\nshutter_samples = 3\n\
             [[animation.track]]\nfield = \"fractal.c[0]\"\ninterpolation = \"akima\"\nease = \"in_out\"\nloop = true\n\
             keys = [{ frame = 0, value = -0.2 }, { frame = 12, value = 0.1 }, { time = 2, value = -0.2 }]\n\
             [animation.camera]\nkeys = [{ frame = 0, eye = [0, 0, 3], up = [0, 1, 0] }, { frame = 47, eye = [3, 0, 0], target = [0, 0.1, 0] }]\n";
    let t = timeline(a).unwrap();
    let (scene, _) = parse_animated(&format!("{BASE}{a}"), "a.toml", None).unwrap();
    let text = format!(
        "{}\n{}",
        crate::to_toml_string(&scene),
        crate::animation::to_toml(t.animation())
    );
    let (_, back) = parse_animated(&text, "b.toml", None).unwrap_or_else(|e| panic!("{e}\n{text}"));
    let back = back.unwrap();
    assert_eq!(back.animation(), t.animation());
    for f in [0.0, 5.5, 30.0, 47.0] {
        assert_eq!(back.scene_at(f).unwrap(), t.scene_at(f).unwrap());
    }
}
