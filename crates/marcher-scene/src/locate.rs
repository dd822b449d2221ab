//! Turning byte offsets and field paths into line:column positions of the source.

use crate::SceneError;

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

/// One `key = value` line or table header, with the dotted path it defines.
struct Entry {
    path: String,
    line: usize,
    column: usize,
    offset: usize,
}

/// The paths the lines of `src` define: `[table]` and `[[array]]` headers (arrays indexed
/// as `name[i]`) and `key = value` lines under them. Good enough for locating messages;
/// the parser itself has already accepted the file.
fn entries(src: &str) -> Vec<Entry> {
    let mut out = Vec::new();
    let mut table = String::new();
    let mut counts: std::collections::HashMap<String, usize> = Default::default();
    let mut offset = 0;
    for (i, raw) in src.split_inclusive('\n').enumerate() {
        let line_start = offset;
        offset += raw.len();
        let indent = raw.len() - raw.trim_start().len();
        let text = raw.trim();
        let column = raw[..indent].chars().count() + 1;
        if let Some(name) = text.strip_prefix("[[").and_then(|t| t.split("]]").next()) {
            let name = clean_key(name);
            let n = counts.entry(name.clone()).or_insert(0);
            table = format!("{name}[{n}]");
            *n += 1;
        } else if let Some(name) = text.strip_prefix('[').and_then(|t| t.split(']').next()) {
            table = clean_key(name);
        } else if let Some((key, _)) = text.split_once('=') {
            if text.starts_with('#') {
                continue;
            }
            let key = clean_key(key);
            let path = if table.is_empty() {
                key
            } else {
                format!("{table}.{key}")
            };
            out.push(Entry {
                path,
                line: i + 1,
                column,
                offset: line_start + indent,
            });
            continue;
        } else {
            continue;
        }
        out.push(Entry {
            path: table.clone(),
            line: i + 1,
            column,
            offset: line_start + indent,
        });
    }
    out
}

fn clean_key(key: &str) -> String {
    key.split('.')
        .map(|k| k.trim().trim_matches(['"', '\'']))
        .collect::<Vec<_>>()
        .join(".")
}

/// The error for field `path` of `src`, placed at the line that sets it (or, failing that,
/// at its table's header, or the file's start).
pub(crate) fn invalid(src: &str, file: &str, path: &str, message: String) -> SceneError {
    let all = entries(src);
    let mut prefix = path;
    let found = loop {
        if let Some(e) = all.iter().find(|e| e.path == prefix) {
            break Some(e);
        }
        match prefix.rfind(['.', '[']) {
            Some(i) => prefix = &prefix[..i],
            None => break None,
        }
    };
    let (line, column) = found.map_or((1, 1), |e| (e.line, e.column));
    SceneError::Invalid {
        file: file.into(),
        line,
        column,
        field: Some(path.into()),
        message,
    }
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
    // The field is the last entry starting at or before the error.
    let field = entries(src)
        .into_iter()
        .rev()
        .find(|en| en.offset <= offset)
        .map(|en| en.path);
    let field = match unknown_field_name(&message) {
        Some(name) => field.map(|f| {
            f.rsplit_once('.')
                .map_or(name.clone(), |(t, _)| format!("{t}.{name}"))
        }),
        None => field,
    };
    SceneError::Invalid {
        file: file.into(),
        line,
        column,
        field,
        message,
    }
}

fn unknown_field_name(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    Some(rest.split('`').next()?.to_string())
}
