//! Loading: built-in names and files, `extends` resolved recursively, dotted overrides.

use super::{BUILTIN, SHARED_CONTROLLER_TABLES, Scenario, ScenarioSpec};
use crate::error::ScenarioError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Line and column (both from 1) of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text.as_bytes()[..offset.min(text.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    let column = String::from_utf8_lossy(&before[start..]).chars().count() + 1;
    (line, column)
}

fn parse(text: &str, origin: &str) -> Result<toml::Table, ScenarioError> {
    text.parse::<toml::Table>().map_err(|e| {
        let place = e.span().map_or(String::new(), |s| {
            let (line, column) = line_column(text, s.start);
            format!(" (line {line}, column {column})")
        });
        ScenarioError::new("", format!("{origin}{place}: {}", e.message().trim_end()))
    })
}

/// The text of a scenario file; a file that is not UTF-8 is refused at the first bad byte.
fn read(path: &Path) -> Result<String, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    String::from_utf8(bytes).map_err(|e| {
        let valid = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(&e.as_bytes()[..valid]);
        let (line, column) = line_column(&text, valid);
        format!(
            "{} (line {line}, column {column}): not UTF-8 text",
            path.display()
        )
    })
}

/// How many files an `extends` chain may pass through.
const EXTENDS_DEPTH: usize = 32;

/// A file as the cycle check compares it: its canonical path when it exists.
fn identity(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

/// Merges `over` into `base`: tables key by key, anything else replaced.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Sets `key` (dotted, with `[i]` array indices) in `table` to `value`.
fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), ScenarioError> {
    let segments: Vec<&str> = key.split('.').collect();
    if segments.iter().any(|s| s.is_empty()) {
        return Err(ScenarioError::new(key, "is not a dotted key"));
    }
    set_in(table, &segments, key, value)
}

fn set_in(
    table: &mut toml::Table,
    segments: &[&str],
    key: &str,
    value: toml::Value,
) -> Result<(), ScenarioError> {
    let bad = |why: String| ScenarioError::new(key, why);
    let (segment, rest) = segments.split_first().expect("at least one segment");
    let (name, index) = match segment.split_once('[') {
        Some((name, i)) => {
            let i = i
                .strip_suffix(']')
                .and_then(|i| i.parse::<usize>().ok())
                .ok_or_else(|| bad("has a malformed [index]".into()))?;
            (name, Some(i))
        }
        None => (*segment, None),
    };
    if rest.is_empty() && index.is_none() {
        table.insert(name.to_owned(), value);
        return Ok(());
    }
    // An optional table the file leaves out (a joint's `hydraulics`, say) is created, so that a
    // key inside it can be set; a misspelt name then fails validation, naming the key.
    if index.is_none() && !table.contains_key(name) {
        table.insert(name.to_owned(), toml::Value::Table(toml::Table::new()));
    }
    let child = table
        .get_mut(name)
        .ok_or_else(|| bad(format!("no entry {name:?} to descend into")))?;
    let child = match index {
        Some(i) => {
            let a = child
                .as_array_mut()
                .ok_or_else(|| bad(format!("{name:?} is not an array")))?;
            let len = a.len();
            let slot = a
                .get_mut(i)
                .ok_or_else(|| bad(format!("index {i} is out of range (length {len})")))?;
            if rest.is_empty() {
                *slot = value;
                return Ok(());
            }
            slot
        }
        None => child,
    };
    let t = child
        .as_table_mut()
        .ok_or_else(|| bad(format!("{segment:?} is not a table")))?;
    set_in(t, rest, key, value)
}

/// The texts a scenario was merged from, base first: (where it came from, its TOML text).
pub(super) type Sources = Vec<(String, String)>;

impl Scenario {
    /// A built-in scenario by name, or a TOML file by path (anything ending in `.toml`).
    pub fn load(name_or_path: &str) -> Result<Self, ScenarioError> {
        Self::from_table(Self::resolved_table(name_or_path, &mut Sources::new())?)
    }

    /// The merged table of a built-in name or a file, with the texts it came from.
    pub(super) fn resolved_table(
        name_or_path: &str,
        sources: &mut Sources,
    ) -> Result<toml::Table, ScenarioError> {
        if name_or_path.ends_with(".toml") {
            Self::file_table(Path::new(name_or_path), sources)
        } else {
            Self::builtin_table(name_or_path, sources)
        }
    }

    /// The names of the built-in scenarios.
    pub fn builtin_names() -> Vec<&'static str> {
        BUILTIN.iter().map(|(n, _)| *n).collect()
    }

    fn builtin_table(name: &str, sources: &mut Sources) -> Result<toml::Table, ScenarioError> {
        let text = BUILTIN
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| *t)
            .ok_or_else(|| {
                ScenarioError::new(
                    "",
                    format!(
                        "no built-in scenario {name:?} (built-in: {})",
                        Self::builtin_names().join(", ")
                    ),
                )
            })?;
        let table = Self::resolve(parse(text, name)?, None, &mut Vec::new(), sources)?;
        sources.push((format!("built-in {name:?}"), text.to_owned()));
        Ok(table)
    }

    /// Loads a scenario file.
    pub fn from_path(path: &Path) -> Result<Self, ScenarioError> {
        Self::from_table(Self::file_table(path, &mut Sources::new())?)
    }

    fn file_table(path: &Path, sources: &mut Sources) -> Result<toml::Table, ScenarioError> {
        let text = read(path).map_err(|e| ScenarioError::new("", e))?;
        let origin = path.display().to_string();
        let table = parse(&text, &origin)?;
        let mut chain = vec![identity(path)];
        let table = Self::resolve(table, path.parent(), &mut chain, sources)?;
        sources.push((origin, text));
        Ok(table)
    }

    /// Loads a scenario from TOML text; a relative `extends` path is taken from `dir`.
    pub fn from_toml(text: &str, dir: Option<&Path>) -> Result<Self, ScenarioError> {
        Self::from_table(Self::resolve(
            parse(text, "scenario")?,
            dir,
            &mut Vec::new(),
            &mut Sources::new(),
        )?)
    }

    /// Applies `extends` recursively; `chain` holds the files on the way here, so that a file
    /// that extends itself, directly or through others, is refused naming the cycle. The bases'
    /// texts are appended to `sources`, base first.
    fn resolve(
        mut table: toml::Table,
        dir: Option<&Path>,
        chain: &mut Vec<PathBuf>,
        sources: &mut Sources,
    ) -> Result<toml::Table, ScenarioError> {
        let Some(base) = table.remove("extends") else {
            return Ok(table);
        };
        let base = base
            .as_str()
            .ok_or_else(|| ScenarioError::new("extends", "must be a scenario name or path"))?
            .to_owned();
        let mut merged = if base.ends_with(".toml") {
            let path: PathBuf = dir.map_or_else(|| PathBuf::from(&base), |d| d.join(&base));
            let id = identity(&path);
            if chain.contains(&id) || chain.len() >= EXTENDS_DEPTH {
                let names: Vec<String> = chain
                    .iter()
                    .chain(std::iter::once(&id))
                    .map(|p| p.display().to_string())
                    .collect();
                let why = if chain.contains(&id) {
                    "a cycle"
                } else {
                    "a chain longer than 32 files"
                };
                return Err(ScenarioError::new(
                    "extends",
                    format!("{why}: {}", names.join(" → ")),
                ));
            }
            let text = read(&path).map_err(|e| ScenarioError::new("extends", e))?;
            chain.push(id);
            let origin = path.display().to_string();
            let resolved = Self::resolve(parse(&text, &origin)?, path.parent(), chain, sources)?;
            chain.pop();
            sources.push((origin, text));
            resolved
        } else {
            Self::builtin_table(&base, sources)?
        };
        merge(&mut merged, table);
        Ok(merged)
    }

    /// Validates a merged table.
    pub fn from_table(table: toml::Table) -> Result<Self, ScenarioError> {
        // A table under `controller` that is not one of the shared ones is a controller's own
        // (`[controller.<name>]`), read by that controller; the set-up checks that it names one.
        let mut typed = table.clone();
        let mut controller_tables = BTreeMap::new();
        if let Some(toml::Value::Table(c)) = typed.get_mut("controller") {
            let own: Vec<String> = c
                .iter()
                .filter(|(k, v)| v.is_table() && !SHARED_CONTROLLER_TABLES.contains(&k.as_str()))
                .map(|(k, _)| k.clone())
                .collect();
            for name in own {
                if let Some(toml::Value::Table(t)) = c.remove(&name) {
                    controller_tables.insert(name, t);
                }
            }
        }
        let spec: ScenarioSpec = serde_path_to_error::deserialize(toml::Value::Table(typed))
            .map_err(|e| {
                let key = e.path().to_string();
                ScenarioError::new(
                    if key == "." { String::new() } else { key },
                    e.into_inner().to_string(),
                )
            })?;
        let scenario = Self {
            table,
            spec,
            controller_tables,
        };
        scenario.validate()?;
        Ok(scenario)
    }

    /// This scenario with entries replaced by dotted keys (`object.mass`,
    /// `arm.joints[1].link.mass`), validated again as a whole. A key whose parent does not exist
    /// is refused naming it; an unknown last segment is refused by the validation.
    pub fn with_overrides(
        &self,
        overrides: &[(String, toml::Value)],
    ) -> Result<Self, ScenarioError> {
        let mut table = self.table.clone();
        for (key, value) in overrides {
            set_dotted(&mut table, key, value.clone())?;
        }
        Self::from_table(table)
    }

    /// The scenario as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.table).unwrap_or_default()
    }
}
