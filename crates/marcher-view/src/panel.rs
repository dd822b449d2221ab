//! The side panel. The fractal's parameters are generated from the formulas' metadata
//! (`ParamInfo`: name, kind, range, doc line as tooltip), so a new formula appears here
//! without a line of viewer code; the rest of the scene (camera, material, lights, orbit
//! trap, march settings) is the one fixed scene model.

use eframe::egui::{self, ComboBox, DragValue, Slider, Ui};
use marcher_core::FORMULAS;
use marcher_core::Fractal;
use marcher_core::fractal::combine::{Combination, Member, Operation, Transform};
use marcher_core::normal::NormalMethod;
use marcher_core::params::{ParamInfo, ParamKind, ParamValue};
use marcher_core::scene::{
    Background, CameraSpec, EpsilonMode, Image, Light, LightKind, Lighting, MarchMethod, MarchSpec,
    Material, OrbitTrap, Precision, Scene, SpecularModel, TrapMode,
};

/// Most `max_samples` the viewer's refinement offers.
pub const MAX_PREVIEW_SAMPLES: u32 = 8;

/// Settings of the viewer itself (not part of the scene).
#[derive(Clone, Debug)]
pub struct ViewSettings {
    /// N of the last antialiased pass.
    pub max_samples: u32,
}

/// Text for the window's fonts, which have no arrows: `z ← z² + c` reads `z := z² + c`.
pub fn displayable(text: &str) -> String {
    text.replace('←', ":=")
}

/// Whether a float parameter's slider should be logarithmic.
fn logarithmic(min: f64, max: f64) -> bool {
    min > 0.0 && max / min >= 1000.0
}

/// A widget for one parameter of the metadata; returns the new value if it was changed.
pub fn param_widget(ui: &mut Ui, info: &ParamInfo, value: &ParamValue) -> Option<ParamValue> {
    let (min, max) = (info.min, info.max);
    match (info.kind, value) {
        (ParamKind::Float, ParamValue::Float(v)) => {
            let mut x = *v;
            let r = ui.add(
                Slider::new(&mut x, min..=max)
                    .logarithmic(logarithmic(min, max))
                    .clamping(egui::SliderClamping::Always),
            );
            r.changed().then_some(ParamValue::Float(x))
        }
        (ParamKind::Int, ParamValue::Int(v)) => {
            let mut x = *v;
            let r = ui.add(
                Slider::new(&mut x, min as i64..=max as i64)
                    .logarithmic(logarithmic(min.max(1.0), max))
                    .clamping(egui::SliderClamping::Always),
            );
            r.changed().then_some(ParamValue::Int(x))
        }
        (ParamKind::Bool, ParamValue::Bool(v)) => {
            let mut b = *v;
            ui.checkbox(&mut b, "")
                .changed()
                .then_some(ParamValue::Bool(b))
        }
        (ParamKind::Vector(_), ParamValue::Vector(xs)) => {
            let mut xs = xs.clone();
            let speed = ((max - min) * 1e-3).clamp(1e-4, 0.05);
            let mut changed = false;
            ui.horizontal(|ui| {
                for x in &mut xs {
                    changed |= ui
                        .add(
                            DragValue::new(x)
                                .range(min..=max)
                                .speed(speed)
                                .max_decimals(4),
                        )
                        .changed();
                }
            });
            changed.then_some(ParamValue::Vector(xs))
        }
        _ => {
            ui.label("(unsupported value)");
            None
        }
    }
}

/// The grid of a fractal's parameters; returns how many rows it drew (one per parameter)
/// and the message of a value the formula refused.
pub fn params_grid(ui: &mut Ui, id: &str, fractal: &mut Fractal) -> (usize, Option<String>) {
    let mut rows = 0;
    let mut error = None;
    egui::Grid::new(id)
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            for info in fractal.params() {
                let Some(value) = fractal.get(info.name) else {
                    continue;
                };
                ui.label(info.name)
                    .on_hover_text(displayable(info.doc.trim()));
                let r = ui.scope(|ui| param_widget(ui, info, &value));
                r.response.on_hover_text(displayable(info.doc.trim()));
                if let Some(new) = r.inner
                    && let Err(e) = fractal.set(info.name, &new)
                {
                    error = Some(format!("{}: {e}", info.name));
                }
                rows += 1;
                ui.end_row();
            }
        });
    (rows, error)
}

/// The formula selector; a new formula starts from its preset parameters.
pub fn formula_selector(ui: &mut Ui, id: &str, fractal: &mut Fractal, allow_combinations: bool) {
    let current = fractal.tag();
    ComboBox::from_id_salt(id)
        .selected_text(current)
        .show_ui(ui, |ui| {
            for f in FORMULAS {
                let is_combination = Operation::from_tag(f.tag).is_some();
                if is_combination && !allow_combinations {
                    continue;
                }
                let r = ui
                    .selectable_label(f.tag == current, f.tag)
                    .on_hover_text(displayable(f.summary));
                if r.clicked()
                    && f.tag != current
                    && let Some(new) = Fractal::from_tag(f.tag)
                {
                    *fractal = new;
                }
            }
        });
}

fn vec3(ui: &mut Ui, label: &str, v: &mut [f64; 3], speed: f64, range: (f64, f64)) {
    ui.label(label);
    ui.horizontal(|ui| {
        for x in v.iter_mut() {
            ui.add(
                DragValue::new(x)
                    .speed(speed)
                    .range(range.0..=range.1)
                    .max_decimals(4),
            );
        }
    });
    ui.end_row();
}

fn colour(ui: &mut Ui, label: &str, c: &mut [f64; 3]) {
    ui.label(label);
    let mut rgb = [c[0] as f32, c[1] as f32, c[2] as f32];
    ui.horizontal(|ui| {
        if ui.color_edit_button_rgb(&mut rgb).changed() {
            *c = rgb.map(|x| x as f64);
        }
        for x in c.iter_mut() {
            ui.add(
                DragValue::new(x)
                    .speed(0.005)
                    .range(0.0..=1e6)
                    .max_decimals(3),
            );
        }
    });
    ui.end_row();
}

fn combination(ui: &mut Ui, c: &Combination) -> (Option<Combination>, Option<String>) {
    let op = c.operation();
    let mut members: Vec<(Fractal, Transform)> = c
        .members()
        .iter()
        .map(|m| (m.fractal().clone(), *m.transform()))
        .collect();
    let before = members.clone();
    let mut error = None;
    let mut remove = None;
    for (i, (fractal, t)) in members.iter_mut().enumerate() {
        egui::CollapsingHeader::new(format!("member {} · {}", i + 1, fractal.tag()))
            .id_salt(("member", i))
            .default_open(i == 0)
            .show(ui, |ui| {
                formula_selector(ui, &format!("member-formula-{i}"), fractal, false);
                let (_, e) = params_grid(ui, &format!("member-params-{i}"), fractal);
                error = error.take().or(e);
                egui::Grid::new(("member-transform", i)).show(ui, |ui| {
                    let mut offset = t.offset.map(|x| x as f64);
                    vec3(ui, "offset", &mut offset, 0.01, (-1e4, 1e4));
                    t.offset = offset.map(|x| x as f32);
                    let mut rot = t.rotation_deg.map(|x| x as f64);
                    vec3(ui, "rotation °", &mut rot, 0.5, (-360.0, 360.0));
                    t.rotation_deg = rot.map(|x| x as f32);
                    ui.label("scale");
                    ui.add(DragValue::new(&mut t.scale).speed(0.01).range(1e-3..=1e3));
                    ui.end_row();
                });
                if ui.button("remove member").clicked() {
                    remove = Some(i);
                }
            });
    }
    if let Some(i) = remove {
        members.remove(i);
    }
    if ui.button("add member").clicked() {
        members.push((Fractal::default(), Transform::default()));
    }
    if members == before {
        return (None, error);
    }
    let members = members
        .into_iter()
        .map(|(f, t)| Member::new(f, t))
        .collect();
    match Combination::new(op, members) {
        Ok(c) => (Some(c), error),
        Err(e) => (None, Some(e)),
    }
}

/// The whole panel, one collapsible section after another; returns the message of a
/// refused edit, if any.
pub fn scene_panel(ui: &mut Ui, scene: &mut Scene, settings: &mut ViewSettings) -> Option<String> {
    let error = egui::CollapsingHeader::new("Fractal")
        .default_open(true)
        .show(ui, |ui| fractal_section(ui, &mut scene.fractal))
        .body_returned
        .flatten();
    egui::CollapsingHeader::new("Camera").show(ui, |ui| camera_section(ui, &mut scene.camera));
    egui::CollapsingHeader::new("Image")
        .show(ui, |ui| image_section(ui, &mut scene.image, settings));
    egui::CollapsingHeader::new("Material")
        .show(ui, |ui| material_section(ui, &mut scene.material));
    egui::CollapsingHeader::new("Lights").show(ui, |ui| {
        lights_section(ui, &mut scene.lighting, &mut scene.lights)
    });
    egui::CollapsingHeader::new("Colouring").show(ui, |ui| colouring_section(ui, scene));
    egui::CollapsingHeader::new("March").show(ui, |ui| march_section(ui, &mut scene.march));
    error
}

/// The formula, its summary and its parameters (a combination's members with theirs);
/// returns the message of a value the formula refused.
fn fractal_section(ui: &mut Ui, fractal: &mut Fractal) -> Option<String> {
    ui.horizontal(|ui| {
        ui.label("formula");
        formula_selector(ui, "formula", fractal, true);
    });
    ui.label(egui::RichText::new(displayable(fractal.info().summary)).weak());
    if let Fractal::Combine(c) = fractal {
        let (new, e) = combination(ui, c);
        if let Some(new) = new {
            *fractal = Fractal::Combine(new);
        }
        e
    } else {
        params_grid(ui, "params", fractal).1
    }
}

/// Eye, target, up and field of view.
fn camera_section(ui: &mut Ui, c: &mut CameraSpec) {
    egui::Grid::new("camera").num_columns(2).show(ui, |ui| {
        vec3(ui, "eye", &mut c.eye, 0.01, (-1e6, 1e6));
        vec3(ui, "target", &mut c.target, 0.01, (-1e6, 1e6));
        vec3(ui, "up", &mut c.up, 0.01, (-1e6, 1e6));
        ui.label("field of view °");
        // Logarithmic down to deep zooms, and only an edit clamps: a loaded 0.003° stays.
        ui.add(
            Slider::new(&mut c.fov_y_deg, 1e-6..=170.0)
                .logarithmic(true)
                .clamping(egui::SliderClamping::Edits),
        );
        ui.end_row();
    });
}

/// The exported picture's size and samples, and the preview's samples.
fn image_section(ui: &mut Ui, im: &mut Image, settings: &mut ViewSettings) {
    egui::Grid::new("image").num_columns(2).show(ui, |ui| {
        ui.label("size (export)").on_hover_text(
            "The picture's size when exported or rendered by `marcher render`; the view keeps its shape",
        );
        ui.horizontal(|ui| {
            ui.add(DragValue::new(&mut im.width).range(1..=65535));
            ui.label("×");
            ui.add(DragValue::new(&mut im.height).range(1..=65535));
        });
        ui.end_row();
        ui.label("samples (export)")
            .on_hover_text("N for N×N supersampling in the exported picture");
        ui.add(Slider::new(&mut im.samples, 1..=16));
        ui.end_row();
        ui.label("preview samples")
            .on_hover_text("The view refines up to N×N samples per pixel while nothing changes");
        ui.add(Slider::new(&mut settings.max_samples, 1..=MAX_PREVIEW_SAMPLES));
        ui.end_row();
    });
}

/// Colours, specular exponent and highlight model.
fn material_section(ui: &mut Ui, m: &mut Material) {
    egui::Grid::new("material").num_columns(2).show(ui, |ui| {
        colour(ui, "ambient", &mut m.ambient);
        colour(ui, "diffuse", &mut m.diffuse);
        colour(ui, "specular", &mut m.specular);
        ui.label("exponent");
        ui.add(Slider::new(&mut m.exponent, 0.0..=10000.0).logarithmic(true));
        ui.end_row();
        ui.label("highlight");
        ComboBox::from_id_salt("specular-model")
            .selected_text(format!("{:?}", m.specular_model))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut m.specular_model, SpecularModel::Blinn, "Blinn");
                ui.selectable_value(&mut m.specular_model, SpecularModel::Phong, "Phong");
            });
        ui.end_row();
    });
}

/// Shadows, attenuation, and each light (added, edited, removed; at most 16).
fn lights_section(ui: &mut Ui, l: &mut Lighting, lights: &mut Vec<Light>) {
    ui.checkbox(&mut l.shadows, "shadows");
    egui::Grid::new("lighting").num_columns(2).show(ui, |ui| {
        ui.label("attenuation")
            .on_hover_text("Fraction of light kept per unit distance, per channel (1 = none)");
        ui.horizontal(|ui| {
            for x in &mut l.attenuation {
                ui.add(
                    DragValue::new(x)
                        .speed(0.002)
                        .range(0.0..=1.0)
                        .max_decimals(3),
                );
            }
        });
        ui.end_row();
    });
    let mut remove = None;
    for (i, light) in lights.iter_mut().enumerate() {
        egui::CollapsingHeader::new(format!("light {}", i + 1))
            .id_salt(("light", i))
            .default_open(i == 0)
            .show(ui, |ui| {
                light_editor(ui, i, light);
                if ui.button("remove light").clicked() {
                    remove = Some(i);
                }
            });
    }
    if let Some(i) = remove {
        lights.remove(i);
    }
    if lights.len() < 16 && ui.button("add light").clicked() {
        lights.push(Light::default());
    }
}

/// The orbit trap and its palette, the background, and the clipping plane.
fn colouring_section(ui: &mut Ui, scene: &mut Scene) {
    let t = &mut scene.orbit_trap;
    ui.checkbox(&mut t.enabled, "orbit trap");
    egui::Grid::new("trap").num_columns(2).show(ui, |ui| {
        trap_rows(ui, t);
        background_rows(ui, &mut scene.background);
    });
    ui.checkbox(&mut scene.clip.enabled, "clip (cut open)");
    egui::Grid::new("clip").num_columns(2).show(ui, |ui| {
        vec3(ui, "clip normal", &mut scene.clip.normal, 0.01, (-1e6, 1e6));
        ui.label("clip offset");
        ui.add(
            DragValue::new(&mut scene.clip.offset)
                .speed(0.005)
                .range(-1e4..=1e4),
        );
        ui.end_row();
    });
}

/// The orbit trap's rows of the colouring grid.
fn trap_rows(ui: &mut Ui, t: &mut OrbitTrap) {
    ui.label("mode");
    ComboBox::from_id_salt("trap-mode")
        .selected_text(format!("{:?}", t.mode).to_lowercase())
        .show_ui(ui, |ui| {
            for m in (0..5).filter_map(TrapMode::from_number) {
                ui.selectable_value(&mut t.mode, m, format!("{m:?}").to_lowercase());
            }
        });
    ui.end_row();
    vec3(ui, "point", &mut t.point, 0.01, (-1e4, 1e4));
    ui.label("scale");
    ui.add(Slider::new(&mut t.scale, 1e-3..=1e3).logarithmic(true));
    ui.end_row();
    ui.label("blend");
    ui.add(Slider::new(&mut t.blend, 0.0..=1.0));
    ui.end_row();
    let p = &mut t.palette;
    vec3(ui, "palette a", &mut p.a, 0.01, (-10.0, 10.0));
    vec3(ui, "palette b", &mut p.b, 0.01, (-10.0, 10.0));
    vec3(ui, "palette c", &mut p.c, 0.01, (-10.0, 10.0));
    vec3(ui, "palette d", &mut p.d, 0.01, (-10.0, 10.0));
}

/// The background's rows of the colouring grid: its colour and the optional sky gradient.
fn background_rows(ui: &mut Ui, background: &mut Background) {
    colour(ui, "background", &mut background.color);
    let mut gradient = background.top.is_some();
    ui.label("sky gradient");
    ui.horizontal(|ui| {
        if ui.checkbox(&mut gradient, "").changed() {
            background.top = gradient.then_some(background.color);
        }
    });
    ui.end_row();
    if let Some(top) = &mut background.top {
        colour(ui, "background top", top);
    }
}

/// The ray marcher's settings.
fn march_section(ui: &mut Ui, m: &mut MarchSpec) {
    egui::Grid::new("march").num_columns(2).show(ui, |ui| {
        ui.label("method");
        ComboBox::from_id_salt("method")
            .selected_text(format!("{:?}", m.method))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut m.method, MarchMethod::Sphere, "Sphere");
                ui.selectable_value(&mut m.method, MarchMethod::Brute, "Brute");
                ui.selectable_value(&mut m.method, MarchMethod::BruteRandom, "BruteRandom");
            });
        ui.end_row();
        ui.label("max steps");
        ui.add(Slider::new(&mut m.max_steps, 1..=100_000).logarithmic(true));
        ui.end_row();
        ui.label("brute steps");
        ui.add(Slider::new(&mut m.brute_steps, 1..=100_000).logarithmic(true));
        ui.end_row();
        ui.label("epsilon");
        ui.add(Slider::new(&mut m.epsilon, 1e-6..=1000.0).logarithmic(true));
        ui.end_row();
        ui.label("epsilon in");
        ComboBox::from_id_salt("eps-mode")
            .selected_text(format!("{:?}", m.epsilon_mode))
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut m.epsilon_mode, EpsilonMode::Pixel, "Pixel");
                ui.selectable_value(&mut m.epsilon_mode, EpsilonMode::Absolute, "Absolute");
            });
        ui.end_row();
        ui.label("max distance");
        ui.add(Slider::new(&mut m.max_distance, 1e-3..=1e6).logarithmic(true));
        ui.end_row();
        ui.label("step scale");
        ui.add(Slider::new(&mut m.step_scale, 0.01..=1.0));
        ui.end_row();
        ui.label("relaxation");
        ui.add(Slider::new(&mut m.relaxation, 1.0..=1.99));
        ui.end_row();
        ui.label("refine steps");
        ui.add(Slider::new(&mut m.refine_steps, 0..=64));
        ui.end_row();
        march_choice_rows(ui, m);
    });
}

/// The march grid's last rows: the normals' method and the precision.
fn march_choice_rows(ui: &mut Ui, m: &mut MarchSpec) {
    ui.label("normals");
    ComboBox::from_id_salt("normals")
        .selected_text(format!("{:?}", m.normal))
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut m.normal, NormalMethod::Central, "Central");
            ui.selectable_value(&mut m.normal, NormalMethod::Forward, "Forward");
        });
    ui.end_row();
    ui.label("precision").on_hover_text(
        "f64 for deep zooms (fields of view below about 0.01 degrees): about twice \
         as slow in SIMD packets (one ray at a time without AVX2); needs the sphere \
         method",
    );
    ComboBox::from_id_salt("precision")
        .selected_text(format!("{:?}", m.precision))
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut m.precision, Precision::F32, "F32");
            ui.selectable_value(&mut m.precision, Precision::F64, "F64");
        });
    ui.end_row();
}

fn light_editor(ui: &mut Ui, i: usize, light: &mut Light) {
    egui::Grid::new(("light-grid", i))
        .num_columns(2)
        .show(ui, |ui| {
            ui.label("type");
            let before = light.kind;
            ComboBox::from_id_salt(("light-kind", i))
                .selected_text(format!("{:?}", light.kind))
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut light.kind, LightKind::Directional, "Directional");
                    ui.selectable_value(&mut light.kind, LightKind::Point, "Point");
                });
            ui.end_row();
            if light.kind != before {
                // Each kind has its own placement field; the other one must be absent.
                light.direction = None;
                light.position = None;
                light.radius = 0.0;
            }
            match light.kind {
                LightKind::Directional => {
                    // Drawing must not change the scene: the default is written only on edit.
                    let mut d = light.direction.unwrap_or(Light::DEFAULT_DIRECTION);
                    vec3(ui, "direction", &mut d, 0.01, (-1e3, 1e3));
                    if d != light.direction.unwrap_or(Light::DEFAULT_DIRECTION) {
                        light.direction = Some(d);
                    }
                    ui.label("radius °")
                        .on_hover_text("Angular radius: soft shadows");
                    ui.add(Slider::new(&mut light.radius, 0.0..=45.0));
                }
                LightKind::Point => {
                    let mut p = light.position.unwrap_or(Light::DEFAULT_POSITION);
                    vec3(ui, "position", &mut p, 0.01, (-1e4, 1e4));
                    if p != light.position.unwrap_or(Light::DEFAULT_POSITION) {
                        light.position = Some(p);
                    }
                    ui.label("radius")
                        .on_hover_text("Sphere light radius: soft shadows");
                    ui.add(Slider::new(&mut light.radius, 0.0..=10.0));
                }
            }
            ui.end_row();
            colour(ui, "colour", &mut light.color);
            ui.label("intensity");
            ui.add(Slider::new(&mut light.intensity, 0.0..=100.0).logarithmic(true));
            ui.end_row();
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(mut f: impl FnMut(&mut Ui)) {
        let ctx = egui::Context::default();
        ctx.run_ui(egui::RawInput::default(), |ui| f(ui))
            .drop_without_applying_deltas();
    }

    #[test]
    fn every_formula_gets_a_row_per_parameter_from_its_metadata() {
        for info in FORMULAS {
            let mut fractal = Fractal::from_tag(info.tag).expect("registered");
            let before = fractal.clone();
            let mut rows = 0;
            run(|ui| {
                let (n, err) = params_grid(ui, "t", &mut fractal);
                assert!(err.is_none(), "{}: {err:?}", info.tag);
                rows = n;
            });
            assert_eq!(rows, info.params.len(), "{}", info.tag);
            assert_eq!(fractal, before, "{}: drawing changed a value", info.tag);
        }
    }

    #[test]
    fn a_parameter_widget_matches_its_kind() {
        for info in FORMULAS.iter().flat_map(|f| f.params) {
            let value = match info.kind {
                ParamKind::Float => ParamValue::Float(info.min.max(0.0).min(info.max)),
                ParamKind::Int => ParamValue::Int(info.min as i64),
                ParamKind::Bool => ParamValue::Bool(true),
                ParamKind::Vector(n) => {
                    ParamValue::Vector(vec![info.min.max(0.0).min(info.max); n])
                }
            };
            run(|ui| assert_eq!(param_widget(ui, info, &value), None, "{}", info.name));
        }
    }

    #[test]
    fn the_whole_panel_draws_every_shipped_kind_of_scene() {
        let kinds = [
            Fractal::default(),
            Fractal::from_tag("union").unwrap(),
            Fractal::from_tag("difference").unwrap(),
            Fractal::from_tag("mandelbrot2d").unwrap(),
        ];
        for fractal in kinds {
            let mut scene = Scene {
                fractal,
                ..Scene::default()
            };
            scene.lights.push(Light {
                kind: LightKind::Point,
                position: Some([1.0, 2.0, 3.0]),
                ..Light::default()
            });
            let before = scene.clone();
            let mut settings = ViewSettings { max_samples: 3 };
            run(|ui| assert_eq!(scene_panel(ui, &mut scene, &mut settings), None));
            assert_eq!(scene, before, "drawing the panel changed the scene");
        }
    }

    #[test]
    fn every_character_of_the_formula_texts_is_in_the_windows_fonts() {
        let ctx = egui::Context::default();
        ctx.run_ui(egui::RawInput::default(), |_| {})
            .drop_without_applying_deltas();
        let texts = FORMULAS
            .iter()
            .flat_map(|f| std::iter::once(f.summary).chain(f.params.iter().map(|p| p.doc)));
        for text in texts {
            let shown = displayable(text);
            ctx.fonts_mut(|fonts| {
                for c in shown.chars().filter(|c| !c.is_whitespace()) {
                    assert!(
                        fonts.has_glyph(&egui::FontId::proportional(14.0), c),
                        "no glyph for {c:?} in {shown:?}"
                    );
                }
            });
        }
    }

    #[test]
    fn wide_ranges_get_logarithmic_sliders() {
        assert!(logarithmic(1.0, 1e6));
        assert!(!logarithmic(-4.0, 4.0));
        assert!(!logarithmic(0.0, 1e6));
    }
}
