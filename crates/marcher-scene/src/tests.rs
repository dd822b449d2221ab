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

/// A scene of `src` (read without validation) as validation judges it: `ok`, or the field
/// and the message.
fn judged(src: &str) -> String {
    let scene: Scene = toml::from_str(src).unwrap();
    match validate(&scene) {
        Ok(()) => "ok".into(),
        Err(v) => format!("{}: {}", v.field, v.message),
    }
}

#[test]
fn every_check_of_a_field_keeps_its_message() {
    let cases = [
        (
            "[image]\nwidth = 0",
            "image.width: must be between 1 and 65535, got 0",
        ),
        (
            "[image]\nheight = 70000",
            "image.height: must be between 1 and 65535, got 70000",
        ),
        (
            "[image]\nsamples = 33",
            "image.samples: must be between 1 and 32, got 33",
        ),
        (
            "[camera]\neye = [0, 0, 2e9]",
            "camera.eye: each component must be between -1e9 and 1e9, got [0.0, 0.0, 2000000000.0]",
        ),
        (
            "[camera]\nup = [0, nan, 0]",
            "camera.up: must be finite numbers",
        ),
        (
            "[camera]\nfov_y_deg = 180",
            "camera.fov_y_deg: must be between 0 and 179 degrees (exclusive), got 180",
        ),
        (
            "[camera]\nfov_y_deg = nan",
            "camera.fov_y_deg: must be between 0 and 179 degrees (exclusive), got NaN",
        ),
        (
            "[camera]\neye = [0, 0, 1]\ntarget = [0, 0, 1]",
            "camera.target: must differ from camera.eye",
        ),
        (
            "[camera]\nup = [0, 0, 5]",
            "camera.up: must not be zero or parallel to the view direction (target − eye)",
        ),
        (
            "[march]\nmax_steps = 0",
            "march.max_steps: must be between 1 and 1000000, got 0",
        ),
        (
            "[march]\nbrute_steps = 2000000",
            "march.brute_steps: must be between 1 and 1000000, got 2000000",
        ),
        (
            "[march]\nepsilon = 0",
            "march.epsilon: must be above 0 and at most 1000, got 0",
        ),
        (
            "[march]\nmax_distance = 2e9",
            "march.max_distance: must be above 0 and at most 1e9, got 2000000000",
        ),
        (
            "[march]\nstep_scale = 1.5",
            "march.step_scale: must be above 0 and at most 1 (a longer step could cross the surface), got 1.5",
        ),
        (
            "[march]\nrelaxation = 2",
            "march.relaxation: must be at least 1 and below 2, got 2",
        ),
        (
            "[march]\nrefine_steps = 65",
            "march.refine_steps: must be between 0 and 64, got 65",
        ),
        (
            "[march]\nmethod = \"brute_random\"\nprecision = \"f64\"",
            "march.precision: \"f64\" needs method = \"sphere\" (the methods without a distance estimate trace in f32)",
        ),
        (
            "[material]\nambient = [-1, 0, 0]",
            "material.ambient: colour components must be between 0 and 1e6, got [-1.0, 0.0, 0.0]",
        ),
        (
            "[material]\nspecular = [0, inf, 0]",
            "material.specular: must be finite numbers",
        ),
        (
            "[material]\nexponent = 20000",
            "material.exponent: must be between 0 and 10000, got 20000",
        ),
        (
            "[lighting]\nattenuation = [2, 1, 1]",
            "lighting.attenuation: each channel is the fraction of light kept per unit distance, between 0 and 1, got [2.0, 1.0, 1.0]",
        ),
        (
            "[[light]]\nintensity = -1",
            "light[0].intensity: must be between 0 and 1e6, got -1",
        ),
        (
            "[[light]]\ncolor = [2e6, 0, 0]",
            "light[0].color: colour components must be between 0 and 1e6, got [2000000.0, 0.0, 0.0]",
        ),
        (
            "[[light]]\nradius = 45",
            "light[0].radius: a directional light's radius is an angle in degrees, from 0 up to 45, got 45",
        ),
        (
            "[[light]]\ntype = \"point\"\nradius = 2e6",
            "light[0].radius: must be between 0 and 1e6 scene units, got 2000000",
        ),
        (
            "[[light]]\ndirection = [0, 0, 0]",
            "light[0].direction: must not be zero",
        ),
        (
            "[[light]]\ndirection = [0, nan, 0]",
            "light[0].direction: must be finite numbers",
        ),
        (
            "[[light]]\ntype = \"point\"\ndirection = [0, 1, 0]",
            "light[0].direction: a point light has no direction (use `position`, or `type = \"directional\"`)",
        ),
        (
            "[[light]]\nposition = [0, 1, 0]",
            "light[0].position: a directional light has no position (use `direction`, or `type = \"point\"`)",
        ),
        (
            "[[light]]\ntype = \"point\"\nposition = [0, inf, 0]",
            "light[0].position: must be finite numbers",
        ),
        ("[clip]\nnormal = [0, 0, 0]", "ok"),
        (
            "[clip]\nenabled = true\nnormal = [0, 0, 0]",
            "clip.normal: must not be zero",
        ),
        (
            "[clip]\nenabled = true\noffset = inf",
            "clip.offset: must be a finite number",
        ),
        (
            "[orbit_trap]\npoint = [nan, 0, 0]",
            "orbit_trap.point: must be finite numbers",
        ),
        (
            "[orbit_trap]\nscale = 0",
            "orbit_trap.scale: must be above 0 and at most 1e6, got 0",
        ),
        (
            "[orbit_trap]\nblend = 2",
            "orbit_trap.blend: must be between 0 and 1, got 2",
        ),
        (
            "[orbit_trap]\npalette = { a = [2e6, 0, 0] }",
            "orbit_trap.palette.a: each component must be between -1e6 and 1e6, got [2000000.0, 0.0, 0.0]",
        ),
        (
            "[orbit_trap.palette]\nd = [0, -inf, 0]",
            "orbit_trap.palette.d: must be finite numbers",
        ),
        (
            "[background]\ntop = [-1, 0, 0]",
            "background.top: colour components must be between 0 and 1e6, got [-1.0, 0.0, 0.0]",
        ),
        (
            "[background]\ncolor = [0, 0, 1e7]",
            "background.color: colour components must be between 0 and 1e6, got [0.0, 0.0, 10000000.0]",
        ),
        (
            "[output]\nbit_depth = 12",
            "output.bit_depth: must be 8 or 16, got 12",
        ),
        (
            "version = 2",
            "version: this Marcher reads scene format version 1, the file has 2",
        ),
    ];
    for (src, want) in cases {
        assert_eq!(judged(src), want, "{src}");
    }
    let mut many = Scene {
        lights: vec![marcher_core::scene::Light::default(); 65],
        ..Scene::default()
    };
    let v = validate(&many).unwrap_err();
    assert_eq!(
        (v.field.as_str(), v.message.as_str()),
        ("light[64]", "at most 64 lights, and the scene has 65")
    );
    many.lights.truncate(64);
    assert_eq!(validate(&many), Ok(()));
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
        Err(SceneError::Input(input::InputError::Io { .. }))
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

mod legacy_files {
    use super::*;
    use std::path::PathBuf;

    struct Dir(PathBuf);

    impl Dir {
        fn new(name: &str) -> Self {
            let d =
                std::env::temp_dir().join(format!("marcher-legacy-{}-{name}", std::process::id()));
            std::fs::create_dir_all(&d).unwrap();
            Dir(d)
        }
        fn file(&self, name: &str, text: &str) -> PathBuf {
            let p = self.0.join(name);
            std::fs::write(&p, text).unwrap();
            p
        }
    }

    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    const SCENE: &str = "CAMERA: (0, 0, 2), (0.8, 0, 0), (0, 0.6, 0), 1.5\nLIGHT: (2, 3, 4), (1, 1, 1), 0\nSP: (0.1, 0.1, 0.1), (0.8, 0.5, 0.3), 0.5, 40\nATTENUATION: (1, 1, 1)\n";

    fn read(d: &Dir, config: &str) -> Result<Scene, SceneError> {
        d.file("scene.txt", SCENE);
        load(&d.file("Configuration.txt", config))
    }

    #[test]
    fn every_syntax_variant_reads_to_the_same_scene() {
        let d = Dir::new("variants");
        let canonical = "Scene: scene.txt\nWindowSize: 320 240\nShadow: 1\nDistanceEstimator: 3\nFractalC: -0.2, 0.6, 0.2, 0.2\nRotationBF: (0, 0, 0)\n";
        let want = read(&d, canonical).unwrap();
        let variants = [
            "Scene scene.txt\nWindowSize 320 240\nShadow 1\nDistanceEstimator 3\nFractalC -0.2 0.6 0.2 0.2\nRotationBF 0 0 0\n",
            "scene: scene.txt\r\nwindowsize: (320, 240)\r\nSHADOW: 1\r\ndistanceestimator: 3\r\nfractalc: (-0.2, 0.6, 0.2, 0.2)\r\nrotationbf: 0, 0, 0\r\n",
            "# a comment\n\nFractalC: -0.2, 0.6, 0.2, 0.2 // trailing comment\nDistanceEstimator: 3\nShadow: 1\n  WindowSize: 320x240\nScene: scene.txt\n",
        ];
        for v in variants {
            assert_eq!(read(&d, v).unwrap(), want, "variant:\n{v}");
        }
        // FractalC with two numbers is the complex c = re + im·i.
        let two = read(
            &d,
            "Scene: scene.txt\nDistanceEstimator: 3\nFractalC: -0.8, 0.156\n",
        )
        .unwrap();
        assert_eq!(
            two.fractal.get("c"),
            Some(marcher_core::params::ParamValue::Vector(vec![
                -0.8, 0.156, 0.0, 0.0
            ]))
        );
    }

    #[test]
    fn the_camera_model_puts_the_eye_behind_the_image_plane() {
        let d = Dir::new("camera");
        let s = read(&d, "Scene: scene.txt\nWindowSize: 640 480\n").unwrap();
        assert_eq!(s.camera.target, [0.0, 0.0, 2.0]);
        assert!((s.camera.eye[2] - 3.5).abs() < 1e-9, "{:?}", s.camera.eye);
        let fov = 2.0 * (0.6f64 / 1.5).atan().to_degrees();
        assert!((s.camera.fov_y_deg - fov).abs() < 1e-9);
        assert_eq!(s.lights.len(), 1);
        assert_eq!(s.lights[0].position, Some([2.0, 3.0, 4.0]));
        assert_eq!(s.material.diffuse, [0.8, 0.5, 0.3]);
    }

    #[test]
    fn unknown_keys_are_warnings_with_their_line() {
        let d = Dir::new("unknown");
        d.file("scene.txt", SCENE);
        let p = d.file("Configuration.txt", "Scene: scene.txt\nFancyKey: 3\n");
        let l = load_with_notes(&p).unwrap();
        assert_eq!(l.warnings.len(), 1);
        assert_eq!(l.warnings[0].line, 2);
        assert!(l.warnings[0].message.contains("FancyKey"));
    }

    #[test]
    fn malformed_files_name_the_line_and_the_key() {
        let d = Dir::new("bad");
        let cases = [
            (
                "Scene: scene.txt\nShadow:\n",
                ":2:1: Shadow: expected 0 or 1, got no value",
            ),
            (
                "Scene: scene.txt\nEpsilonOfDistanceEstimator: 1.2.3\n",
                ":2:1: EpsilonOfDistanceEstimator: `1.2.3` is not a number",
            ),
            (
                "Scene: scene.txt\n\nDistanceEstimator: 7\n",
                ":3:1: DistanceEstimator: expected 0 (tetrahedron)",
            ),
            (
                "Scene: missing.txt\n",
                ":1:1: Scene: cannot read the scene file",
            ),
            (
                "Scene: scene.txt\nActivateOT: 1\nOTType: 4\n",
                ":3:1: OTType: cannot read texture",
            ),
            (
                "Scene: scene.txt\nFractalC: 1, 2, 3\n",
                ":2:1: FractalC: expected 2 numbers (re, im) or 4",
            ),
        ];
        for (text, want) in cases {
            let e = read(&d, text).unwrap_err().to_string();
            assert!(e.contains(want), "{text:?} gave {e}");
        }
        d.file(
            "bom_scene.txt",
            "\u{feff}CAMERA: (0, 0, 3), (1, 0, 0), (0, 1, 0), 0\n",
        );
        let e = load(&d.file("c3.txt", "Scene: bom_scene.txt\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bom_scene.txt:1:1: CAMERA: expected a positive eye length"),
            "{e}"
        );
        d.file("sp_scene.txt", "// x\nCAMERA: (0, 0, 2), (0.8, 0, 0), (0, 0.6, 0), 1.5\n\nSP: (0,0,0), (1,1,1), 0.5, -3\n");
        let e = load(&d.file("c4.txt", "Scene: sp_scene.txt\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("sp_scene.txt:4:1: material.exponent: must be between"),
            "{e}"
        );
        d.file("bad_scene.txt", "CAMERA: (0, 0, 2), (1, 0, 0)\n");
        let e = load(&d.file("c2.txt", "Scene: bad_scene.txt\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bad_scene.txt:1:1: CAMERA: expected a position"),
            "{e}"
        );
    }

    #[test]
    fn the_seeds_keys_are_held_to_the_limits_of_the_fields_they_set() {
        let d = Dir::new("limits");
        let cases = [
            (
                "WindowSize: 0 600",
                "WindowSize: expected a width and a height from 1 to 65535, got 0 600",
            ),
            (
                "AntialiasingSideSamples: 33",
                "AntialiasingSideSamples: expected a whole number from 1 to 32, got 33",
            ),
            (
                "RayMarchingIterations: 0",
                "RayMarchingIterations: expected a whole number from 1 to 1000000, got 0",
            ),
            (
                "EpsilonOfDistanceEstimator: 2",
                "EpsilonOfDistanceEstimator: expected a number above 0 and at most 1, got 2",
            ),
            (
                "ActivateOT: 1\nOTType: 5",
                "OTType: expected an orbit-trap type from 0 to 4, got 5",
            ),
        ];
        for (line, want) in cases {
            let e = read(&d, &format!("Scene: scene.txt\n{line}\n"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(want), "{line:?} gave {e}");
        }
        let s = read(&d, "Scene: scene.txt\nWindowSize: 65535 1\nAntialiasingSideSamples: 32\nRayMarchingIterations: 1000000\nEpsilonOfDistanceEstimator: 1\nActivateOT: 1\nOTType: 3\n").unwrap();
        assert_eq!(
            (s.image.width, s.image.samples, s.march.max_steps),
            (65535, 32, 1_000_000)
        );
        assert_eq!(s.orbit_trap.mode, marcher_core::scene::TrapMode::Point);

        let light = "LIGHT: (2, 3, 4), (1, 1, 1), -0.5\n";
        d.file("lights.txt", &light.repeat(64));
        let s = load(&d.file("c64.txt", "Scene: lights.txt\n")).unwrap();
        assert_eq!(s.lights.len(), 64);
        assert_eq!(
            s.lights[0].radius, 0.0,
            "a negative radius is a hard shadow"
        );
        assert_eq!(s.lights[0].intensity, 1.0);
        d.file("lights.txt", &light.repeat(65));
        let e = load(&d.file("c65.txt", "Scene: lights.txt\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("lights.txt:65:1: LIGHT: at most 64 lights, and this is light 65"),
            "{e}"
        );
    }

    #[test]
    fn files_are_told_apart_by_content() {
        assert!(legacy::is_legacy("// x\nScene: a.txt\n"));
        assert!(legacy::is_legacy("CAMERA: (0,0,2), (1,0,0), (0,1,0), 1\n"));
        assert!(!legacy::is_legacy("[fractal]\ntype = \"quat_julia\"\n"));
        assert!(!legacy::is_legacy("version = 1\n"));
    }
}

#[test]
fn nested_arrays_dotted_keys_and_inline_tables_are_located() {
    let src = "[fractal]\ntype = \"union\"\n[[fractal.member]]\ntype = \"union\"\n[[fractal.member.member]]\ntype = \"sphere\"\n[[fractal.member.member]]\ntype = \"sphere\"\n[[fractal.member]]\ntype = \"union\"\n[[fractal.member.member]]\ntype = \"quat_julia\"\niterations = 0\n";
    let e = err(src);
    assert!(
        e.starts_with("s.toml:13:1: fractal.member[1].member[0].iterations: must be"),
        "{e}"
    );
    let e = err("[image]\nwidth = 10\ncamera.fov_y_deg = 5\n");
    assert!(
        e.starts_with("s.toml:3:1: image.camera: unknown field"),
        "{e}"
    );
    let e = err("camera = { eye = [0, 0, 3], bogus = 1 }\n");
    assert!(e.contains("camera.bogus: unknown field"), "{e}");
}

#[test]
fn precision_is_read_and_checked() {
    use marcher_core::scene::{MarchMethod, Precision};
    let s = from_toml_str("[march]\nprecision = \"f64\"\n", "s.toml").unwrap();
    assert_eq!(s.march.precision, Precision::F64);
    assert_eq!(from_toml_str(&to_toml_string(&s), "rt.toml").unwrap(), s);
    assert_eq!(Scene::default().march.precision, Precision::F32);
    let e = err("[march]\nprecision = \"f16\"\n");
    assert!(e.starts_with("s.toml:2:13: march.precision: "), "{e}");
    assert!(
        e.contains("f32") && e.contains("f64"),
        "names the choices: {e}"
    );
    let e = err("[march]\nmethod = \"brute\"\nprecision = \"f64\"\n");
    assert!(
        e.starts_with("s.toml:3:1: march.precision: \"f64\" needs method = \"sphere\""),
        "{e}"
    );
    let ok = from_toml_str("[march]\nmethod = \"brute\"\n", "s.toml").unwrap();
    assert_eq!(ok.march.method, MarchMethod::Brute);
}

#[test]
fn an_environment_map_is_read_beside_its_scene_and_a_bad_one_is_refused_at_its_line() {
    let dir = std::env::temp_dir().join(format!("marcher-env-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A 4×2 Radiance HDR, flat RGBE scanlines: the top row bright, the bottom dark.
    let mut hdr = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 4\n".to_vec();
    for _ in 0..4 {
        hdr.extend_from_slice(&[128, 128, 128, 130]); // 2.0
    }
    for _ in 0..4 {
        hdr.extend_from_slice(&[128, 128, 128, 126]); // 0.125
    }
    std::fs::write(dir.join("sky.hdr"), &hdr).unwrap();
    let text = "[fractal]\ntype = \"sphere\"\n[background]\nenvironment = \"sky.hdr\"\n";
    let scene = parse(text, "scene.toml", Some(&dir)).unwrap_or_else(|e| panic!("{e}"));
    let map = scene.background.environment_image.as_ref().expect("loaded");
    let texels = map.texture().texels();
    assert_eq!(map.texture().size(), (4, 2));
    assert!(
        (texels[0].x - 2.0).abs() < 0.01 && (texels[7].x - 0.125).abs() < 0.001,
        "{texels:?}"
    );
    assert!(
        scene
            .background
            .environment
            .as_deref()
            .unwrap()
            .ends_with("sky.hdr")
    );
    // Missing, or not an image: the field and the line, with the file.
    let e = parse(
        "[background]\nenvironment = \"none.hdr\"\n",
        "scene.toml",
        Some(&dir),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(":2:")
            && e.contains("background.environment: cannot read environment map")
            && e.contains("none.hdr"),
        "{e}"
    );
    std::fs::write(dir.join("junk.hdr"), b"not an image").unwrap();
    let e = parse(
        "[background]\nenvironment = \"junk.hdr\"\n",
        "scene.toml",
        Some(&dir),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("background.environment"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
