//! Turning byte offsets and field paths into line:column positions of the source, from the
//! spans the toml crate's own parser gives every key and value.

use crate::SceneError;
use std::ops::Range;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// 1-based line and column of byte `offset` in `bytes`.
pub(crate) fn line_col_of_bytes(bytes: &[u8], offset: usize) -> (usize, usize) {
    let before = &bytes[..offset.min(bytes.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    let column = String::from_utf8_lossy(&before[start..]).chars().count() + 1;
    (line, column)
}

/// One step of a field path: a key, or an index into an array (`light[1]`).
#[derive(Debug, PartialEq)]
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

/// `light[1].position` as `light`, `[1]`, `position`.
fn steps(path: &str) -> Vec<Step<'_>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
        if !key.is_empty() {
            out.push(Step::Key(key));
        }
        while let Some((index, after)) = rest.split_once(']') {
            match index.parse() {
                Ok(i) => out.push(Step::Index(i)),
                Err(_) => return out,
            }
            rest = after.strip_prefix('[').unwrap_or(after);
        }
    }
    out
}

/// Where the field at `path` is written in `table`: the key that sets it (for a table, its
/// header; for an element of an array of tables, that element's header), or else the
/// deepest part of the path that is written. `None` where not even its first key is.
fn span_of(table: &DeTable<'_>, path: &str) -> Option<Range<usize>> {
    let mut found = None;
    let mut here: Option<&Spanned<DeValue<'_>>> = None;
    for step in steps(path) {
        let next = match (step, here.map(|v| v.get_ref())) {
            (Step::Key(k), None) => table.get_key_value(k),
            (Step::Key(k), Some(DeValue::Table(t))) => t.get_key_value(k),
            (Step::Index(i), Some(DeValue::Array(a))) => {
                let Some(v) = a.get(i) else { break };
                found = Some(v.span());
                here = Some(v);
                continue;
            }
            _ => break,
        };
        let Some((key, value)) = next else { break };
        // A table written as `[name]` is placed at its header, anything else at its key.
        let is_header = matches!(value.get_ref(), DeValue::Table(_) | DeValue::Array(_))
            && value.span().start < key.span().start;
        found = Some(if is_header { value.span() } else { key.span() });
        here = Some(value);
    }
    found
}

/// The error for field `path` of `src`, placed at the key that sets it (or, failing that,
/// at its table's header, or the file's start).
pub(crate) fn invalid(src: &str, file: &str, path: &str, message: String) -> SceneError {
    let span = DeTable::parse(src)
        .ok()
        .and_then(|t| span_of(t.get_ref(), path));
    let (line, column) = span.map_or((1, 1), |s| line_col_of_bytes(src.as_bytes(), s.start));
    SceneError::Invalid {
        file: file.into(),
        line,
        column,
        field: Some(path.into()),
        message,
    }
}

/// The dotted path of the innermost key or value of `table` whose span holds `offset`.
fn path_at(table: &DeTable<'_>, offset: usize) -> Option<String> {
    fn within(
        entries: &mut dyn Iterator<Item = (String, &Spanned<DeValue<'_>>, Option<Range<usize>>)>,
        offset: usize,
        prefix: &str,
    ) -> Option<String> {
        for (name, value, key) in entries {
            let path = match (prefix.is_empty(), name.starts_with('[')) {
                (true, _) | (false, true) => format!("{prefix}{name}"),
                (false, false) => format!("{prefix}.{name}"),
            };
            let deeper = match value.get_ref() {
                DeValue::Table(t) => within(
                    &mut t
                        .iter()
                        .map(|(k, v)| (k.get_ref().to_string(), v, Some(k.span()))),
                    offset,
                    &path,
                ),
                DeValue::Array(a) => within(
                    &mut a
                        .iter()
                        .enumerate()
                        .map(|(i, v)| (format!("[{i}]"), v, None)),
                    offset,
                    &path,
                ),
                _ => None,
            };
            if deeper.is_some() {
                return deeper;
            }
            if key.is_some_and(|k| k.contains(&offset)) || value.span().contains(&offset) {
                return Some(path);
            }
        }
        None
    }
    within(
        &mut table
            .iter()
            .map(|(k, v)| (k.get_ref().to_string(), v, Some(k.span()))),
        offset,
        "",
    )
}

/// A TOML parse or type error, located, naming the field it concerns.
pub(crate) fn toml_error(src: &str, file: &str, e: &toml::de::Error) -> SceneError {
    let message = e.message().trim().to_string();
    // Our own messages start with the field path (`fractal.iterations: …`).
    if let Some((path, rest)) = message.split_once(": ")
        && !path.contains(' ')
        && path.chars().next().is_some_and(|c| c.is_ascii_lowercase())
    {
        return invalid(src, file, path, rest.to_string());
    }
    let offset = e.span().map_or(0, |s| s.start);
    let (line, column) = line_col_of_bytes(src.as_bytes(), offset);
    // The field is the key or value the parser points at (none for a syntax error, where
    // the file has no tree to point into).
    let field = DeTable::parse(src)
        .ok()
        .and_then(|t| path_at(t.get_ref(), offset));
    SceneError::Invalid {
        file: file.into(),
        line,
        column,
        field,
        message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_split_into_keys_and_indices() {
        assert_eq!(
            steps("fractal.member[1].member[0].radius"),
            [
                Step::Key("fractal"),
                Step::Key("member"),
                Step::Index(1),
                Step::Key("member"),
                Step::Index(0),
                Step::Key("radius")
            ]
        );
        assert_eq!(steps("light[64]"), [Step::Key("light"), Step::Index(64)]);
    }

    #[test]
    fn fields_are_found_in_headers_dotted_keys_and_inline_tables() {
        let src = "version = 1\n[camera]\neye = [1, 2, 3]\n\n[[light]]\ncolor = [1, 1, 1]\n[[light]]\nradius = 2\n[fractal]\ntype = \"union\"\n[[fractal.member]]\nplacement = { offset = [1, 0, 0] }\nimage.width = 3\n";
        let at = |path: &str| match invalid(src, "f", path, String::new()) {
            SceneError::Invalid { line, column, .. } => (line, column),
            e => panic!("{e}"),
        };
        assert_eq!(at("camera.eye"), (3, 1));
        assert_eq!(at("camera.up"), (2, 1), "a field not written: its table");
        assert_eq!(at("light[1]"), (7, 1));
        assert_eq!(at("light[1].radius"), (8, 1));
        assert_eq!(at("light[1].color"), (7, 1));
        assert_eq!(at("fractal.member[0].placement.offset"), (12, 15));
        assert_eq!(at("fractal.member[0].image.width"), (13, 7));
        assert_eq!(at("nothing.here"), (1, 1));
        let t = DeTable::parse(src).unwrap();
        let offset = src.find("radius").unwrap();
        assert_eq!(
            path_at(t.get_ref(), offset).as_deref(),
            Some("light[1].radius")
        );
    }
}
