use super::*;
use marcher_core::params::ParamValue;

fn err(src: &str) -> String {
    from_toml_str(src, "s.toml").unwrap_err().to_string()
}

#[test]
fn a_fractal_type_alone_is_a_complete_scene() {
    let s = from_toml_str("[fractal]\ntype = \"quat_julia\"\n", "s.toml").unwrap();
    assert_eq!(s, Scene::default());
    assert_eq!(from_toml_str("", "s.toml").unwrap(), Scene::default());
}

#[test]
fn fields_are_read() {
    let s = from_toml_str(
        "version = 1\n[image]\nwidth = 320\nsamples = 3\n[fractal]\ntype = \"quat_julia\"\nc = [0.1, 0.2, 0.3, 0.4]\niterations = 20\n[[light]]\ntype = \"point\"\nposition = [1.0, 2.0, 3.0]\nradius = 0.5\n",
        "s.toml",
    )
    .unwrap();
    assert_eq!(s.image.width, 320);
    assert_eq!(s.image.samples, 3);
    assert_eq!(s.fractal.get("iterations"), Some(ParamValue::Int(20)));
    assert_eq!(
        s.fractal.get("c"),
        Some(ParamValue::Vector(vec![0.1, 0.2, 0.3, 0.4]))
    );
    assert_eq!(s.lights.len(), 1);
    assert_eq!(s.lights[0].position, Some([1.0, 2.0, 3.0]));
}

#[test]
fn toml_round_trip_gives_the_same_scene() {
    let mut s = Scene::default();
    s.image.width = 123;
    s.fractal
        .set("c", &ParamValue::Vector(vec![-0.291, -0.399, 0.339, 0.437]))
        .unwrap();
    s.background.top = Some([0.1, 0.2, 0.3]);
    let text = to_toml_string(&s);
    assert!(text.contains("-0.291"), "short decimals are kept: {text}");
    assert_eq!(from_toml_str(&text, "rt.toml").unwrap(), s);
}

#[test]
fn unknown_keys_are_refused_with_line_column_and_field() {
    let e = err("[image]\nwidth = 10\nwidht = 20\n");
    assert!(
        e.starts_with("s.toml:3:1: image.widht: unknown field `widht`"),
        "{e}"
    );
    let e = err("[fractal]\ntype = \"quat_julia\"\niterations = 5\nfoo = 1\n");
    assert!(
        e.starts_with("s.toml:4:1: fractal.foo: unknown field"),
        "{e}"
    );
    assert!(e.contains("iterations"), "lists what is expected: {e}");
}

#[test]
fn wrong_types_are_refused_with_the_field() {
    let e = err("[image]\nwidth = \"wide\"\n");
    assert!(e.starts_with("s.toml:2:9: image.width: "), "{e}");
    let e = err("[fractal]\nc = [1.0, 2.0]\n");
    assert!(
        e.starts_with("s.toml:2:1: fractal.c: expected an array of 4 numbers"),
        "{e}"
    );
    let e = err("[fractal]\ntype = \"nope\"\n");
    assert!(
        e.starts_with("s.toml:2:1: fractal.type: unknown formula `nope`"),
        "{e}"
    );
}

#[test]
fn out_of_range_values_are_refused_with_the_field() {
    let e = err("[image]\nwidth = 64\n\n[march]\nstep_scale = 1.5\n");
    assert!(
        e.starts_with("s.toml:5:1: march.step_scale: must be above 0 and at most 1"),
        "{e}"
    );
    let e = err("[fractal]\niterations = 0\n");
    assert!(
        e.starts_with("s.toml:2:1: fractal.iterations: must be between 1 and 10000, got 0"),
        "{e}"
    );
    let e = err("[[light]]\n[[light]]\ntype = \"directional\"\nposition = [1, 2, 3]\n");
    assert!(
        e.starts_with("s.toml:4:1: light[1].position: a directional light has no position"),
        "{e}"
    );
    let e = err("[camera]\neye = [0, 0, 1]\ntarget = [0, 0, 1]\n");
    assert!(e.contains("camera.target: must differ"), "{e}");
    let e = err("version = 2\n");
    assert!(e.starts_with("s.toml:1:1: version: "), "{e}");
    let e = err("[camera]\nfov_y_deg = nan\n");
    assert!(e.starts_with("s.toml:2:1: camera.fov_y_deg"), "{e}");
}

#[test]
fn syntax_errors_carry_the_position() {
    let e = err("[image]\nwidth = = 3\n");
    assert!(e.starts_with("s.toml:2:"), "{e}");
}

#[test]
fn a_png_without_a_scene_is_named() {
    let dir = std::env::temp_dir().join(format!("marcher-scene-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("plain.png");
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, 1, 1);
        enc.set_color(png::ColorType::Grayscale);
        enc.write_header().unwrap().write_image_data(&[0]).unwrap();
    }
    std::fs::write(&path, &bytes).unwrap();
    assert!(matches!(
        load(&path),
        Err(SceneError::NoEmbeddedScene { .. })
    ));
    assert!(matches!(
        load(&dir.join("missing.toml")),
        Err(SceneError::Io { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_union_of_placed_members_round_trips_and_locates_member_errors() {
    let src = "[fractal]\ntype = \"union\"\n\n[[fractal.member]]\ntype = \"quat_julia\"\nc = [-0.2, 0.6, 0.2, 0.2]\noffset = [-0.8, 0, 0]\n\n[[fractal.member]]\ntype = \"sphere\"\nradius = 0.5\noffset = [0.8, 0, 0]\nrotation_deg = [0, 45, 0]\nscale = 2\n";
    let s = from_toml_str(src, "u.toml").unwrap();
    let marcher_core::Fractal::Combine(c) = &s.fractal else {
        panic!("not a combination")
    };
    assert_eq!(c.members().len(), 2);
    assert_eq!(c.members()[1].transform().scale, 2.0);
    let text = to_toml_string(&s);
    assert_eq!(from_toml_str(&text, "rt.toml").unwrap(), s, "{text}");

    let bad = src.replace("radius = 0.5", "radius = -1");
    let e = err(&bad);
    assert!(
        e.starts_with("s.toml:11:1: fractal.member[1].radius: must be between"),
        "{e}"
    );
    let bad = src.replace("scale = 2", "scael = 2");
    let e = err(&bad);
    assert!(
        e.starts_with("s.toml:14:1: fractal.member[1].scael: unknown field"),
        "{e}"
    );
    let e = err("[fractal]\ntype = \"difference\"\n[[fractal.member]]\n[[fractal.member]]\n");
    assert!(
        e.contains("fractal: difference") || e.contains("exact DE"),
        "{e}"
    );
}
