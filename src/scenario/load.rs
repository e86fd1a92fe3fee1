//! Reading a scenario file: TOML syntax, `--set` overrides, deserialization, and error
//! messages that name the line and the dotted key.

use std::path::Path;

use serde::Deserialize;

use super::schema::ScenarioFile;
use super::ScenarioError;

/// Parses `text` (the file `path`), applies `overrides` and deserializes the sections.
pub(crate) fn parse_file(
    text: &str,
    path: &Path,
    overrides: &[String],
) -> Result<ScenarioFile, ScenarioError> {
    let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        let line = e.span().map(|s| line_at(text, s.start));
        ScenarioError {
            file: path.to_path_buf(),
            key: None,
            line,
            message: format!("malformed TOML: {}", e.message().trim()),
        }
    })?;
    let has_field = table
        .get("ice")
        .and_then(|ice| ice.as_table())
        .is_some_and(|ice| ice.contains_key("field"));
    if !has_field {
        return Err(ScenarioError {
            file: path.to_path_buf(),
            key: Some("ice.field".into()),
            line: line_of_key(text, "ice"),
            message: "missing: a scenario must give the table [ice.field] (the ice field: \
                      kind = \"voronoi\", \"file\" or \"level\")"
                .into(),
        });
    }
    // The file itself first, from the text, so that errors carry the span.
    let mut file: ScenarioFile =
        toml::from_str(text).map_err(|e| deserialize_error(text, path, &e))?;
    for o in overrides {
        let (key, value) = parse_override(o).map_err(|m| ScenarioError {
            file: path.to_path_buf(),
            key: None,
            line: None,
            message: format!("override `{o}`: {m}"),
        })?;
        let fail = |m: String| ScenarioError {
            file: path.to_path_buf(),
            key: Some(key.clone()),
            line: None,
            message: format!("override `{o}`: {m}"),
        };
        apply_override(&mut table, &key, value).map_err(fail)?;
        file = ScenarioFile::deserialize(toml::Value::Table(table.clone())).map_err(|e| {
            let m = e.message().trim().to_string();
            if m.starts_with("unknown field") || m.starts_with("unknown variant") {
                fail(format!("unknown key ({m})"))
            } else {
                fail(m)
            }
        })?;
    }
    Ok(file)
}

/// Splits `key=VALUE`; VALUE as a TOML value, else a string.
fn parse_override(o: &str) -> Result<(String, toml::Value), String> {
    let (key, value) = o
        .split_once('=')
        .ok_or_else(|| "expected KEY=VALUE (e.g. ice.field.thickness=0.8)".to_string())?;
    let key = key.trim();
    if key.is_empty() || key.split('.').any(|s| s.trim().is_empty()) {
        return Err("the key must be a dotted path such as ice.field.thickness".into());
    }
    let value = value.trim();
    let parsed = format!("v = {value}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    Ok((key.to_string(), parsed))
}

/// Sets `key` (dotted) in `table` to `value`, creating tables on the way; see
/// [`super::Scenario::load`] for arrays and the `current_x` style aliases.
fn apply_override(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let segments: Vec<&str> = key.split('.').map(str::trim).collect();
    // environment.current_x = vx: one component of a constant current or wind.
    if let ["environment", name] = segments.as_slice() {
        for flow in ["current", "wind"] {
            for (suffix, k) in [("_x", 0), ("_y", 1)] {
                if *name == format!("{flow}{suffix}") {
                    let v = match &value {
                        toml::Value::Float(x) => *x,
                        toml::Value::Integer(i) => *i as f64,
                        other => return Err(format!("expected a number (m/s), got {other}")),
                    };
                    let env = table
                        .entry("environment")
                        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                        .as_table_mut()
                        .ok_or("`environment` is not a table")?;
                    let current = env
                        .entry(flow)
                        .or_insert_with(|| toml::Value::Array(vec![0.0.into(), 0.0.into()]));
                    match current.as_array_mut() {
                        Some(a) if a.len() == 2 => {
                            a[k] = toml::Value::Float(v);
                            return Ok(());
                        }
                        _ => {
                            return Err(format!(
                                "environment.{flow} is not a constant [vx, vy] velocity"
                            ))
                        }
                    }
                }
            }
        }
    }
    let mut root = toml::Value::Table(std::mem::take(table));
    let result = set_path(&mut root, &segments, &value, "");
    if let toml::Value::Table(t) = root {
        *table = t;
    }
    result
}

fn set_path(
    node: &mut toml::Value,
    segments: &[&str],
    value: &toml::Value,
    done: &str,
) -> Result<(), String> {
    let (first, rest) = segments.split_first().expect("non-empty path");
    let here = if done.is_empty() {
        first.to_string()
    } else {
        format!("{done}.{first}")
    };
    match node {
        toml::Value::Table(t) => {
            if rest.is_empty() {
                t.insert(first.to_string(), value.clone());
                return Ok(());
            }
            let child = t
                .entry(first.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            set_path(child, rest, value, &here)
        }
        toml::Value::Array(a) => {
            if let Ok(k) = first.parse::<usize>() {
                let n = a.len();
                let element = a
                    .get_mut(k)
                    .ok_or_else(|| format!("`{done}` has {n} entries, no entry {k}"))?;
                if rest.is_empty() {
                    *element = value.clone();
                    Ok(())
                } else {
                    set_path(element, rest, value, &here)
                }
            } else if a.is_empty() {
                Err(format!(
                    "`{done}` is empty: there is nothing to set `{first}` in"
                ))
            } else {
                for element in a.iter_mut() {
                    set_path(element, segments, value, done)?;
                }
                Ok(())
            }
        }
        _ => Err(format!("`{done}` is a value, not a table")),
    }
}

/// Line (1-based) of byte `offset` in `text`.
pub(crate) fn line_at(text: &str, offset: usize) -> usize {
    1 + text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

/// A deserialization error of the file's text: line from the span, key path from the
/// table headers and the key at the span.
fn deserialize_error(text: &str, path: &Path, e: &toml::de::Error) -> ScenarioError {
    let message = e.message().trim().to_string();
    let (line, key) = match e.span() {
        Some(span) => (
            Some(line_at(text, span.start)),
            key_at(text, span.start, span.end),
        ),
        None => (None, None),
    };
    // The span of an error inside a shape (an internally tagged table) is the whole inline
    // table: the unknown field's name comes from the message.
    let key = match (key, unknown_field(&message)) {
        (Some(k), Some(name)) if !k.ends_with(&format!(".{name}")) && k != name => {
            Some(format!("{k}.{name}"))
        }
        (k, _) => k,
    };
    ScenarioError {
        file: path.to_path_buf(),
        key,
        line,
        message,
    }
}

/// NAME of a serde message "unknown field `NAME`, expected ...".
fn unknown_field(message: &str) -> Option<&str> {
    let rest = message.strip_prefix("unknown field `")?;
    rest.split_once('`').map(|(name, _)| name)
}

/// Strips a trailing `# comment` (not inside a string, roughly) and whitespace.
fn strip_comment(line: &str) -> &str {
    let mut in_string: Option<char> = None;
    for (i, c) in line.char_indices() {
        match (in_string, c) {
            (None, '#') => return line[..i].trim(),
            (None, '"' | '\'') => in_string = Some(c),
            (Some(q), c) if c == q => in_string = None,
            _ => {}
        }
    }
    line.trim()
}

/// The table headers of `text`, per line: the section path in effect after that line
/// (`structure[1]` for the second `[[structure]]`), and whether the line is a header.
fn sections(text: &str) -> Vec<(String, bool)> {
    let mut counts: std::collections::HashMap<String, usize> = Default::default();
    let mut current = String::new();
    text.split('\n')
        .map(|raw| {
            let line = strip_comment(raw);
            if let Some(inner) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
                let name = inner.trim().replace(['"', ' '], "");
                let n = counts.entry(name.clone()).or_insert(0);
                current = format!("{name}[{n}]");
                *n += 1;
                (current.clone(), true)
            } else if let Some(inner) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                let name = inner.trim().replace(['"', ' '], "");
                // A sub-table of an array of tables: [structure.shape] after [[structure]].
                current = match name.split_once('.') {
                    Some((head, tail)) if counts.contains_key(head) => {
                        format!("{head}[{}].{tail}", counts[head] - 1)
                    }
                    _ => name,
                };
                (current.clone(), true)
            } else {
                (current.clone(), false)
            }
        })
        .collect()
}

fn join(section: &str, key: &str) -> String {
    match (section.is_empty(), key.is_empty()) {
        (true, _) => key.to_string(),
        (_, true) => section.to_string(),
        _ => format!("{section}.{key}"),
    }
}

/// The dotted key whose key or value is at bytes `start..end` of `text`.
fn key_at(text: &str, start: usize, end: usize) -> Option<String> {
    let start = start.min(text.len());
    let end = end.clamp(start, text.len());
    let sections = sections(text);
    let lines: Vec<&str> = text.split('\n').collect();
    let mut index = line_at(text, start) - 1;
    let line_start: usize = lines[..index].iter().map(|l| l.len() + 1).sum();
    // The line up to the end of the span (or the whole line if the span is longer).
    let upto = end.saturating_sub(line_start).min(lines[index].len());
    let mut prefix = lines[index].get(..upto).unwrap_or(lines[index]).to_string();
    if prefix.trim().is_empty() {
        prefix = lines[index].to_string();
    }
    loop {
        let (section, header) = &sections[index];
        if *header {
            return Some(section.clone()).filter(|s| !s.is_empty());
        }
        let code = strip_comment(&prefix);
        if let Some((k, rest)) = code.split_once('=') {
            let key = k.trim().replace(['"', ' '], "");
            return Some(join(section, &nested_key(&key, rest)));
        }
        if !code.is_empty() && !code.contains([',', '[', ']', '{', '}', '"']) {
            // A bare key (an unknown field's span covers just the key).
            return Some(join(section, code));
        }
        // A continuation line of a multi-line array: look further up.
        if index == 0 {
            return Some(section.clone()).filter(|s| !s.is_empty());
        }
        index -= 1;
        prefix = lines[index].to_string();
    }
}

/// `key` extended by the keys of the inline tables that `value` (the text after `key =`, up to
/// the end of the error's span) is inside when it ends: `shape` and `{ kind = "box", size =
/// [1.0, "x"` give `shape.size`.
fn nested_key(key: &str, value: &str) -> String {
    enum Frame {
        Table(Option<String>),
        Array,
    }
    let mut stack: Vec<Frame> = Vec::new();
    let mut token = String::new();
    let mut chars = value.chars();
    // Whether the next token in the innermost table is a key (after `{` or `,`).
    let mut expect_key = false;
    let set_key = |stack: &mut Vec<Frame>, token: &mut String| {
        if let Some(Frame::Table(k)) = stack.last_mut() {
            if !token.is_empty() {
                *k = Some(std::mem::take(token));
            }
        }
        token.clear();
    };
    while let Some(c) = chars.next() {
        match c {
            '"' | '\'' => {
                // Skip a string (a value, or a quoted key that is taken as the token).
                let mut quoted = String::new();
                for d in chars.by_ref() {
                    if d == c {
                        break;
                    }
                    quoted.push(d);
                }
                token = quoted;
            }
            '{' => {
                token.clear();
                expect_key = true;
                stack.push(Frame::Table(None));
            }
            '[' => {
                token.clear();
                stack.push(Frame::Array);
            }
            '}' | ']' => {
                token.clear();
                expect_key = false;
                stack.pop();
            }
            '=' => {
                set_key(&mut stack, &mut token);
                expect_key = false;
            }
            ',' => {
                token.clear();
                expect_key = matches!(stack.last(), Some(Frame::Table(_)));
            }
            c if c.is_alphanumeric() || c == '_' || c == '-' => token.push(c),
            _ => {}
        }
    }
    // A bare key at the end (an unknown field's span covers just the key).
    if expect_key && matches!(stack.last(), Some(Frame::Table(_))) && !token.is_empty() {
        set_key(&mut stack, &mut token);
    }
    let mut path = key.to_string();
    for f in &stack {
        if let Frame::Table(Some(k)) = f {
            path.push('.');
            path.push_str(k);
        }
    }
    path
}

/// Line (1-based) of dotted `key` in `text`: its `key = value` line, the line of an
/// inline table holding it, or its table header.
pub(crate) fn line_of_key(text: &str, key: &str) -> Option<usize> {
    let sections = sections(text);
    let mut prefix_match = None;
    let mut header_match = None;
    for (i, raw) in text.split('\n').enumerate() {
        let (section, header) = &sections[i];
        if *header {
            if section == key && header_match.is_none() {
                header_match = Some(i + 1);
            }
            continue;
        }
        let code = strip_comment(raw);
        let Some((k, _)) = code.split_once('=') else {
            continue;
        };
        let full = join(section, &k.trim().replace(['"', ' '], ""));
        if full == key {
            return Some(i + 1);
        }
        if prefix_match.is_none() && key.starts_with(&format!("{full}.")) {
            prefix_match = Some(i + 1);
        }
    }
    if prefix_match.is_some() {
        return prefix_match;
    }
    if header_match.is_some() {
        return header_match;
    }
    // A key inside a table that the file has (its defaults): the table's header.
    let mut k = key;
    while let Some((head, _)) = k.rsplit_once('.') {
        if let Some(i) = sections.iter().position(|(s, h)| *h && s == head) {
            return Some(i + 1);
        }
        k = head;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_lines() {
        let text = "version = 1\n[ice]\ndensity = 900.0\n[ice.field]\nthickness = -0.5\n\
                    [[structure]]\nname = \"a\"\n[[structure]]\nshape = { kind = \"cone\", angle = 95.0 }\n";
        assert_eq!(line_of_key(text, "ice.field.thickness"), Some(5));
        assert_eq!(line_of_key(text, "structure[1].shape.angle"), Some(9));
        assert_eq!(line_of_key(text, "structure[0].name"), Some(7));
        assert_eq!(line_of_key(text, "ice.field.floes"), Some(4));
        let off = text.find("-0.5").unwrap();
        assert_eq!(
            key_at(text, off, off + 4).as_deref(),
            Some("ice.field.thickness")
        );
        let off = text.find("95.0").unwrap();
        assert_eq!(
            key_at(text, off, off + 4).as_deref(),
            Some("structure[1].shape.angle")
        );
    }
}
