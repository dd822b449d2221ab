//! The field tables of `docs/scene-format.md`, written from the descriptions. Each table
//! there stands between `<!-- schema: [camera] -->` and `<!-- /schema -->`, and each
//! formula's parameters (from its own metadata, `marcher_core::params`) between
//! `<!-- schema: formula quat_julia -->` and the same end; the prose around them is the
//! file's own.

use super::{Field, Section, TABLES, Table, Unset, Value};
use marcher_core::fractal::hybrid::steps::{STEPS, Step};
use marcher_core::params::{ParamInfo, ParamKind, ParamValue};
use marcher_core::{FORMULAS, Fractal};

/// The end of a generated table in the documentation.
const END: &str = "<!-- /schema -->";

/// The line that starts the generated table of `header` (`[camera]`, `top level`).
fn start_marker(header: &str) -> String {
    format!("<!-- schema: {header} -->")
}

/// The Markdown table of `table`'s fields: `| field | type | default | meaning |`, a row
/// per key (two entries of one key, such as a light's `radius` for each kind of light,
/// share a row, their texts joined).
pub fn markdown_table(table: &Table) -> String {
    match table {
        Table::Scene(s) => rows(s),
        Table::Light(s) => rows(s),
    }
}

fn rows<S: Default>(section: &Section<S>) -> String {
    let default = S::default();
    let mut out = String::from("| field | type | default | meaning |\n|---|---|---|---|\n");
    let mut rest = section.fields;
    while let Some(first) = rest.first() {
        let n = rest.iter().take_while(|f| f.key == first.key).count();
        let meaning: Vec<String> = rest[..n].iter().map(Field::doc_text).collect();
        out.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            first.key,
            type_name(first),
            default_text(first, &default),
            meaning.join(" ").replace('|', "\\|"),
        ));
        rest = &rest[n..];
    }
    out
}

/// The type column: `integer`, `3 numbers`, `"a"` \| `"b"`, ….
fn type_name<S>(field: &Field<S>) -> String {
    match &field.value {
        Value::Integer(_) => "integer".into(),
        Value::Number(_) => "number".into(),
        Value::Switch(_) => "boolean".into(),
        Value::Triple { colour, .. } | Value::Optional { colour, .. } => {
            if *colour { "colour" } else { "3 numbers" }.into()
        }
        Value::Choice(c) => c
            .names
            .iter()
            .map(|n| format!("`\"{n}\"`"))
            .collect::<Vec<_>>()
            .join(" \\| "),
        Value::Path(_) => "string".into(),
        Value::Tables(_) => "array of tables".into(),
    }
}

/// Three numbers as the documentation writes them: `[0, 0.1, 0.2]`.
fn triple(v: [f64; 3]) -> String {
    format!("`[{}, {}, {}]`", v[0], v[1], v[2])
}

/// The default column: the field's value in `default` (the default scene or light), or its
/// own text.
fn default_text<S>(field: &Field<S>, default: &S) -> String {
    if let Some(text) = field.default {
        return text.into();
    }
    match &field.value {
        Value::Integer(l) => format!("`{}`", (l.get)(default)),
        Value::Number(l) => format!("`{:?}`", (l.get)(default)),
        Value::Switch(l) => format!("`{}`", (l.get)(default)),
        Value::Triple { lens, .. } => triple(*(lens.get)(default)),
        Value::Optional { lens, unset, .. } => match ((lens.get)(default), unset) {
            (Some(v), _) | (None, Unset::Means(v)) => triple(*v),
            (None, Unset::Off { .. }) => "none".into(),
        },
        Value::Choice(c) => format!("`\"{}\"`", (c.get)(default)),
        Value::Path(l) => match (l.get)(default) {
            Some(p) => format!("`\"{p}\"`"),
            None => "none".into(),
        },
        Value::Tables(count) => format!("{}", count(default)),
    }
}

/// A bound of a parameter's range as the documentation writes numbers: `1e6`, `−4`, `0.5`.
fn bound(x: f64) -> String {
    let text = if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
        format!("{x:e}")
    } else {
        format!("{x}")
    };
    text.replacen('-', "−", 1)
}

/// A parameter's value as a scene file writes it.
fn param_value(v: &ParamValue) -> String {
    match v {
        ParamValue::Float(x) => format!("`{x:?}`"),
        ParamValue::Int(n) => format!("`{n}`"),
        ParamValue::Bool(b) => format!("`{b}`"),
        ParamValue::Vector(xs) => {
            let xs: Vec<String> = xs.iter().map(|x| format!("{x}")).collect();
            format!("`[{}]`", xs.join(", "))
        }
    }
}

/// The Markdown table of formula `tag`'s parameters, from their metadata:
/// `| parameter | type | default | range | meaning |`.
pub fn formula_table(tag: &str) -> Option<String> {
    let fractal = Fractal::from_tag(tag)?;
    Some(params_table(fractal.params(), |name| fractal.get(name)))
}

/// The Markdown table of hybrid step `tag`'s parameters, as [`formula_table`].
pub fn step_table(tag: &str) -> Option<String> {
    let step = Step::from_tag(tag)?;
    Some(params_table(step.params(), |name| step.get(name)))
}

/// The table of `params`, with the defaults `default` gives.
fn params_table(params: &[ParamInfo], default: impl Fn(&str) -> Option<ParamValue>) -> String {
    let mut out =
        String::from("| parameter | type | default | range | meaning |\n|---|---|---|---|---|\n");
    for p in params {
        let kind = match p.kind {
            ParamKind::Float => "number".to_string(),
            ParamKind::Int => "integer".to_string(),
            ParamKind::Bool => "boolean".to_string(),
            ParamKind::Vector(n) => format!("{n} numbers"),
        };
        let range = match p.kind {
            ParamKind::Bool => "—".to_string(),
            _ => format!("{} to {}", bound(p.min), bound(p.max)),
        };
        let default = default(p.name).map_or_else(String::new, |v| param_value(&v));
        let meaning: Vec<&str> = p
            .doc
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect();
        out.push_str(&format!(
            "| `{}` | {kind} | {default} | {range} | {} |\n",
            p.name,
            meaning.join(" ").replace('|', "\\|"),
        ));
    }
    out
}

/// `out` with the text between `marker` and the next [`END`] replaced by `table`.
fn replace_table(out: &mut String, marker: &str, what: &str, table: &str) -> Result<(), String> {
    let Some(at) = out.find(marker) else {
        return Err(format!(
            "no `{marker}` … `{END}` marks where {what} are listed"
        ));
    };
    let start = at + marker.len();
    let Some(len) = out[start..].find(END) else {
        return Err(format!("the table after `{marker}` has no `{END}`"));
    };
    out.replace_range(start..start + len, &format!("\n{table}"));
    Ok(())
}

/// `text` (the documentation) with every generated table written anew from the
/// descriptions and the formulas' metadata; an error says which table has no place marked
/// in it.
pub fn update_docs(text: &str) -> Result<String, String> {
    let mut out = text.to_string();
    for table in TABLES {
        let header = table.header();
        let what = format!("the fields of {header}");
        replace_table(
            &mut out,
            &start_marker(header),
            &what,
            &markdown_table(table),
        )?;
    }
    for info in FORMULAS.iter().filter(|f| !f.params.is_empty()) {
        let marker = start_marker(&format!("formula {}", info.tag));
        let what = format!("the parameters of `{}`", info.tag);
        let table = formula_table(info.tag).expect("a registered formula");
        replace_table(&mut out, &marker, &what, &table)?;
    }
    for info in STEPS.iter().filter(|s| !s.params.is_empty()) {
        let marker = start_marker(&format!("step {}", info.tag));
        let what = format!("the parameters of the step `{}`", info.tag);
        let table = step_table(info.tag).expect("a library step");
        replace_table(&mut out, &marker, &what, &table)?;
    }
    Ok(out)
}
