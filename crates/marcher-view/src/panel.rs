//! The side panel. The fractal's parameters are generated from the formulas' metadata
//! (`ParamInfo`: name, kind, range, doc line as tooltip), so a new formula appears here
//! without a line of viewer code; the rest of the scene (camera, image, material, lights,
//! colouring, march, output) from the scene fields' descriptions
//! (`marcher_scene::schema`: kind, widget range, label, doc as tooltip), so a new scene
//! field does too.

use eframe::egui::{self, ComboBox, DragValue, Slider, Ui};
use marcher_core::FORMULAS;
use marcher_core::Fractal;
use marcher_core::fractal::combine::{Combination, Member, Operation, Transform};
use marcher_core::fractal::hybrid::steps::{STEPS, Step};
use marcher_core::fractal::hybrid::{ChainStep, Hybrid, MAX_REPEAT, MAX_STEPS};
use marcher_core::params::{ParamError, ParamInfo, ParamKind, ParamValue};
use marcher_core::scene::{Light, Scene};
use marcher_scene::schema::{self, Check, Choice, Field, Lens, Section, Table, Unset, Value};

/// Most `max_samples` the viewer's refinement offers.
pub const MAX_PREVIEW_SAMPLES: u32 = 8;

/// Settings of the viewer itself (not part of the scene).
#[derive(Clone, Debug)]
pub struct ViewSettings {
    /// N of the last antialiased pass.
    pub max_samples: u32,
}

/// Text for the window's fonts, which have no arrows and no combining marks:
/// `z ← z² + c` reads `z := z² + c`, and the unit normal n̂ reads n.
pub fn displayable(text: &str) -> String {
    text.replace('←', ":=").replace('\u{302}', "")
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

/// Something with described parameters: a fractal, a hybrid's step.
pub trait Parameters {
    /// The descriptions.
    fn params(&self) -> &'static [ParamInfo];
    /// The value of one.
    fn get(&self, name: &str) -> Option<ParamValue>;
    /// Sets one, checking it.
    fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError>;
}

macro_rules! parameters {
    ($($ty:ty),*) => {$(
        impl Parameters for $ty {
            fn params(&self) -> &'static [ParamInfo] {
                <$ty>::params(self)
            }
            fn get(&self, name: &str) -> Option<ParamValue> {
                <$ty>::get(self, name)
            }
            fn set(&mut self, name: &str, value: &ParamValue) -> Result<(), ParamError> {
                <$ty>::set(self, name, value)
            }
        }
    )*};
}

parameters!(Fractal, Step);

/// The grid of a fractal's (or a step's) parameters; returns how many rows it drew (one
/// per parameter) and the message of a value it refused.
pub fn params_grid(
    ui: &mut Ui,
    id: &str,
    fractal: &mut impl Parameters,
) -> (usize, Option<String>) {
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

/// The panel's groups of scene tables (by name), in order. A table in none of them gets a
/// group of its own after these, so a new table shows without viewer code.
const GROUPS: &[(&str, &[&str])] = &[
    ("Camera", &["camera"]),
    ("Image", &["image"]),
    ("Rendering", &["render"]),
    ("Material", &["material"]),
    ("Lights", &["lighting", "light"]),
    ("Occlusion, fog and glow", &["ao", "fog", "glow"]),
    ("Colouring", &["orbit_trap", "background", "clip"]),
    ("March", &["march"]),
];

/// The panel's groups after the fractal: [`GROUPS`], then each other table with a field to
/// show.
fn groups() -> Vec<(&'static str, Vec<&'static Table>)> {
    let table = |name: &str| schema::TABLES.iter().find(|t| t.name() == name);
    let mut out: Vec<_> = GROUPS
        .iter()
        .map(|(title, names)| (*title, names.iter().filter_map(|n| table(n)).collect()))
        .collect();
    for t in schema::TABLES {
        let grouped = GROUPS.iter().any(|(_, names)| names.contains(&t.name()));
        if !grouped && shows_a_field(t) {
            out.push((t.title(), vec![t]));
        }
    }
    out
}

/// Whether the panel has a row for any field of `table`.
fn shows_a_field(table: &Table) -> bool {
    match table {
        Table::Scene(s) => s.fields.iter().any(shown),
        Table::Light(_) => true,
    }
}

/// Whether `field` gets a row of its own (an array of tables is drawn as its tables).
fn shown<S>(field: &Field<S>) -> bool {
    !field.ui.hidden && !matches!(field.value, Value::Tables(_))
}

/// The whole panel, one collapsible section after another; returns the message of a
/// refused edit, if any.
pub fn scene_panel(ui: &mut Ui, scene: &mut Scene, settings: &mut ViewSettings) -> Option<String> {
    let error = egui::CollapsingHeader::new("Fractal")
        .default_open(true)
        .show(ui, |ui| fractal_section(ui, &mut scene.fractal))
        .body_returned
        .flatten();
    for (title, tables) in groups() {
        egui::CollapsingHeader::new(title).show(ui, |ui| group(ui, &tables, scene, settings));
    }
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
    match fractal {
        Fractal::Combine(c) => {
            let (new, e) = combination(ui, c);
            if let Some(new) = new {
                *fractal = Fractal::Combine(new);
            }
            e
        }
        Fractal::Hybrid(_) => {
            let e = params_grid(ui, "params", fractal).1;
            let Fractal::Hybrid(h) = fractal else {
                unreachable!("matched above")
            };
            let (new, chain_error) = chain_editor(ui, h);
            if let Some(new) = new {
                *h = new;
            }
            e.or(chain_error)
        }
        _ => params_grid(ui, "params", fractal).1,
    }
}

/// What the chain editor was asked to do with a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepEdit {
    /// Swap it with the one before.
    Up(usize),
    /// Swap it with the one after.
    Down(usize),
    /// Take it out.
    Remove(usize),
    /// Add the library step with this tag at the end.
    Add(&'static str),
}

/// `steps` after `edit` (an edit that cannot apply, such as moving the first step up,
/// leaves them as they are).
pub fn apply_step_edit(steps: &mut Vec<ChainStep>, edit: StepEdit) {
    match edit {
        StepEdit::Up(i) if i > 0 && i < steps.len() => steps.swap(i - 1, i),
        StepEdit::Down(i) if i + 1 < steps.len() => steps.swap(i, i + 1),
        StepEdit::Remove(i) if i < steps.len() && steps.len() > 1 => {
            steps.remove(i);
        }
        StepEdit::Add(tag) if steps.len() < MAX_STEPS => {
            if let Some(step) = Step::from_tag(tag) {
                steps.push(ChainStep::new(step));
            }
        }
        _ => {}
    }
}

/// The hybrid's chain: each step's type, parameters (from the step library's metadata),
/// repeat and iteration window, with buttons to move it up or down or take it out, and a
/// menu that adds a step. Returns the new hybrid if the chain changed, and the message of
/// an edit it refused.
fn chain_editor(ui: &mut Ui, h: &Hybrid) -> (Option<Hybrid>, Option<String>) {
    let mut steps = h.steps().to_vec();
    let before = steps.clone();
    let mut error = None;
    let mut edit = None;
    for (i, chain) in steps.iter_mut().enumerate() {
        egui::CollapsingHeader::new(format!("step {} · {}", i + 1, chain.step.tag()))
            .id_salt(("step", i))
            .default_open(false)
            .show(ui, |ui| {
                step_selector(ui, i, chain);
                let (_, e) = params_grid(ui, &format!("step-params-{i}"), &mut chain.step);
                error = error.take().or(e);
                egui::Grid::new(("step-window", i)).show(ui, |ui| {
                    ui.label("repeat").on_hover_text(
                        "Runs this many times in a row in each iteration it runs in",
                    );
                    ui.add(DragValue::new(&mut chain.repeat).range(1..=MAX_REPEAT));
                    ui.end_row();
                    ui.label("first")
                        .on_hover_text("The first iteration it runs in, from 1");
                    ui.add(DragValue::new(&mut chain.first).range(1..=1000));
                    ui.end_row();
                    ui.label("last")
                        .on_hover_text("The last iteration it runs in; 0 = to the end");
                    ui.add(DragValue::new(&mut chain.last).range(0..=1000));
                    ui.end_row();
                });
                ui.horizontal(|ui| {
                    if ui.button("up").clicked() {
                        edit = Some(StepEdit::Up(i));
                    }
                    if ui.button("down").clicked() {
                        edit = Some(StepEdit::Down(i));
                    }
                    if ui.button("remove step").clicked() {
                        edit = Some(StepEdit::Remove(i));
                    }
                });
            });
    }
    ComboBox::from_id_salt("add-step")
        .selected_text("add step")
        .show_ui(ui, |ui| {
            for info in STEPS {
                if ui
                    .selectable_label(false, info.tag)
                    .on_hover_text(displayable(info.summary))
                    .clicked()
                {
                    edit = Some(StepEdit::Add(info.tag));
                }
            }
        });
    if let Some(edit) = edit {
        apply_step_edit(&mut steps, edit);
    }
    if steps == before {
        return (None, error);
    }
    match h.with_steps(steps) {
        Ok(new) => (Some(new), error),
        Err(e) => (None, Some(e)),
    }
}

/// The step's type; another type starts from its defaults, in the same iterations.
fn step_selector(ui: &mut Ui, i: usize, chain: &mut ChainStep) {
    let current = chain.step.tag();
    ComboBox::from_id_salt(("step-type", i))
        .selected_text(current)
        .show_ui(ui, |ui| {
            for info in STEPS {
                let r = ui
                    .selectable_label(info.tag == current, info.tag)
                    .on_hover_text(displayable(info.summary));
                if r.clicked()
                    && info.tag != current
                    && let Some(step) = Step::from_tag(info.tag)
                {
                    chain.step = step;
                }
            }
        });
}

/// The body of a group: each table's grid of fields (headed by its title where the group
/// has several), the image's followed by the preview's own samples. Returns the rows drawn.
fn group(ui: &mut Ui, tables: &[&Table], scene: &mut Scene, settings: &mut ViewSettings) -> usize {
    let mut drawn = 0;
    for table in tables {
        if tables.len() > 1 {
            ui.label(egui::RichText::new(table.title()).strong());
        }
        match table {
            Table::Scene(section) => {
                egui::Grid::new(section.name).num_columns(2).show(ui, |ui| {
                    drawn += rows(ui, section.name, section.fields, scene);
                    if section.name == "image" {
                        preview_samples_row(ui, settings);
                    }
                });
            }
            Table::Light(section) => drawn += lights(ui, section, &mut scene.lights),
        }
    }
    drawn
}

/// The preview's samples: a setting of the viewer, not of the scene.
fn preview_samples_row(ui: &mut Ui, settings: &mut ViewSettings) {
    ui.label("preview samples")
        .on_hover_text("The view refines up to N×N samples per pixel while nothing changes");
    ui.add(Slider::new(
        &mut settings.max_samples,
        1..=MAX_PREVIEW_SAMPLES,
    ));
    ui.end_row();
}

/// Each light, to edit or remove, and a button to add one (up to the panel's most);
/// returns the rows drawn.
fn lights(ui: &mut Ui, section: &Section<Light>, lights: &mut Vec<Light>) -> usize {
    let mut drawn = 0;
    let mut remove = None;
    for (i, light) in lights.iter_mut().enumerate() {
        egui::CollapsingHeader::new(format!("light {}", i + 1))
            .id_salt(("light", i))
            .default_open(i == 0)
            .show(ui, |ui| {
                egui::Grid::new(("light-grid", i))
                    .num_columns(2)
                    .show(ui, |ui| {
                        drawn += rows(ui, ("light", i), section.fields, light)
                    });
                if ui.button("remove light").clicked() {
                    remove = Some(i);
                }
            });
    }
    if let Some(i) = remove {
        lights.remove(i);
    }
    let count = schema::scene_field("light");
    let most = count
        .widget_range()
        .map_or(usize::MAX, |(_, hi)| hi as usize);
    if lights.len() < most
        && ui
            .button("add light")
            .on_hover_text(tooltip(count))
            .clicked()
    {
        lights.push(Light::default());
    }
    drawn
}

/// The tooltip of `field`: its documentation as the window's fonts can show it.
fn tooltip<S>(field: &Field<S>) -> String {
    displayable(&field.tooltip())
}

/// A row per field of `fields` that applies to `s`: its label, and its widget, both with
/// the field's documentation as tooltip. A changed choice (a light's kind) sets the fields
/// that apply only to some values back to their defaults. Returns the rows drawn.
fn rows<S: Default>(
    ui: &mut Ui,
    salt: impl egui::AsIdSalt + Copy,
    fields: &[Field<S>],
    s: &mut S,
) -> usize {
    let mut drawn = 0;
    let mut chose = false;
    for field in fields {
        if !shown(field) || !field.applies(s) {
            continue;
        }
        ui.label(field.label_text()).on_hover_text(tooltip(field));
        let id = egui::IdSalt::new((salt, field.key));
        let r = ui.scope(|ui| widget(ui, id, field, s));
        r.response.on_hover_text(tooltip(field));
        chose |= r.inner && matches!(field.value, Value::Choice(_));
        drawn += 1;
        ui.end_row();
    }
    if chose {
        reset_conditional(fields, s);
    }
    drawn
}

/// Sets every field of `fields` that applies only to some scenes (a light's direction,
/// position and radius) back to its default.
fn reset_conditional<S: Default>(fields: &[Field<S>], s: &mut S) {
    let d = S::default();
    for field in fields.iter().filter(|f| f.only.is_some()) {
        match &field.value {
            Value::Integer(l) => *(l.get_mut)(s) = *(l.get)(&d),
            Value::Number(l) => *(l.get_mut)(s) = *(l.get)(&d),
            Value::Switch(l) => *(l.get_mut)(s) = *(l.get)(&d),
            Value::Triple { lens, .. } => *(lens.get_mut)(s) = *(lens.get)(&d),
            Value::Optional { lens, .. } => *(lens.get_mut)(s) = *(lens.get)(&d),
            Value::Choice(c) => (c.set)(s, (c.get)(&d)),
            Value::Path(l) => *(l.get_mut)(s) = (l.get)(&d).clone(),
            Value::Tables(_) => {}
        }
    }
}

/// The widget of `field` in `s`; whether it changed the value.
fn widget<S>(ui: &mut Ui, id: egui::IdSalt, field: &Field<S>, s: &mut S) -> bool {
    match &field.value {
        Value::Integer(l) => integer(ui, id, field, (l.get_mut)(s)),
        Value::Number(l) => number(ui, field, (l.get_mut)(s)),
        Value::Switch(l) => ui.checkbox((l.get_mut)(s), "").changed(),
        Value::Triple { lens, colour } => triple(ui, field, *colour, (lens.get_mut)(s)),
        Value::Optional {
            lens,
            colour,
            unset,
        } => optional(ui, field, *colour, unset, lens, s),
        Value::Choice(c) => choice(ui, id, c, s),
        Value::Path(l) => {
            let path = (l.get)(s).as_deref().unwrap_or("none");
            ui.label(egui::RichText::new(path).weak());
            false
        }
        Value::Tables(_) => false,
    }
}

/// A whole number: one of its values, a number to drag, or a slider. No widget changes a
/// value it is only drawn with, even outside its range.
fn integer<S>(ui: &mut Ui, id: egui::IdSalt, field: &Field<S>, x: &mut u32) -> bool {
    if let Check::OneOf(values) = field.check {
        let before = *x;
        ComboBox::from_id_salt(id)
            .selected_text(x.to_string())
            .show_ui(ui, |ui| {
                for &v in values {
                    ui.selectable_value(x, v as u32, v.to_string());
                }
            });
        return *x != before;
    }
    let range = field.widget_range();
    let (lo, hi) = range.unwrap_or((0.0, f64::from(u32::MAX)));
    let r = if field.ui.drag || range.is_none() {
        ui.add(
            DragValue::new(x)
                .range(lo..=hi)
                .clamp_existing_to_range(false)
                .speed(field.ui.speed.unwrap_or(1.0)),
        )
    } else {
        ui.add(
            Slider::new(x, lo as u32..=hi as u32)
                .logarithmic(field.ui.log)
                .clamping(egui::SliderClamping::Edits),
        )
    };
    r.changed()
}

/// A real number: a number to drag, or a slider.
fn number<S>(ui: &mut Ui, field: &Field<S>, x: &mut f64) -> bool {
    let range = field.widget_range();
    let r = match range {
        Some((lo, hi)) if !field.ui.drag => ui.add(
            Slider::new(x, lo..=hi)
                .logarithmic(field.ui.log)
                .clamping(egui::SliderClamping::Edits),
        ),
        _ => {
            let (lo, hi) = range.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
            ui.add(
                DragValue::new(x)
                    .range(lo..=hi)
                    .clamp_existing_to_range(false)
                    .speed(field.ui.speed.unwrap_or(0.01)),
            )
        }
    };
    r.changed()
}

/// Three numbers to drag, after a colour button for a colour.
fn triple<S>(ui: &mut Ui, field: &Field<S>, colour: bool, v: &mut [f64; 3]) -> bool {
    let speed = field.ui.speed.unwrap_or(if colour { 0.005 } else { 0.01 });
    let decimals = field.ui.decimals.unwrap_or(if colour { 3 } else { 4 });
    let (lo, hi) = field
        .widget_range()
        .unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    ui.horizontal(|ui| {
        let mut changed = false;
        let mut rgb = v.map(|x| x as f32);
        if colour && ui.color_edit_button_rgb(&mut rgb).changed() {
            *v = rgb.map(f64::from);
            changed = true;
        }
        for x in v.iter_mut() {
            let drag = DragValue::new(x)
                .speed(speed)
                .range(lo..=hi)
                .clamp_existing_to_range(false)
                .max_decimals(decimals);
            changed |= ui.add(drag).changed();
        }
        changed
    })
    .inner
}

/// Three numbers that may be left out: edited from the value they stand for when left out
/// (written only once changed: drawing leaves the scene as it is), or switched on and off.
fn optional<S>(
    ui: &mut Ui,
    field: &Field<S>,
    colour: bool,
    unset: &Unset<S>,
    lens: &Lens<S, Option<[f64; 3]>>,
    s: &mut S,
) -> bool {
    match unset {
        Unset::Means(default) => {
            let before = (lens.get)(s).unwrap_or(*default);
            let mut v = before;
            triple(ui, field, colour, &mut v);
            if v != before {
                *(lens.get_mut)(s) = Some(v);
            }
            v != before
        }
        Unset::Off { start } => {
            ui.horizontal(|ui| {
                let mut on = (lens.get)(s).is_some();
                let mut changed = ui.checkbox(&mut on, "").changed();
                if changed {
                    *(lens.get_mut)(s) = on.then(|| start(s));
                }
                if let Some(v) = (lens.get_mut)(s) {
                    changed |= triple(ui, field, colour, v);
                }
                changed
            })
            .inner
        }
    }
}

/// One of a choice's strings.
fn choice<S>(ui: &mut Ui, id: egui::IdSalt, c: &Choice<S>, s: &mut S) -> bool {
    let current = (c.get)(s);
    let mut picked = None;
    ComboBox::from_id_salt(id)
        .selected_text(current)
        .show_ui(ui, |ui| {
            for &name in c.names {
                if ui.selectable_label(name == current, name).clicked() && name != current {
                    picked = Some(name);
                }
            }
        });
    if let Some(name) = picked {
        (c.set)(s, name);
    }
    picked.is_some()
}

#[cfg(test)]
mod tests {
    use super::*;
    use marcher_core::scene::LightKind;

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
            Fractal::from_tag("hybrid").unwrap(),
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

    /// Scenes with a light of each kind, an optional field of each sort set, the clip on,
    /// and values outside the panel's narrower ranges (but valid).
    fn edge_scenes() -> Vec<Scene> {
        let mut scene = Scene::default();
        scene.image.samples = 32;
        scene.camera.eye = [0.0, 0.0, 2e6];
        scene.march.max_steps = 500_000;
        scene.background.top = Some([0.1, 0.2, 0.3]);
        scene.clip.enabled = true;
        scene.lights = vec![Light {
            direction: Some([1.0, 1.0, 1.0]),
            radius: 44.95,
            intensity: 500.0,
            ..Light::default()
        }];
        let mut point = scene.clone();
        point.lights[0] = Light {
            kind: LightKind::Point,
            position: Some([1.0, 2.0, 3.0]),
            radius: 100.0,
            ..Light::default()
        };
        vec![Scene::default(), scene, point]
    }

    /// The rows the panel should draw for `table` of `scene`: a row per field shown that
    /// applies (for the lights, those of the first, the one open).
    fn expected_rows(table: &Table, scene: &Scene) -> usize {
        match table {
            Table::Scene(s) => s
                .fields
                .iter()
                .filter(|f| shown(f) && f.applies(scene))
                .count(),
            Table::Light(s) => scene.lights.first().map_or(0, |l| {
                s.fields.iter().filter(|f| shown(f) && f.applies(l)).count()
            }),
        }
    }

    #[test]
    fn every_described_field_gets_a_row_and_drawing_changes_nothing() {
        for mut scene in edge_scenes() {
            let before = scene.clone();
            let mut settings = ViewSettings { max_samples: 3 };
            let (mut drawn, mut want) = (0, 0);
            for (title, tables) in groups() {
                // (egui may run a frame's code twice: the count of the last run is kept.)
                let mut rows = 0;
                run(|ui| rows = group(ui, &tables, &mut scene, &mut settings));
                drawn += rows;
                want += tables
                    .iter()
                    .map(|t| expected_rows(t, &before))
                    .sum::<usize>();
                assert_eq!(scene, before, "drawing {title} changed the scene");
            }
            let every: usize = schema::TABLES
                .iter()
                .map(|t| expected_rows(t, &before))
                .sum();
            assert_eq!(want, every, "every table is in a group");
            assert_eq!(drawn, every);
        }
    }

    #[test]
    fn the_groups_name_tables_of_the_scene_and_hold_each_once() {
        let mut seen = Vec::new();
        for (title, tables) in groups() {
            assert!(!tables.is_empty(), "{title}");
            seen.extend(tables.iter().map(|t| t.name()));
        }
        let names: usize = GROUPS.iter().map(|(_, n)| n.len()).sum();
        assert!(seen.len() >= names, "every table GROUPS names exists");
        let mut unique = seen.clone();
        unique.dedup();
        assert_eq!(unique.len(), seen.len());
        assert!(seen.contains(&"output"), "a table in no group gets its own");
    }

    #[test]
    fn a_light_of_another_kind_starts_from_the_defaults_of_its_placement() {
        let mut light = Light {
            direction: Some([1.0, 0.0, 0.0]),
            radius: 5.0,
            intensity: 3.0,
            kind: LightKind::Point,
            ..Light::default()
        };
        reset_conditional(schema::LIGHT.fields, &mut light);
        assert_eq!(light.direction, None);
        assert_eq!(light.position, None);
        assert_eq!(light.radius, 0.0);
        assert_eq!((light.kind, light.intensity), (LightKind::Point, 3.0));
    }

    #[test]
    fn every_character_of_the_formula_and_field_texts_is_in_the_windows_fonts() {
        let ctx = egui::Context::default();
        ctx.run_ui(egui::RawInput::default(), |_| {})
            .drop_without_applying_deltas();
        let formulas = FORMULAS
            .iter()
            .flat_map(|f| std::iter::once(f.summary).chain(f.params.iter().map(|p| p.doc)))
            .chain(
                STEPS
                    .iter()
                    .flat_map(|s| std::iter::once(s.summary).chain(s.params.iter().map(|p| p.doc))),
            )
            .map(displayable);
        let mut fields = Vec::new();
        for table in schema::TABLES {
            match table {
                Table::Scene(s) => {
                    fields.extend(s.fields.iter().map(|f| (tooltip(f), f.label_text())))
                }
                Table::Light(s) => {
                    fields.extend(s.fields.iter().map(|f| (tooltip(f), f.label_text())))
                }
            }
        }
        let texts = formulas.chain(fields.into_iter().flat_map(|(t, l)| [t, l]));
        for shown in texts {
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
    fn the_chain_editor_adds_removes_and_reorders_steps_of_any_kind() {
        let tags = |steps: &[ChainStep]| steps.iter().map(|s| s.step.tag()).collect::<Vec<_>>();
        let mut steps = Fractal::from_tag("hybrid")
            .map(|f| match f {
                Fractal::Hybrid(h) => h.steps().to_vec(),
                _ => unreachable!(),
            })
            .unwrap();
        let n = steps.len();
        for info in STEPS {
            apply_step_edit(&mut steps, StepEdit::Add(info.tag));
        }
        assert_eq!(steps.len(), n + STEPS.len());
        assert_eq!(
            tags(&steps[n..]),
            STEPS.iter().map(|s| s.tag).collect::<Vec<_>>()
        );
        let first_two = [steps[0].step.tag(), steps[1].step.tag()];
        apply_step_edit(&mut steps, StepEdit::Down(0));
        assert_eq!([steps[1].step.tag(), steps[0].step.tag()], first_two);
        apply_step_edit(&mut steps, StepEdit::Up(1));
        assert_eq!([steps[0].step.tag(), steps[1].step.tag()], first_two);
        // Out of range or the last one: nothing happens.
        let before = steps.clone();
        apply_step_edit(&mut steps, StepEdit::Up(0));
        let last = steps.len() - 1;
        apply_step_edit(&mut steps, StepEdit::Down(last));
        assert_eq!(steps, before);
        apply_step_edit(&mut steps, StepEdit::Remove(0));
        assert_eq!(tags(&steps), tags(&before[1..]));
        // Every step kind draws its parameter rows, and drawing changes nothing.
        for chain in &mut steps {
            let before = chain.clone();
            let mut rows = 0;
            run(|ui| rows = params_grid(ui, "t", &mut chain.step).0);
            assert_eq!(rows, chain.step.params().len(), "{}", chain.step.tag());
            assert_eq!(*chain, before);
        }
        let mut one = vec![steps[0].clone()];
        apply_step_edit(&mut one, StepEdit::Remove(0));
        assert_eq!(one.len(), 1, "a chain keeps at least one step");
        // The whole editor draws the chain as it is.
        let Some(Fractal::Hybrid(h)) = Fractal::from_tag("hybrid") else {
            unreachable!()
        };
        let hybrid = h.with_steps(steps).unwrap();
        run(|ui| assert_eq!(chain_editor(ui, &hybrid), (None, None)));
    }

    #[test]
    fn wide_ranges_get_logarithmic_sliders() {
        assert!(logarithmic(1.0, 1e6));
        assert!(!logarithmic(-4.0, 4.0));
        assert!(!logarithmic(0.0, 1e6));
    }
}
