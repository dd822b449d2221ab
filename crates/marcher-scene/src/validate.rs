//! Range and consistency checks with the field's path, for readable messages. Each field
//! is checked against its description in [`crate::schema`] (range, finiteness, choice, and
//! where it applies); the rules between fields are written out here.

use crate::schema::{self, Check, Field, Section, Table, Value};
use marcher_core::Scene;
use marcher_core::scene::{MarchMethod, Precision, RenderMode};

/// A field that fails its check.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Dotted path: `camera.fov_y_deg`, `light[1].radius`.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

fn fail<T>(field: impl Into<String>, message: impl Into<String>) -> Result<T, Violation> {
    Err(Violation {
        field: field.into(),
        message: message.into(),
    })
}

fn len(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Checks every field of `scene`, a table at a time in the documentation's order: each
/// field against its description, then the rules between the table's fields. The first
/// violation is returned.
pub fn validate(scene: &Scene) -> Result<(), Violation> {
    for table in schema::TABLES {
        match table {
            Table::Scene(section) => {
                fields(section, scene, section.name)?;
                match section.name {
                    "camera" => camera(&scene.camera)?,
                    "march" => {
                        march(&scene.march)?;
                        render(scene)?;
                    }
                    _ => {}
                }
            }
            Table::Light(section) => {
                for (i, light) in scene.lights.iter().enumerate() {
                    fields(section, light, &format!("{}[{i}]", section.name))?;
                }
            }
        }
    }
    Ok(())
}

/// Every field of `section` in `s`, named as fields of `table` (`camera`, `light[1]`).
fn fields<S>(section: &Section<S>, s: &S, table: &str) -> Result<(), Violation> {
    for field in section.fields {
        check(field, s, || schema::field_path(table, field.key))?;
    }
    Ok(())
}

/// One field of `s` against its description; `path` names it.
fn check<S>(field: &Field<S>, s: &S, path: impl Fn() -> String) -> Result<(), Violation> {
    if !field.applies(s) {
        let set = matches!(&field.value, Value::Optional { lens, .. } if (lens.get)(s).is_some());
        return match field.only.as_ref().and_then(|o| o.refused) {
            Some(message) if set => fail(path(), message),
            _ => Ok(()),
        };
    }
    match &field.value {
        Value::Integer(l) => scalar(field, f64::from(*(l.get)(s)), path),
        Value::Number(l) => scalar(field, *(l.get)(s), path),
        Value::Triple { lens, .. } => triple(field, *(lens.get)(s), path),
        Value::Optional { lens, .. } => match (lens.get)(s) {
            Some(v) => triple(field, *v, path),
            None => Ok(()),
        },
        Value::Tables(count) => tables(field, count(s), path),
        Value::Switch(_) | Value::Choice(_) | Value::Path(_) => Ok(()),
    }
}

/// A number against its field's check.
fn scalar<S>(field: &Field<S>, x: f64, path: impl Fn() -> String) -> Result<(), Violation> {
    let ok = match field.check {
        Check::Any => true,
        Check::Finite | Check::Direction => x.is_finite(),
        Check::Range(r) => r.contains(x),
        Check::OneOf(values) => values.contains(&x),
    };
    if ok {
        Ok(())
    } else {
        fail(path(), field.refusal(&x.to_string()))
    }
}

/// Three numbers against their field's check: finite first, then the check.
fn triple<S>(field: &Field<S>, v: [f64; 3], path: impl Fn() -> String) -> Result<(), Violation> {
    if field.check == Check::Any {
        return Ok(());
    }
    if !v.iter().all(|x| x.is_finite()) {
        return fail(path(), "must be finite numbers");
    }
    let ok = match field.check {
        Check::Direction => len(v) >= 1e-9,
        Check::Range(r) => v.iter().all(|&x| r.contains(x)),
        Check::OneOf(values) => v.iter().all(|x| values.contains(x)),
        Check::Any | Check::Finite => true,
    };
    if ok {
        Ok(())
    } else {
        fail(path(), field.refusal(&format!("{v:?}")))
    }
}

/// The number of tables of an array: too many are named by the first one too many
/// (`light[64]`), so that the message points at its table.
fn tables<S>(field: &Field<S>, n: usize, path: impl Fn() -> String) -> Result<(), Violation> {
    match field.valid_range() {
        Some(r) if !r.contains(n as f64) => {
            let at = if n as f64 > r.max {
                format!("{}[{}]", path(), r.max)
            } else {
                path()
            };
            fail(at, field.refusal(&n.to_string()))
        }
        _ => Ok(()),
    }
}

/// `[camera]`: a view direction and an up vector that make a frame.
fn camera(cam: &marcher_core::scene::CameraSpec) -> Result<(), Violation> {
    let view = [
        cam.target[0] - cam.eye[0],
        cam.target[1] - cam.eye[1],
        cam.target[2] - cam.eye[2],
    ];
    if len(view) < 1e-9 {
        return fail("camera.target", "must differ from camera.eye");
    }
    let cross = [
        view[1] * cam.up[2] - view[2] * cam.up[1],
        view[2] * cam.up[0] - view[0] * cam.up[2],
        view[0] * cam.up[1] - view[1] * cam.up[0],
    ];
    if len(cross) <= 1e-6 * len(view) * len(cam.up).max(1e-300) {
        return fail(
            "camera.up",
            "must not be zero or parallel to the view direction (target − eye)",
        );
    }
    Ok(())
}

/// `[march]`: double precision only for sphere tracing.
fn march(m: &marcher_core::scene::MarchSpec) -> Result<(), Violation> {
    if m.precision == Precision::F64 && m.method != MarchMethod::Sphere {
        return fail(
            "march.precision",
            "\"f64\" needs method = \"sphere\" (the methods without a distance estimate \
             trace in f32)",
        );
    }
    Ok(())
}

/// `[render]`: the path tracer marches by the distance estimate.
fn render(scene: &Scene) -> Result<(), Violation> {
    if scene.render.mode == RenderMode::Path && scene.march.method != MarchMethod::Sphere {
        return fail(
            "render.mode",
            "\"path\" needs march.method = \"sphere\" (path tracing follows rays by the \
             distance estimate)",
        );
    }
    Ok(())
}
