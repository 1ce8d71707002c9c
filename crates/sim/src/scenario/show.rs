//! The resolved scenario as annotated TOML (`dualarm show`): `extends` applied and overrides
//! set, every key with its unit from [`KEYS`] and the comment it carried in the file that set
//! it. The built-in files state each number's source in those comments, so a reader sees where a
//! value came from without opening them. The text loads back as the same scenario.

use super::Scenario;
use super::keys::{KEYS, Key, lookup};
use super::load::Sources;
use crate::error::ScenarioError;
use std::collections::BTreeMap;
use std::fmt::Write;

/// Where the comments of every key come from: the concrete dotted path (`arm.joints[1].link`)
/// to the comment of the last file that set it.
type Comments = BTreeMap<String, String>;

/// Column at which a line's annotation starts (when the key and value are shorter).
const COMMENT_COLUMN: usize = 44;

/// The scenario `name_or_path` with `overrides` applied, as TOML text annotated with units,
/// the files' comments and which keys the overrides set; the keys left at their defaults are
/// listed at the end, commented out. Fails as loading and validating the scenario would.
pub fn annotated(
    name_or_path: &str,
    overrides: &[(String, toml::Value)],
) -> Result<String, ScenarioError> {
    let mut sources = Sources::new();
    let table = Scenario::resolved_table(name_or_path, &mut sources)?;
    let scenario = Scenario::from_table(table)?.with_overrides(overrides)?;
    let mut comments = Comments::new();
    for (_, text) in &sources {
        // Every text here already parsed as TOML; toml_edit keeps what `toml` drops: comments.
        if let Ok(doc) = text.parse::<toml_edit::DocumentMut>() {
            collect_table(doc.as_table(), "", &mut comments);
        }
    }
    let overridden: Vec<&str> = overrides.iter().map(|(k, _)| k.as_str()).collect();
    let mut out = format!(
        "# Scenario {:?} as resolved: `extends` applied{}.\n\
         # Each key: its unit · the comment of the file that set it.\n",
        scenario.spec.meta.name,
        if overrides.is_empty() {
            String::new()
        } else {
            format!(", overrides set ({})", overridden.join(", "))
        }
    );
    let annotate = |path: &str| annotation(path, &comments, &overridden);
    write_table(&mut out, &scenario.table, "", "", &annotate);
    write_defaults(&mut out, &scenario.table);
    Ok(out)
}

/// Records the comment of every value in `table` (at `prefix`), replacing what a base file said.
fn collect_table(table: &toml_edit::Table, prefix: &str, out: &mut Comments) {
    for (key, item) in table.iter() {
        let path = join(prefix, key);
        match item {
            toml_edit::Item::Value(value) => {
                let above = table
                    .key(key)
                    .and_then(|k| k.leaf_decor().prefix())
                    .and_then(|p| p.as_str());
                let comment = value
                    .decor()
                    .suffix()
                    .and_then(|s| s.as_str())
                    .and_then(comment_text)
                    .or_else(|| above.and_then(block_above));
                // A file that sets a value without a comment makes its base's comment stale.
                out.retain(|k, _| !is_within(k, &path));
                if let Some(c) = comment {
                    out.insert(path, c);
                }
            }
            toml_edit::Item::Table(t) => collect_table(t, &path, out),
            toml_edit::Item::ArrayOfTables(a) => {
                out.retain(|k, _| !is_within(k, &path));
                for (i, t) in a.iter().enumerate() {
                    collect_table(t, &format!("{path}[{i}]"), out);
                }
            }
            toml_edit::Item::None => {}
        }
    }
}

/// The text of a trailing `# comment`, if there is one.
fn comment_text(raw: &str) -> Option<String> {
    let text = raw.trim().strip_prefix('#')?.trim();
    (!text.is_empty()).then(|| text.to_owned())
}

/// The comment lines directly above a key (after the last blank line), joined into one line.
fn block_above(raw: &str) -> Option<String> {
    let lines: Vec<&str> = raw.lines().map(str::trim).collect();
    let start = lines
        .iter()
        .rposition(|l| l.is_empty())
        .map_or(0, |i| i + 1);
    let text: Vec<&str> = lines[start..]
        .iter()
        .filter_map(|l| l.strip_prefix('#'))
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.chars().all(|c| c == '-'))
        .collect();
    (!text.is_empty()).then(|| text.join(" "))
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_owned()
    } else {
        format!("{prefix}.{key}")
    }
}

/// Whether `path` is `root` or lies inside it.
fn is_within(path: &str, root: &str) -> bool {
    path.strip_prefix(root)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with('.') || rest.starts_with('['))
}

/// The path with every array index written `[i]`, as [`KEYS`] declares it.
fn generic(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut in_index = false;
    for c in path.chars() {
        match c {
            '[' => {
                in_index = true;
                out.push_str("[i");
            }
            ']' => {
                in_index = false;
                out.push(']');
            }
            _ if in_index => {}
            _ => out.push(c),
        }
    }
    out
}

/// The declaration of `path` itself. (A key inside a declared table, a cylinder's `bore`, has
/// none: the table's units cover all its entries together and are shown on its header.)
fn declaration(path: &str) -> Option<&'static Key> {
    let g = generic(path);
    KEYS.iter().find(|k| k.path == g)
}

/// A line's annotation: unit, then the file's comment, or that an override set it.
fn annotation(path: &str, comments: &Comments, overridden: &[&str]) -> String {
    let mut parts = Vec::new();
    let unit = declaration(path).map_or("", |k| k.unit);
    if !unit.is_empty() {
        parts.push(unit.to_owned());
    }
    let set: Vec<&str> = overridden
        .iter()
        .copied()
        .filter(|o| is_within(o, path) || is_within(path, o))
        .collect();
    if !set.is_empty() {
        parts.push(format!("set by override ({})", set.join(", ")));
    } else if let Some(c) = comments.get(path).filter(|c| c.as_str() != unit) {
        parts.push(c.clone());
    }
    parts.join(" · ")
}

/// Where a key sits among the declarations, so that a table's keys come in a file's order
/// (`meta`, which [`KEYS`] leaves to the loader, first, as files start with it).
fn rank(path: &str) -> usize {
    if path == "meta" {
        return 0;
    }
    let g = generic(path);
    KEYS.iter()
        .position(|k| is_within(k.path, &g))
        .map_or(usize::MAX, |i| i + 1)
}

/// Whether a table is written inline as one value, as the built-in files write them: a table of
/// values only (a pose, a body's inertia) that is a declared key or inside one.
fn is_inline(path: &str, table: &toml::Table) -> bool {
    let g = generic(path);
    KEYS.iter().any(|k| is_within(&g, k.path)) && !table.values().any(|v| v.is_table())
}

/// An array whose entries are all tables, written as `[[…]]` sections.
fn array_of_tables(value: &toml::Value) -> Option<Vec<&toml::Table>> {
    let a = value.as_array()?;
    let tables: Vec<&toml::Table> = a.iter().filter_map(|v| v.as_table()).collect();
    (!a.is_empty() && tables.len() == a.len()).then_some(tables)
}

/// Writes the entries of `table` at concrete path `prefix` (`header` is its TOML header, without
/// indices): first its values, then its tables and arrays of tables.
fn write_table(
    out: &mut String,
    table: &toml::Table,
    prefix: &str,
    header: &str,
    annotate: &dyn Fn(&str) -> String,
) {
    let mut entries: Vec<(&String, &toml::Value)> = table.iter().collect();
    entries.sort_by_key(|(k, _)| (rank(&join(prefix, k)), k.as_str()));
    let is_section = |k: &str, v: &toml::Value| {
        let path = join(prefix, k);
        match v {
            toml::Value::Table(t) => prefix.is_empty() || !is_inline(&path, t),
            v => array_of_tables(v).is_some(),
        }
    };
    for (k, v) in entries.iter().filter(|(k, v)| !is_section(k, v)) {
        let line = format!("{} = {}", bare_or_quoted(k), inline(v));
        let note = annotate(&join(prefix, k));
        if note.is_empty() {
            let _ = writeln!(out, "{line}");
        } else {
            let _ = writeln!(out, "{line:<COMMENT_COLUMN$} # {note}");
        }
    }
    for (k, v) in entries.iter().filter(|(k, v)| is_section(k, v)) {
        let path = join(prefix, k);
        let head = join(header, &bare_or_quoted(k));
        if let Some(tables) = array_of_tables(v) {
            for (i, t) in tables.iter().enumerate() {
                let _ = writeln!(out, "\n[[{head}]]  # {path}[{i}]");
                write_table(out, t, &format!("{path}[{i}]"), &head, annotate);
            }
        } else if let toml::Value::Table(t) = v {
            // A table holding only tables needs no header of its own: its children name it.
            if t.values().any(|v| !is_section_value(v)) {
                match declaration(&path) {
                    Some(k) => {
                        let unit = if k.unit.is_empty() { "" } else { k.unit };
                        let _ = writeln!(out, "\n[{head}]  # {unit} · {}", k.meaning);
                    }
                    None => {
                        let _ = writeln!(out, "\n[{head}]");
                    }
                }
            }
            write_table(out, t, &path, &head, annotate);
        }
    }
}

/// Whether a value inside a table becomes a section of its own (a table or tables).
fn is_section_value(v: &toml::Value) -> bool {
    v.is_table() || array_of_tables(v).is_some()
}

/// The keys with a default that the scenario leaves out, commented out with their defaults.
fn write_defaults(out: &mut String, table: &toml::Table) {
    let absent: Vec<&Key> = KEYS
        .iter()
        .filter(|k| !k.path.contains('['))
        .filter(|k| k.default.is_some() && lookup(table, k.path).is_none())
        .collect();
    if absent.is_empty() {
        return;
    }
    out.push_str("\n# Keys left at their defaults:\n");
    for k in absent {
        let line = format!("# {} = {}", k.path, k.default.unwrap_or_default());
        let unit = if k.unit.is_empty() {
            String::new()
        } else {
            format!("{} · ", k.unit)
        };
        let _ = writeln!(out, "{line:<COMMENT_COLUMN$} # {unit}{}", k.meaning);
    }
}

fn bare_or_quoted(key: &str) -> String {
    let bare = !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        key.to_owned()
    } else {
        toml::Value::String(key.to_owned()).to_string()
    }
}

/// A value as inline TOML (tables as `{ k = v, … }`).
fn inline(value: &toml::Value) -> String {
    match value {
        toml::Value::Array(a) => {
            let items: Vec<String> = a.iter().map(inline).collect();
            format!("[{}]", items.join(", "))
        }
        toml::Value::Table(t) => {
            let mut entries: Vec<(&String, &toml::Value)> = t.iter().collect();
            entries.sort_by_key(|(k, _)| k.as_str());
            let items: Vec<String> = entries
                .iter()
                .map(|(k, v)| format!("{} = {}", bare_or_quoted(k), inline(v)))
                .collect();
            format!("{{ {} }}", items.join(", "))
        }
        v => v.to_string(),
    }
}
