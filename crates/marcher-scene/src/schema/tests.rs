use super::*;
use marcher_core::scene::LightKind;
use std::collections::BTreeSet;

/// The path of every described field, a light's fields as `light[].radius`.
fn every_path() -> Vec<String> {
    let mut out = Vec::new();
    for table in TABLES {
        match table {
            Table::Scene(s) => out.extend(s.fields.iter().map(|f| field_path(s.name, f.key))),
            Table::Light(s) => out.extend(s.fields.iter().map(|f| format!("light[].{}", f.key))),
        }
    }
    out
}

/// The leaf keys of a scene's TOML (`camera.eye`, `light[].radius`), `[fractal]` aside.
fn written_paths(table: &toml::Table, prefix: &str, out: &mut BTreeSet<String>) {
    for (key, value) in table {
        let path = field_path(prefix, key);
        match value {
            _ if path == "fractal" => {}
            toml::Value::Table(t) => written_paths(t, &path, out),
            toml::Value::Array(items) if items.iter().all(toml::Value::is_table) => {
                out.insert(path.clone());
                for item in items {
                    written_paths(item.as_table().unwrap(), &format!("{path}[]"), out);
                }
            }
            _ => {
                out.insert(path);
            }
        }
    }
}

/// A scene that writes every field: each optional one set, a light of each kind.
fn full_scene() -> Scene {
    let mut scene = Scene {
        lights: vec![
            Light {
                direction: Some([1.0, 2.0, 3.0]),
                ..Light::default()
            },
            Light {
                kind: LightKind::Point,
                position: Some([1.0, 2.0, 3.0]),
                ..Light::default()
            },
        ],
        ..Scene::default()
    };
    scene.background.top = Some([0.5, 0.5, 0.5]);
    scene.orbit_trap.texture = Some("t.png".into());
    scene.background.environment = Some("sky.hdr".into());
    scene
}

#[test]
fn every_key_a_scene_file_writes_is_described_and_nothing_else() {
    let text = crate::to_toml_string(&full_scene());
    let mut written = BTreeSet::new();
    written_paths(&text.parse().unwrap(), "", &mut written);
    let described: BTreeSet<String> = every_path().into_iter().collect();
    let missing: Vec<_> = written.difference(&described).collect();
    let stale: Vec<_> = described.difference(&written).collect();
    assert!(
        missing.is_empty(),
        "fields without a description: {missing:?}"
    );
    assert!(stale.is_empty(), "descriptions of no field: {stale:?}");
}

/// The TOML value at `path` (`light[].radius` in the first light) of `scene` as written.
fn written_value(scene: &Scene, path: &str) -> toml::Value {
    let text = crate::to_toml_string(scene);
    let mut here = toml::Value::Table(text.parse().unwrap());
    for key in path.split('.') {
        here = match key.strip_suffix("[]") {
            Some(array) => here[array][0].clone(),
            None => here[key].clone(),
        };
    }
    here
}

/// Sets `field` of `s` to a value of its shape that no default has, and says how the
/// scene file writes it; a choice is set to each of its names in turn by `each_name`.
fn probe<S>(field: &Field<S>, s: &mut S) -> Option<toml::Value> {
    let triple = |v: [f64; 3]| toml::Value::Array(v.map(toml::Value::Float).into());
    Some(match &field.value {
        Value::Integer(l) => {
            *(l.get_mut)(s) = 7;
            toml::Value::Integer(7)
        }
        Value::Number(l) => {
            *(l.get_mut)(s) = 0.375;
            toml::Value::Float(0.375)
        }
        Value::Switch(l) => {
            let b = !*(l.get)(s);
            *(l.get_mut)(s) = b;
            toml::Value::Boolean(b)
        }
        Value::Triple { lens, .. } => {
            *(lens.get_mut)(s) = [0.125, 0.25, 0.5];
            triple([0.125, 0.25, 0.5])
        }
        Value::Optional { lens, .. } => {
            *(lens.get_mut)(s) = Some([0.125, 0.25, 0.5]);
            triple([0.125, 0.25, 0.5])
        }
        Value::Path(l) => {
            *(l.get_mut)(s) = Some("probe.png".into());
            toml::Value::String("probe.png".into())
        }
        Value::Choice(_) | Value::Tables(_) => return None,
    })
}

/// Each of `fields`, in the part of a scene that `place` gives, set through its
/// description, is written at its path (`light[].radius` for the first light); each name
/// of a choice reads back as that name.
fn check_places<S>(fields: &[Field<S>], table: &str, place: fn(&mut Scene) -> &mut S) {
    for field in fields {
        let path = field_path(table, field.key);
        let mut scene = full_scene();
        if let Value::Choice(c) = &field.value {
            for &name in c.names {
                (c.set)(place(&mut scene), name);
                let want = toml::Value::String(name.into());
                assert_eq!(written_value(&scene, &path), want, "{path}");
                let mut read: Scene = toml::from_str(&crate::to_toml_string(&scene)).unwrap();
                assert_eq!((c.get)(place(&mut read)), name, "{path}");
            }
        } else if let Some(want) = probe(field, place(&mut scene)) {
            assert_eq!(written_value(&scene, &path), want, "{path}");
        }
    }
}

#[test]
fn each_description_reads_and_writes_the_field_its_path_names() {
    for table in TABLES {
        match table {
            Table::Scene(s) => check_places(s.fields, s.name, |s| s),
            Table::Light(s) => check_places(s.fields, "light[]", |s| &mut s.lights[0]),
        }
    }
}

#[test]
fn limits_are_written_as_the_messages_and_documentation_write_them() {
    assert_eq!(format_number(1e6, false, "-"), "1e6");
    assert_eq!(format_number(-1e9, false, "−"), "−1e9");
    assert_eq!(format_number(1e6, true, "-"), "1000000");
    assert_eq!(format_number(10_000.0, false, "-"), "10000");
    assert_eq!(format_number(0.01, false, "-"), "0.01");
    assert_eq!(Range::closed(1.0, 32.0).phrase(true), "between 1 and 32");
    assert_eq!(
        Range::above(0.0, 1e9).phrase(false),
        "above 0 and at most 1e9"
    );
    assert_eq!(
        Range::below(1.0, 2.0).phrase(false),
        "at least 1 and below 2"
    );
    assert_eq!(
        Range::open(0.0, 179.0).phrase(false),
        "between 0 and 179 (exclusive)"
    );
    let fov = scene_field("camera.fov_y_deg");
    assert_eq!(
        fov.doc_text(),
        "Vertical field of view in degrees, strictly between 0 and 179."
    );
    assert_eq!(
        fov.refusal("NaN"),
        "must be between 0 and 179 degrees (exclusive), got NaN"
    );
    let depth = scene_field("output.bit_depth");
    assert_eq!(
        depth.doc_text(),
        "Bits per channel of the RGB PNG: 8 or 16."
    );
    assert_eq!(depth.refusal("12"), "must be 8 or 16, got 12");
    assert_eq!(
        scene_field("orbit_trap.palette.b").doc_text(),
        "Amplitude b of the palette; each component between −1e6 and 1e6."
    );
}

#[test]
fn ranges_hold_the_interval_they_name() {
    let r = Range::below(1.0, 2.0);
    assert!(r.contains(1.0) && r.contains(1.999) && !r.contains(2.0) && !r.contains(f64::NAN));
    let r = Range::above(0.0, 1.0);
    assert!(!r.contains(0.0) && r.contains(1.0) && !r.contains(1.5));
    assert!(Range::closed(0.0, 64.0).contains(64.0) && !Range::open(0.0, 179.0).contains(179.0));
}

/// Whether `text` names a limit (`{min}`, `{max}`, `{range}`).
fn names_a_limit(text: &str) -> bool {
    ["{min}", "{max}", "{range}"]
        .iter()
        .any(|p| text.contains(p))
}

/// What is wrong with `field`'s description as a whole, if anything.
fn inconsistency<S>(field: &Field<S>) -> Option<&'static str> {
    let bounded = matches!(field.check, Check::Range(_) | Check::OneOf(_));
    let triple = matches!(field.value, Value::Triple { .. } | Value::Optional { .. });
    let numeric = triple || matches!(field.value, Value::Integer(_) | Value::Number(_));
    let refuses = field.only.as_ref().is_some_and(|o| o.refused.is_some());
    if !bounded && (names_a_limit(field.doc) || field.message.is_some_and(names_a_limit)) {
        Some("its texts name limits it does not have")
    } else if field.doc.contains("{got}") {
        Some("its documentation names a refused value")
    } else if field.check != Check::Any && !numeric && !matches!(field.value, Value::Tables(_)) {
        Some("it checks a value that has no numbers")
    } else if field.check == Check::Direction && !triple {
        Some("a direction is three numbers")
    } else if refuses && !matches!(field.value, Value::Optional { .. }) {
        Some("only a field that may be left out can be refused where it does not apply")
    } else {
        None
    }
}

/// What is wrong with `field`'s widget range, if anything: it must lie inside the valid
/// range (strictly inside at an open end), and be given where the valid one has an open end.
fn widget_fault<S>(field: &Field<S>) -> Option<String> {
    let valid = field.valid_range()?;
    let Some((lo, hi)) = field.widget_range() else {
        return Some("an open range needs a ui range".into());
    };
    (!(valid.contains(lo) && valid.contains(hi) && lo < hi))
        .then(|| format!("the ui range {lo}..={hi} leaves the valid range {valid:?}"))
}

#[test]
fn descriptions_are_consistent_and_widgets_stay_inside_the_valid_ranges() {
    fn each<S>(section: &Section<S>) {
        for f in section.fields {
            let name = field_path(section.name, f.key);
            assert_eq!(inconsistency(f), None, "{name}");
            assert_eq!(widget_fault(f), None, "{name}");
        }
    }
    for table in TABLES {
        match table {
            Table::Scene(s) => each(s),
            Table::Light(s) => each(s),
        }
    }
}

#[test]
fn every_seed_range_lies_inside_its_fields_range() {
    let mut seen = 0;
    for table in TABLES {
        if let Table::Scene(s) = table {
            for f in s.fields.iter().filter(|f| f.seed.is_some()) {
                let (seed, valid) = (f.seed.unwrap(), f.valid_range().expect("a range"));
                assert!(
                    valid.contains(seed.max) && seed.min >= valid.min,
                    "{}",
                    f.key
                );
                seen += 1;
            }
        }
    }
    assert_eq!(seen, 1, "march.epsilon, for EpsilonOfDistanceEstimator");
}

#[test]
fn a_key_with_two_entries_has_one_for_each_kind_of_light() {
    let directional = Light::default();
    let point = Light {
        kind: LightKind::Point,
        ..Light::default()
    };
    let (d, p) = (
        LIGHT.field("radius", &directional).unwrap(),
        LIGHT.field("radius", &point).unwrap(),
    );
    assert_eq!(d.valid_range(), Some(Range::below(0.0, 45.0)));
    assert_eq!(p.valid_range(), Some(Range::closed(0.0, 1e6)));
    assert!(LIGHT.field("position", &directional).is_none());
}

#[test]
fn the_documentation_joins_the_entries_of_one_key_into_one_row() {
    let table = markdown_table(&Table::Light(&LIGHT));
    let radius: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with("| `radius`"))
        .collect();
    assert_eq!(
        radius,
        [
            "| `radius` | number | `0.0` | Soft shadows; 0 gives hard shadows. Point light: its \
          radius in scene units, 0–1e6. Directional light: its angular radius in degrees, 0 up \
          to (not including) 45. |"
        ]
    );
    assert!(table.contains("| `type` | `\"directional\"` \\| `\"point\"` | `\"directional\"` |"));
    assert!(
        table.contains("| `direction` | 3 numbers | `[0.5, 0.8, 0.6]` |"),
        "{table}"
    );
}

/// `docs/scene-format.md`, from the crate's folder.
fn docs_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/scene-format.md")
}

#[test]
fn the_field_tables_of_the_documentation_are_generated_from_the_descriptions() {
    let path = docs_path();
    let text = std::fs::read_to_string(&path).unwrap();
    let fresh = update_docs(&text).unwrap_or_else(|e| panic!("docs/scene-format.md: {e}"));
    if fresh == text {
        return;
    }
    if std::env::var_os("MARCHER_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&path, fresh).unwrap();
        return;
    }
    panic!(
        "docs/scene-format.md's field tables differ from the descriptions in \
         crates/marcher-scene/src/schema/fields.rs; write them anew with \
         `MARCHER_BLESS=1 cargo test -p marcher-scene --lib schema` (the prose around them stays)"
    );
}

#[test]
fn a_missing_or_unterminated_table_is_named() {
    let e = update_docs("# nothing marked\n").unwrap_err();
    assert!(e.contains("<!-- schema: top level -->"), "{e}");
    let e = update_docs("<!-- schema: top level -->\n| old |\n").unwrap_err();
    assert!(e.contains("has no `<!-- /schema -->`"), "{e}");
}
