//! The one description of every scene field outside `[fractal]`: its key, the shape of its
//! value and where it lives in [`Scene`], its default, the values it may take, and what it
//! means. Validation ([`validate()`](crate::validate())), the seed-format reader ([`crate::legacy`]), the
//! viewer's panel and the field tables of `docs/scene-format.md` all read it, so a new scene
//! field is one entry in `schema/fields.rs` ([`TABLES`]), besides the struct field itself
//! and the code that renders with it. The formulas' parameters are described by their own
//! metadata (`marcher_core::params`).
//!
//! Texts (`doc`, `message`) may name the field's limits, which are filled in from its
//! [`Check`]: `{min}`, `{max}`, `{range}` (the limits in words: `1–65535`, `above 0 and at
//! most 1000`, `8 or 16`), and in messages `{got}`, the value refused.

mod docs;
mod fields;
#[cfg(test)]
mod tests;

use marcher_core::Scene;
use marcher_core::scene::Light;

pub use docs::{markdown_table, update_docs};
pub use fields::{LIGHT, MAX_SAMPLES, TABLES};

/// Where a value of type `T` lives in an `S`.
pub struct Lens<S: 'static, T: 'static> {
    /// The value.
    pub get: fn(&S) -> &T,
    /// The value, to change it.
    pub get_mut: fn(&mut S) -> &mut T,
}

/// An enumeration written as one of a few strings.
pub struct Choice<S: 'static> {
    /// The strings, as scene files write them.
    pub names: &'static [&'static str],
    /// The string of the value.
    pub get: fn(&S) -> &'static str,
    /// Sets the value named (one of `names`; any other string changes nothing).
    pub set: fn(&mut S, &str),
}

/// What a 3-number field that may be left out means when it is.
pub enum Unset<S: 'static> {
    /// This value (a light's direction, taken when the scene gives none).
    Means([f64; 3]),
    /// Nothing: the feature is off. `start` is the value it starts from when turned on.
    Off {
        /// The value to turn it on with.
        start: fn(&S) -> [f64; 3],
    },
}

/// The shape of a field's value and where it is.
pub enum Value<S: 'static> {
    /// A whole number.
    Integer(Lens<S, u32>),
    /// A real number.
    Number(Lens<S, f64>),
    /// A switch.
    Switch(Lens<S, bool>),
    /// Three numbers: a point or vector, or a linear-light colour.
    Triple {
        /// The value.
        lens: Lens<S, [f64; 3]>,
        /// Whether it is a colour.
        colour: bool,
    },
    /// Three numbers that may be left out.
    Optional {
        /// The value.
        lens: Lens<S, Option<[f64; 3]>>,
        /// Whether it is a colour.
        colour: bool,
        /// What leaving it out means.
        unset: Unset<S>,
    },
    /// One of a few strings.
    Choice(Choice<S>),
    /// A file, relative to the scene's folder.
    Path(Lens<S, Option<String>>),
    /// An array of tables (`[[light]]`): how many there are.
    Tables(fn(&S) -> usize),
}

/// An interval of numbers, each end included or not.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The lower end.
    pub min: f64,
    /// The upper end.
    pub max: f64,
    /// Whether `min` itself is refused.
    pub min_open: bool,
    /// Whether `max` itself is refused.
    pub max_open: bool,
}

impl Range {
    /// [min, max].
    pub const fn closed(min: f64, max: f64) -> Self {
        Range {
            min,
            max,
            min_open: false,
            max_open: false,
        }
    }

    /// (min, max]: above `min`, at most `max`.
    pub const fn above(min: f64, max: f64) -> Self {
        Range {
            min_open: true,
            ..Range::closed(min, max)
        }
    }

    /// [min, max): at least `min`, below `max`.
    pub const fn below(min: f64, max: f64) -> Self {
        Range {
            max_open: true,
            ..Range::closed(min, max)
        }
    }

    /// (min, max).
    pub const fn open(min: f64, max: f64) -> Self {
        Range {
            min_open: true,
            max_open: true,
            ..Range::closed(min, max)
        }
    }

    /// Whether `x` lies in the range (NaN does not).
    pub fn contains(&self, x: f64) -> bool {
        let low = if self.min_open {
            x > self.min
        } else {
            x >= self.min
        };
        let high = if self.max_open {
            x < self.max
        } else {
            x <= self.max
        };
        low && high
    }

    /// The range in the words of a message: `between 1 and 32`, `above 0 and at most 1`,
    /// `at least 1 and below 2`, `between 0 and 179 (exclusive)`; numbers as
    /// [`format_number`] writes them.
    pub fn phrase(&self, integer: bool) -> String {
        let (min, max) = (
            format_number(self.min, integer, "-"),
            format_number(self.max, integer, "-"),
        );
        match (self.min_open, self.max_open) {
            (false, false) => format!("between {min} and {max}"),
            (true, false) => format!("above {min} and at most {max}"),
            (false, true) => format!("at least {min} and below {max}"),
            (true, true) => format!("between {min} and {max} (exclusive)"),
        }
    }
}

/// What a field's value must be, beyond its shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Check {
    /// Anything of its shape (a switch, a choice, a path).
    Any,
    /// Finite numbers.
    Finite,
    /// Finite numbers, not all zero (a direction, normalised where it is used).
    Direction,
    /// Numbers in the range (every component, for three numbers).
    Range(Range),
    /// One of these values.
    OneOf(&'static [f64]),
}

/// A field that applies only to some scenes (a point light's position, the clipping
/// plane of an enabled clip).
pub struct Only<S: 'static> {
    /// Whether the field applies to `S`. Where it does not, it is neither checked nor
    /// shown.
    pub when: fn(&S) -> bool,
    /// For a field that may be left out: the message refusing it where it does not apply.
    pub refused: Option<&'static str>,
}

/// How the viewer's panel shows a field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ui {
    /// The row's label, where it is not the key.
    pub label: Option<&'static str>,
    /// The widget's range where it is narrower than the valid one (a slider up to the
    /// useful values) or where the valid one has open ends or none.
    pub range: Option<(f64, f64)>,
    /// A logarithmic slider.
    pub log: bool,
    /// A number to drag rather than a slider.
    pub drag: bool,
    /// How fast dragging changes the number, per point.
    pub speed: Option<f64>,
    /// Most decimals shown.
    pub decimals: Option<usize>,
    /// Not shown (the format's version).
    pub hidden: bool,
}

impl Ui {
    const PLAIN: Ui = Ui {
        label: None,
        range: None,
        log: false,
        drag: false,
        speed: None,
        decimals: None,
        hidden: false,
    };
}

/// The description of one field.
pub struct Field<S: 'static> {
    /// The key in its table (`fov_y_deg`; `palette.a` for a key of a table inside it).
    pub key: &'static str,
    /// Its value's shape and place.
    pub value: Value<S>,
    /// What its value must be.
    pub check: Check,
    /// What it means, as the documentation and the panel's tooltip say it (Markdown).
    pub doc: &'static str,
    /// The message refusing a value that fails `check`, where it is not the usual one.
    pub message: Option<&'static str>,
    /// The default as the documentation writes it, where it is not the value's own
    /// (`one default light`).
    pub default: Option<&'static str>,
    /// The narrower range that the seed's configuration key setting this field allows.
    pub seed: Option<Range>,
    /// Where it applies, if not everywhere.
    pub only: Option<Only<S>>,
    /// How the panel shows it.
    pub ui: Ui,
}

/// A field of a scene section.
pub(crate) const fn scene(
    key: &'static str,
    value: Value<Scene>,
    doc: &'static str,
) -> Field<Scene> {
    Field::new(key, value, doc)
}

/// A field of a `[[light]]` table.
pub(crate) const fn light(
    key: &'static str,
    value: Value<Light>,
    doc: &'static str,
) -> Field<Light> {
    Field::new(key, value, doc)
}

impl<S> Field<S> {
    const fn new(key: &'static str, value: Value<S>, doc: &'static str) -> Self {
        Field {
            key,
            value,
            check: Check::Any,
            doc,
            message: None,
            default: None,
            seed: None,
            only: None,
            ui: Ui::PLAIN,
        }
    }

    /// With values limited by `check`.
    pub(crate) const fn check(mut self, check: Check) -> Self {
        self.check = check;
        self
    }

    /// With values limited to `range`.
    pub(crate) const fn range(self, range: Range) -> Self {
        self.check(Check::Range(range))
    }

    /// With its own message for a value that fails the check.
    pub(crate) const fn message(mut self, template: &'static str) -> Self {
        self.message = Some(template);
        self
    }

    /// With the default written as `text` in the documentation.
    pub(crate) const fn default_text(mut self, text: &'static str) -> Self {
        self.default = Some(text);
        self
    }

    /// With the narrower range of the seed's key that sets it.
    pub(crate) const fn seed(mut self, range: Range) -> Self {
        self.seed = Some(range);
        self
    }

    /// Applying only where `when` holds; set elsewhere, refused with `refused` if given.
    pub(crate) const fn only(
        mut self,
        when: fn(&S) -> bool,
        refused: Option<&'static str>,
    ) -> Self {
        self.only = Some(Only { when, refused });
        self
    }

    /// Labelled `label` in the panel.
    pub(crate) const fn label(mut self, label: &'static str) -> Self {
        self.ui.label = Some(label);
        self
    }

    /// With a widget over `min..=max` in the panel.
    pub(crate) const fn ui_range(mut self, min: f64, max: f64) -> Self {
        self.ui.range = Some((min, max));
        self
    }

    /// With a logarithmic slider in the panel.
    pub(crate) const fn log(mut self) -> Self {
        self.ui.log = true;
        self
    }

    /// With a number to drag at `speed` per point in the panel (for three numbers: their
    /// speed).
    pub(crate) const fn drag(mut self, speed: f64) -> Self {
        self.ui.drag = true;
        self.ui.speed = Some(speed);
        self
    }

    /// Showing at most `n` decimals in the panel.
    pub(crate) const fn decimals(mut self, n: usize) -> Self {
        self.ui.decimals = Some(n);
        self
    }

    /// Not shown in the panel.
    pub(crate) const fn hidden(mut self) -> Self {
        self.ui.hidden = true;
        self
    }

    /// Whether its numbers are whole.
    pub fn is_integer(&self) -> bool {
        matches!(self.value, Value::Integer(_) | Value::Tables(_))
    }

    /// Its range, if its check is one.
    pub fn valid_range(&self) -> Option<Range> {
        match self.check {
            Check::Range(r) => Some(r),
            _ => None,
        }
    }

    /// The range of its widget in the panel: its `ui` range, or else its valid range where
    /// both ends are included. `None` for unbounded numbers.
    pub fn widget_range(&self) -> Option<(f64, f64)> {
        self.ui.range.or(match self.valid_range() {
            Some(r) if !r.min_open && !r.max_open => Some((r.min, r.max)),
            _ => None,
        })
    }

    /// Whether it applies to `s`.
    pub fn applies(&self, s: &S) -> bool {
        self.only.as_ref().is_none_or(|o| (o.when)(s))
    }

    /// The panel's label: `ui.label`, or the key in words (`max steps`, `palette a`).
    pub fn label_text(&self) -> String {
        match self.ui.label {
            Some(l) => l.to_string(),
            None => self.key.replace(['_', '.'], " "),
        }
    }

    /// What it means, with its limits filled in, as Markdown.
    pub fn doc_text(&self) -> String {
        fill(self.doc, &self.check, self.is_integer(), "−", None)
    }

    /// What it means as plain text (for a tooltip): [`Field::doc_text`] without Markdown's
    /// code and emphasis marks.
    pub fn tooltip(&self) -> String {
        self.doc_text().replace(['`', '*'], "")
    }

    /// The message refusing `got` (as written in the message) for failing its check.
    pub fn refusal(&self, got: &str) -> String {
        let template = self.message.unwrap_or_else(|| self.usual_message());
        fill(template, &self.check, self.is_integer(), "-", Some(got))
    }

    /// The usual message of its check and shape.
    fn usual_message(&self) -> &'static str {
        let triple = matches!(self.value, Value::Triple { .. } | Value::Optional { .. });
        let colour = matches!(
            self.value,
            Value::Triple { colour: true, .. } | Value::Optional { colour: true, .. }
        );
        match (self.check, triple) {
            (Check::Finite, false) => "must be a finite number",
            (Check::Finite, true) => "must be finite numbers",
            (Check::Direction, _) => "must not be zero",
            (Check::OneOf(_), _) => "must be {range}, got {got}",
            (Check::Range(_), true) if colour => "colour components must be {range}, got {got}",
            (Check::Range(_), true) => "each component must be {range}, got {got}",
            (Check::Range(_), false) if matches!(self.value, Value::Tables(_)) => {
                "must have {range} tables, got {got}"
            }
            _ => "must be {range}, got {got}",
        }
    }
}

/// `x` as the messages and documentation write it: whole numbers in full for integer
/// fields, real numbers of a million and more as `1e6`, `minus` before negative ones.
pub fn format_number(x: f64, integer: bool, minus: &str) -> String {
    let magnitude = if !integer && x.abs() >= 1e6 {
        format!("{:e}", x.abs())
    } else {
        format!("{}", x.abs())
    };
    if x < 0.0 {
        format!("{minus}{magnitude}")
    } else {
        magnitude
    }
}

/// `template` with the limits of `check` (and `got`) filled in; `minus` writes negative
/// numbers. In messages (`got` given) `{range}` is [`Range::phrase`]; in documentation it
/// is `1–65535`, `above 0 and at most 1000`, `at least 1 and below 2`, `strictly between
/// 0 and 179`.
fn fill(template: &str, check: &Check, integer: bool, minus: &str, got: Option<&str>) -> String {
    let n = |x: f64| format_number(x, integer, minus);
    let (min, max, range) = match *check {
        Check::Range(r) => {
            let words = match (got, r.min_open, r.max_open) {
                (Some(_), ..) => r.phrase(integer),
                (None, false, false) => format!("{}–{}", n(r.min), n(r.max)),
                (None, true, false) => format!("above {} and at most {}", n(r.min), n(r.max)),
                (None, false, true) => format!("at least {} and below {}", n(r.min), n(r.max)),
                (None, true, true) => format!("strictly between {} and {}", n(r.min), n(r.max)),
            };
            (n(r.min), n(r.max), words)
        }
        Check::OneOf(values) => {
            let shown: Vec<String> = values.iter().map(|&v| n(v)).collect();
            let words = match shown.split_last() {
                Some((last, [])) => last.clone(),
                Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
                None => String::new(),
            };
            (
                shown.first().cloned().unwrap_or_default(),
                shown.last().cloned().unwrap_or_default(),
                words,
            )
        }
        _ => Default::default(),
    };
    template
        .replace("{min}", &min)
        .replace("{max}", &max)
        .replace("{range}", &range)
        .replace("{got}", got.unwrap_or(""))
}

/// The fields of one table of a scene file.
pub struct Section<S: 'static> {
    /// The table's name, the first part of its fields' paths (`camera`; empty for the top
    /// level).
    pub name: &'static str,
    /// The table as the documentation names it (`[camera]`, `[[light]]`, `top level`),
    /// which also marks its generated field table there.
    pub header: &'static str,
    /// The panel's heading for it.
    pub title: &'static str,
    /// Its fields, in the documentation's order.
    pub fields: &'static [Field<S>],
}

impl<S> Section<S> {
    /// The field `key` that applies to `s` (of two fields with one key, such as a light's
    /// `radius`, the one for its kind).
    pub fn field(&self, key: &str, s: &S) -> Option<&'static Field<S>> {
        self.fields.iter().find(|f| f.key == key && f.applies(s))
    }
}

/// A table of a scene file, with the type its fields are read from.
pub enum Table {
    /// A table of the scene (`[camera]`, or the top level).
    Scene(&'static Section<Scene>),
    /// Each `[[light]]` table.
    Light(&'static Section<Light>),
}

impl Table {
    /// The table's name.
    pub fn name(&self) -> &'static str {
        match self {
            Table::Scene(s) => s.name,
            Table::Light(s) => s.name,
        }
    }

    /// The table as the documentation names it.
    pub fn header(&self) -> &'static str {
        match self {
            Table::Scene(s) => s.header,
            Table::Light(s) => s.header,
        }
    }

    /// The panel's heading for it.
    pub fn title(&self) -> &'static str {
        match self {
            Table::Scene(s) => s.title,
            Table::Light(s) => s.title,
        }
    }
}

/// The scene field at `path` (`camera.fov_y_deg`, `version`). Panics for a path that is not
/// described: callers name fields of the one scene model.
pub fn scene_field(path: &str) -> &'static Field<Scene> {
    TABLES
        .iter()
        .filter_map(|t| match t {
            Table::Scene(s) => Some(*s),
            Table::Light(_) => None,
        })
        .flat_map(|s| s.fields.iter().map(move |f| (s, f)))
        .find(|(s, f)| field_path(s.name, f.key) == path)
        .map(|(_, f)| f)
        .unwrap_or_else(|| panic!("no scene field `{path}` is described"))
}

/// The dotted path of field `key` of table `table` (`prefix` for a light: `light[1]`).
pub fn field_path(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}
