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

/// The paths the lines of `src` define: `[table]` and `[[array]]` headers (array elements
/// indexed as `name[i]`, nested arrays under their parent's current element) and
/// `key = value` lines under them. Good enough for locating messages; the parser itself has
/// already accepted the file.
fn entries(src: &str) -> Vec<Entry> {
    let mut out = Vec::new();
    let mut table = String::new();
    // Elements seen so far of each array of tables, by its resolved path.
    let mut arrays: std::collections::HashMap<String, usize> = Default::default();
    // `a.b.c` with every segment that names an array of tables pointing at its last element.
    let resolve = |name: &str, arrays: &std::collections::HashMap<String, usize>| {
        let mut path = String::new();
        for seg in name.split('.') {
            if !path.is_empty() {
                path.push('.');
            }
            path.push_str(seg);
            if let Some(n) = arrays.get(&path) {
                path = format!("{path}[{}]", n - 1);
            }
        }
        path
    };
    let mut offset = 0;
    for (i, raw) in src.split_inclusive('\n').enumerate() {
        let line_start = offset;
        offset += raw.len();
        let indent = raw.len() - raw.trim_start().len();
        let text = raw.trim();
        let column = raw[..indent].chars().count() + 1;
        if let Some(name) = text.strip_prefix("[[").and_then(|t| t.split("]]").next()) {
            let name = clean_key(name);
            let (parent, last) = name
                .rsplit_once('.')
                .map_or(("", name.as_str()), |(p, l)| (p, l));
            let array = if parent.is_empty() {
                last.to_string()
            } else {
                format!("{}.{last}", resolve(parent, &arrays))
            };
            let n = arrays.entry(array.clone()).or_insert(0);
            table = format!("{array}[{n}]");
            *n += 1;
        } else if let Some(name) = text.strip_prefix('[').and_then(|t| t.split(']').next()) {
            table = resolve(&clean_key(name), &arrays);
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
    // An unknown key is a segment of the entry's path (a dotted key names it first), or
    // sits inside the entry's value (an inline table).
    let field = match unknown_field_name(&message) {
        Some(name) => field.map(|f| {
            let segments: Vec<&str> = f.split('.').collect();
            match segments.iter().position(|s| *s == name) {
                Some(i) => segments[..=i].join("."),
                None => format!("{f}.{name}"),
            }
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
