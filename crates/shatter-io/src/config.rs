//! Loading of experiment configs, with errors for people.
//!
//! A config is built in layers: the experiment's embedded, commented default
//! TOML document; then the user's (possibly partial) file, merged table by
//! table; then each `--set key=value`; then `--seed`. The result is
//! deserialised into the experiment's config type and checked with
//! [`Validate`]. Every problem names the dotted key, the value, what is allowed,
//! and where the value came from (`file:line`, `--set key=value`, `--seed N` or
//! the default), and all problems found are reported together, one per line.
//!
//! The loader relies on one convention: the default document lists every key
//! of the config. That is what makes an unknown key detectable before serde
//! sees it, with the file line and a suggestion. An empty table in the default
//! is taken as an open map and accepts any key.

use std::collections::{HashMap, HashSet};
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;
use shatter_core::validate::Validate;
use toml_edit::TableLike;

/// The defaults of one experiment's config.
#[derive(Clone, Copy, Debug)]
pub struct ConfigSource<'a> {
    /// Name of the experiment, e.g. `impact`; used in messages about the defaults.
    pub name: &'a str,
    /// The complete, commented default config (every key present).
    pub default_toml: &'a str,
    /// Named sets of values that one key selects (e.g. `breaking.preset`).
    pub presets: &'a [Preset<'a>],
}

/// A named set of values selected by one key of the config: where the key
/// names the preset, each of its values replaces the default, unless the
/// user's file or a `--set` gives that key too (explicit keys win). The
/// resolved config shows the values that were used.
#[derive(Clone, Copy, Debug)]
pub struct Preset<'a> {
    /// The dotted key that selects presets, e.g. `breaking.preset`.
    pub key: &'a str,
    /// The value of that key that selects this one, e.g. `tension`.
    pub name: &'a str,
    /// The keys it sets: dotted key and value as TOML, e.g.
    /// `("breaking.strain_threshold", "0.02")`.
    pub values: &'a [(&'a str, &'a str)],
}

/// Where a value of the resolved config came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// The embedded default of the named experiment.
    Default {
        /// Experiment name, e.g. `impact`.
        config: String,
    },
    /// A line of the user's config file.
    File {
        /// The file as given on the command line.
        path: PathBuf,
        /// 1-based line of the key.
        line: usize,
    },
    /// A `--set` argument.
    Set {
        /// The argument as given, `key=value`.
        arg: String,
    },
    /// The `--seed` argument.
    Seed {
        /// The seed given.
        seed: u64,
    },
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::Default { config } => write!(f, "default {config} config"),
            Origin::File { path, line } => write!(f, "{}:{line}", path.display()),
            Origin::Set { arg } => write!(f, "--set {arg}"),
            Origin::Seed { seed } => write!(f, "--seed {seed}"),
        }
    }
}

/// A config that cannot be used. `Display` gives one line per problem, without
/// an `error:` prefix; [`ConfigError::messages`] gives the lines one by one.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The config file could not be read.
    #[error("cannot read config file {}: {source}", path.display())]
    Read {
        /// The file as given.
        path: PathBuf,
        /// Why it could not be read.
        source: std::io::Error,
    },
    /// The file (or the embedded default) is not valid TOML.
    #[error("{file}:{line}:{column}: TOML syntax error: {message}")]
    Syntax {
        /// The file as given, or `default <name> config`.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column (in characters).
        column: usize,
        /// What the parser expected.
        message: String,
    },
    /// A key that the config does not have.
    #[error("{origin}: unknown key {key}{}", unknown_key_hint(suggestion, allowed))]
    UnknownKey {
        /// Where the key was written.
        origin: Origin,
        /// The dotted key as written.
        key: String,
        /// The closest valid dotted key, when one is close.
        suggestion: Option<String>,
        /// The valid keys at the same level, listed when nothing is close.
        allowed: Vec<String>,
    },
    /// A value of the wrong TOML type (a string for a number, a value for a table).
    #[error("{origin}: {key} = {value} has the wrong type: expected {expected}")]
    WrongType {
        /// Where the value came from.
        origin: Origin,
        /// Dotted key.
        key: String,
        /// The value as written.
        value: String,
        /// The type wanted, e.g. `a number`.
        expected: String,
    },
    /// A value of the right type that the config refuses.
    #[error("{origin}: {key} = {value} is not allowed: expected {allowed}")]
    NotAllowed {
        /// Where the value came from.
        origin: Origin,
        /// Dotted key.
        key: String,
        /// The value as written.
        value: String,
        /// What is allowed, e.g. `a number in (-1, 0.5)`.
        allowed: String,
    },
    /// A malformed command-line override.
    #[error("{arg}: {problem}")]
    BadArgument {
        /// The argument, e.g. `--set radius`.
        arg: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A deserialisation error of another kind (e.g. a missing key in a
    /// default document), with the key and origin when they are known.
    #[error("{}{message}", other_prefix(origin, key))]
    Other {
        /// Where the offending value came from, when known.
        origin: Option<Origin>,
        /// Dotted key, when known.
        key: Option<String>,
        /// The deserialiser's message.
        message: String,
    },
    /// Several problems, reported together.
    #[error("{}", join_lines(.0))]
    Several(Vec<ConfigError>),
}

fn unknown_key_hint(suggestion: &Option<String>, allowed: &[String]) -> String {
    match (suggestion, allowed) {
        (Some(s), _) => format!(" (did you mean {s}?)"),
        (None, []) => String::new(),
        (None, keys) => format!(" (valid keys here: {})", keys.join(", ")),
    }
}

fn other_prefix(origin: &Option<Origin>, key: &Option<String>) -> String {
    match (origin, key) {
        (Some(o), Some(k)) => format!("{o}: {k}: "),
        (None, Some(k)) => format!("{k}: "),
        (Some(o), None) => format!("{o}: "),
        (None, None) => String::new(),
    }
}

fn join_lines(errors: &[ConfigError]) -> String {
    errors
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}

impl ConfigError {
    /// One message per problem (several for [`ConfigError::Several`]), so that
    /// a binary can print each as `error: <message>`.
    pub fn messages(&self) -> Vec<String> {
        match self {
            ConfigError::Several(all) => all.iter().flat_map(ConfigError::messages).collect(),
            one => vec![one.to_string()],
        }
    }

    /// Orders problems by where they come from: file lines first, then
    /// command-line arguments, then the defaults.
    fn sort_key(&self) -> (u8, usize) {
        let origin = match self {
            ConfigError::UnknownKey { origin, .. }
            | ConfigError::WrongType { origin, .. }
            | ConfigError::NotAllowed { origin, .. } => Some(origin),
            ConfigError::Other { origin, .. } => origin.as_ref(),
            ConfigError::BadArgument { .. } => return (1, 0),
            _ => None,
        };
        match origin {
            Some(Origin::File { line, .. }) => (0, *line),
            Some(Origin::Set { .. } | Origin::Seed { .. }) => (1, 0),
            Some(Origin::Default { .. }) | None => (2, 0),
        }
    }

    /// Wraps a list of problems: the single problem itself, or [`ConfigError::Several`].
    fn from_problems(mut problems: Vec<ConfigError>) -> Self {
        if problems.len() == 1 {
            problems.pop().expect("one problem")
        } else {
            ConfigError::Several(problems)
        }
    }
}

/// Loads a config: the defaults of `src`, overlaid with `file` (partial files
/// are fine), then each `--set key=value` in order (the value is read as a TOML
/// value, or as a plain string when it is not one, so `--set breaking.rule=plastic`
/// needs no quotes), then `seed` for the top-level `seed` key; then deserialises
/// and validates.
///
/// Nothing is written anywhere. Read and syntax errors stop at once; every
/// other problem (unknown keys, wrong types, refused values) is collected and
/// returned together.
pub fn load<T>(
    src: &ConfigSource,
    file: Option<&Path>,
    sets: &[String],
    seed: Option<u64>,
) -> Result<T, ConfigError>
where
    T: DeserializeOwned + Serialize + Validate,
{
    let (defaults, default_written) = parse_default(src)?;
    let mut merged = defaults.clone();
    let mut layers = Layers {
        defaults: &defaults,
        default_written,
        origins: HashMap::new(),
        problems: Vec::new(),
    };

    if let Some(path) = file {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let doc = toml_edit::Document::parse(text.as_str())
            .map_err(|e| syntax_error(path.display().to_string(), &text, e.span(), e.message()))?;
        let file = SourceFile { path, text: &text };
        layers.overlay_file(&mut merged, doc.as_table(), &mut Vec::new(), &file);
    }
    for arg in sets {
        layers.apply_set(&mut merged, arg);
    }
    if let Some(seed) = seed {
        layers.apply_seed(&mut merged, seed);
    }
    apply_presets(src.presets, &layers.origins, &mut merged);
    layers.resolve(src, merged)
}

/// Sets the values of the selected presets that the user did not set.
fn apply_presets(
    presets: &[Preset],
    explicit: &HashMap<String, Provenance>,
    merged: &mut toml::Table,
) {
    for preset in presets {
        let chosen = lookup(merged, preset.key).and_then(toml::Value::as_str) == Some(preset.name);
        if !chosen {
            continue;
        }
        for (key, raw) in preset.values {
            if explicit.contains_key(*key) {
                continue;
            }
            let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
                .ok()
                .and_then(|mut t| t.remove("v"))
                .unwrap_or_else(|| {
                    panic!("preset {}: {key} = {raw} is not a TOML value", preset.name)
                });
            let mut path: Vec<&str> = key.split('.').collect();
            let leaf = path.pop().expect("a dotted key");
            let mut table = &mut *merged;
            for part in path {
                table = match table.get_mut(part) {
                    Some(toml::Value::Table(t)) => t,
                    _ => panic!("preset {}: {key} is not a key of the defaults", preset.name),
                };
            }
            table.insert(leaf.to_string(), value);
        }
    }
}

/// Loads the defaults of `src` alone; a test that this succeeds guards the
/// embedded default document.
pub fn check_default<T>(src: &ConfigSource) -> Result<T, ConfigError>
where
    T: DeserializeOwned + Serialize + Validate,
{
    load(src, None, &[], None)
}

/// The full resolved config as TOML, every key present, e.g. for the run
/// directory. Loading it again as a config file gives back the same value.
///
/// # Panics
/// If `cfg` cannot be written as TOML (e.g. an integer above `i64::MAX`),
/// which no config returned by [`load`] has.
pub fn to_resolved_toml<T: Serialize>(cfg: &T) -> String {
    toml::to_string(cfg).expect("a loaded config is representable in TOML")
}

/// Where a value of the merged document came from, and how it was written there.
#[derive(Clone, Debug)]
struct Provenance {
    origin: Origin,
    written: String,
}

/// The user's file, for line numbers and the values as written.
struct SourceFile<'a> {
    path: &'a Path,
    text: &'a str,
}

impl SourceFile<'_> {
    fn origin_at(&self, offset: usize) -> Origin {
        Origin::File {
            path: self.path.to_path_buf(),
            line: line_column(self.text, offset).0,
        }
    }

    /// The source text of `span`, if it fits on one line (else the value is
    /// shown as TOML renders it).
    fn written(&self, span: Option<Range<usize>>) -> Option<String> {
        let text = self.text.get(span?)?.trim();
        (!text.contains('\n')).then(|| text.to_string())
    }
}

/// State of the layering: the defaults, where each overridden key came from,
/// and the problems found so far.
struct Layers<'d> {
    defaults: &'d toml::Table,
    /// The default values as the default document writes them.
    default_written: HashMap<String, String>,
    origins: HashMap<String, Provenance>,
    problems: Vec<ConfigError>,
}

impl Layers<'_> {
    /// Merges `file` into `base` recursively; keys absent from the defaults are
    /// reported and skipped so that the rest can still be checked.
    fn overlay_file(
        &mut self,
        base: &mut toml::Table,
        file: &dyn TableLike,
        path: &mut Vec<String>,
        src: &SourceFile,
    ) {
        for (name, item) in file.iter() {
            path.push(name.to_string());
            let key = path.join(".");
            let offset = file
                .key(name)
                .and_then(toml_edit::Key::span)
                .or_else(|| item.span())
                .map_or(0, |s| s.start);
            let origin = src.origin_at(offset);
            let written = || {
                src.written(item.span())
                    .unwrap_or_else(|| item_to_value(item).to_string())
            };
            let is_open = base.is_empty();
            match base.get_mut(name) {
                None if !is_open => {
                    let (suggestion, allowed) = suggest(self.defaults, path);
                    self.problems.push(ConfigError::UnknownKey {
                        origin,
                        key,
                        suggestion,
                        allowed,
                    });
                }
                Some(toml::Value::Table(sub)) => match item.as_table_like() {
                    Some(table) => self.overlay_file(sub, table, path, src),
                    None => self.problems.push(ConfigError::WrongType {
                        origin,
                        key: key.clone(),
                        value: written(),
                        expected: format!("a table [{key}]"),
                    }),
                },
                Some(_) if item.as_table_like().is_some() => {
                    self.problems.push(ConfigError::WrongType {
                        origin,
                        key,
                        value: "a table".to_string(),
                        expected: "a single value, not a table".to_string(),
                    });
                }
                slot => {
                    let value = item_to_value(item);
                    self.record_leaves(&key, &value, origin, written());
                    match slot {
                        Some(existing) => *existing = value,
                        None => {
                            base.insert(name.to_string(), value);
                        }
                    }
                }
            }
            path.pop();
        }
    }

    /// Records the origin of `key` and, for a table given as one value, of
    /// every key inside it.
    fn record_leaves(&mut self, key: &str, value: &toml::Value, origin: Origin, written: String) {
        if let toml::Value::Table(table) = value {
            for (name, inner) in table {
                self.record_leaves(
                    &format!("{key}.{name}"),
                    inner,
                    origin.clone(),
                    inner.to_string(),
                );
            }
        }
        self.origins
            .insert(key.to_string(), Provenance { origin, written });
    }

    /// Applies one `--set key=value`.
    fn apply_set(&mut self, merged: &mut toml::Table, arg: &str) {
        let origin = Origin::Set {
            arg: arg.to_string(),
        };
        let Some((key, raw)) = arg.split_once('=') else {
            self.problems.push(ConfigError::BadArgument {
                arg: format!("--set {arg}"),
                problem: "expected key=value, e.g. --set sample.radius=5e-3".to_string(),
            });
            return;
        };
        let (key, raw) = (key.trim(), raw.trim());
        let path: Vec<String> = key.split('.').map(|p| p.trim().to_string()).collect();
        if path.iter().any(String::is_empty) {
            self.problems.push(ConfigError::BadArgument {
                arg: format!("--set {arg}"),
                problem: "the key is empty or has an empty part; expected e.g. sample.radius"
                    .to_string(),
            });
            return;
        }
        let Some(slot) = self.find_slot(merged, &path, &origin) else {
            return;
        };
        let value = match slot {
            Slot::Existing(toml::Value::Table(table)) => {
                let example = table.keys().next().map_or("key", String::as_str);
                self.problems.push(ConfigError::WrongType {
                    origin,
                    key: key.to_string(),
                    value: raw.to_string(),
                    expected: format!(
                        "a table; set its keys one by one, e.g. --set {key}.{example}=..."
                    ),
                });
                return;
            }
            Slot::Existing(existing) => {
                let value = set_value(raw, Some(existing));
                *existing = value.clone();
                value
            }
            Slot::Open(table) => {
                let value = set_value(raw, None);
                table.insert(path[path.len() - 1].clone(), value.clone());
                value
            }
        };
        self.record_leaves(&path.join("."), &value, origin, raw.to_string());
    }

    /// Applies `--seed`, which stands for the top-level `seed` key.
    fn apply_seed(&mut self, merged: &mut toml::Table, seed: u64) {
        let origin = Origin::Seed { seed };
        let Ok(as_toml) = i64::try_from(seed) else {
            self.problems.push(ConfigError::BadArgument {
                arg: format!("--seed {seed}"),
                problem: format!("expected an integer in [0, {}] (a TOML integer)", i64::MAX),
            });
            return;
        };
        let path = ["seed".to_string()];
        match self.find_slot(merged, &path, &origin) {
            Some(Slot::Existing(existing)) => *existing = toml::Value::Integer(as_toml),
            Some(Slot::Open(table)) => {
                table.insert("seed".to_string(), toml::Value::Integer(as_toml));
            }
            None => return,
        }
        self.origins.insert(
            "seed".to_string(),
            Provenance {
                origin,
                written: seed.to_string(),
            },
        );
    }

    /// Finds the place of a command-line key in the merged document, or
    /// reports it as unknown.
    fn find_slot<'m>(
        &mut self,
        merged: &'m mut toml::Table,
        path: &[String],
        origin: &Origin,
    ) -> Option<Slot<'m>> {
        let (leaf, parents) = path.split_last().expect("a key has at least one part");
        let mut table = merged;
        for (depth, name) in parents.iter().enumerate() {
            let is_open = table.is_empty();
            match table.get(name) {
                Some(toml::Value::Table(_)) => {}
                Some(_) => {
                    self.problems.push(ConfigError::UnknownKey {
                        origin: origin.clone(),
                        key: path.join("."),
                        // The key runs past a value: the value is the likely target.
                        suggestion: Some(path[..=depth].join(".")),
                        allowed: Vec::new(),
                    });
                    return None;
                }
                None if is_open => {
                    table.insert(name.clone(), toml::Value::Table(toml::Table::new()));
                }
                None => {
                    let (suggestion, allowed) = suggest(self.defaults, &path[..=depth]);
                    self.problems.push(ConfigError::UnknownKey {
                        origin: origin.clone(),
                        key: path.join("."),
                        suggestion,
                        allowed,
                    });
                    return None;
                }
            }
            table = table
                .get_mut(name)
                .and_then(toml::Value::as_table_mut)
                .expect("checked to be a table");
        }
        if table.is_empty() {
            return Some(Slot::Open(table));
        }
        if !table.contains_key(leaf) {
            let (suggestion, allowed) = suggest(self.defaults, path);
            self.problems.push(ConfigError::UnknownKey {
                origin: origin.clone(),
                key: path.join("."),
                suggestion,
                allowed,
            });
            return None;
        }
        table.get_mut(leaf).map(Slot::Existing)
    }

    /// Where `key` (or the nearest table above it) was set, and how it was written.
    fn provenance(&self, key: &str) -> Option<&Provenance> {
        let mut key = key;
        loop {
            if let Some(p) = self.origins.get(key) {
                return Some(p);
            }
            key = &key[..key.rfind('.')?];
        }
    }

    fn origin_of(&self, src: &ConfigSource, key: &str) -> Origin {
        self.provenance(key).map_or_else(
            || Origin::Default {
                config: src.name.to_string(),
            },
            |p| p.origin.clone(),
        )
    }

    /// Deserialises and validates the merged document, collecting every problem.
    fn resolve<T>(mut self, src: &ConfigSource, mut merged: toml::Table) -> Result<T, ConfigError>
    where
        T: DeserializeOwned + Validate,
    {
        let mut reported: HashSet<String> = HashSet::new();
        // toml's deserialiser stops at the first error: after each one the key
        // gets its default back, so that the next try finds the next problem.
        let budget = count_leaves(&merged) + 1;
        let mut config = None;
        for _ in 0..budget {
            let rendered = toml::to_string(&merged).expect("a TOML table renders as TOML");
            match toml::from_str::<T>(&rendered) {
                Ok(cfg) => {
                    config = Some(cfg);
                    break;
                }
                Err(e) => {
                    let key = e.span().and_then(|s| key_at(&rendered, s.start));
                    let value = key.as_deref().and_then(|k| lookup(&merged, k)).cloned();
                    self.problems.push(self.deserialize_problem(
                        src,
                        key.as_deref(),
                        value.as_ref(),
                        e.message(),
                    ));
                    let restored = key.as_deref().is_some_and(|k| {
                        reported.insert(k.to_string())
                            && restore_default(&mut merged, self.defaults, k)
                    });
                    if !restored {
                        break;
                    }
                }
            }
        }
        if config.is_some() {
            self.refine_integer_types::<T>(&merged);
        }
        if let Some(cfg) = &config {
            for invalid in cfg.validate() {
                if reported.contains(&invalid.key) {
                    continue;
                }
                // The value as written by the user, else by the default document.
                let written = match self.origins.get(&invalid.key) {
                    Some(p) => Some(p.written.clone()),
                    None => self.default_written.get(&invalid.key).cloned(),
                };
                self.problems.push(ConfigError::NotAllowed {
                    origin: self.origin_of(src, &invalid.key),
                    value: written.unwrap_or(invalid.value),
                    key: invalid.key,
                    allowed: invalid.allowed,
                });
            }
        }
        // File problems in line order, then the command line in argument order.
        self.problems.sort_by_key(ConfigError::sort_key);
        match config {
            Some(cfg) if self.problems.is_empty() => Ok(cfg),
            _ => Err(ConfigError::from_problems(self.problems)),
        }
    }

    /// An integer key given a wrong type (`quiet_steps = 1.5`) is told the
    /// range its validation allows (`>= 1`), not only "an integer >= 0": the
    /// key is tried with 0 in the otherwise valid document, and what the
    /// validation then says about it is the range.
    fn refine_integer_types<T>(&mut self, merged: &toml::Table)
    where
        T: DeserializeOwned + Validate,
    {
        for problem in &mut self.problems {
            let ConfigError::WrongType { key, expected, .. } = problem else {
                continue;
            };
            if expected != UNSIGNED {
                continue;
            }
            let mut probe = merged.clone();
            if !set_leaf(&mut probe, key, toml::Value::Integer(0)) {
                continue;
            }
            let rendered = toml::to_string(&probe).expect("a TOML table renders as TOML");
            let Ok(cfg) = toml::from_str::<T>(&rendered) else {
                continue;
            };
            if let Some(invalid) = cfg.validate().into_iter().find(|i| &i.key == key) {
                *expected = invalid.allowed;
            }
        }
    }

    /// Turns a deserialiser message into a problem that names key, value and origin.
    fn deserialize_problem(
        &self,
        src: &ConfigSource,
        key: Option<&str>,
        value: Option<&toml::Value>,
        message: &str,
    ) -> ConfigError {
        let Some(key) = key else {
            return ConfigError::Other {
                origin: None,
                key: None,
                message: message.to_string(),
            };
        };
        let origin = self.origin_of(src, key);
        let written = match (self.origins.get(key), value) {
            (Some(p), _) => p.written.clone(),
            (None, _) if self.default_written.contains_key(key) => {
                self.default_written[key].clone()
            }
            (None, Some(v)) => v.to_string(),
            (None, None) => String::from("?"),
        };
        let expected = message
            .split_once(", expected ")
            .map(|(_, e)| humanize_expected(e));
        match expected {
            Some(expected) if message.starts_with("invalid type") => ConfigError::WrongType {
                origin,
                key: key.to_string(),
                value: written,
                expected,
            },
            Some(allowed)
                if message.starts_with("unknown variant")
                    || message.starts_with("invalid value") =>
            {
                ConfigError::NotAllowed {
                    origin,
                    key: key.to_string(),
                    value: written,
                    allowed,
                }
            }
            _ => ConfigError::Other {
                origin: Some(origin),
                key: Some(key.to_string()),
                message: message.to_string(),
            },
        }
    }
}

/// The place a command-line key will go.
enum Slot<'m> {
    /// The key exists; its value.
    Existing(&'m mut toml::Value),
    /// The key is new in a table that the defaults leave open.
    Open(&'m mut toml::Table),
}

/// Parses the embedded defaults; a syntax error there is a bug of the build,
/// but is still reported as a config error rather than a panic.
/// Also returns each default value as written in the document, for messages.
fn parse_default(
    src: &ConfigSource,
) -> Result<(toml::Table, HashMap<String, String>), ConfigError> {
    let name = format!("default {} config", src.name);
    let doc = toml_edit::Document::parse(src.default_toml)
        .map_err(|e| syntax_error(name, src.default_toml, e.span(), e.message()))?;
    let mut written = HashMap::new();
    collect_written(
        doc.as_table(),
        src.default_toml,
        &mut Vec::new(),
        &mut written,
    );
    match item_to_value(doc.as_item()) {
        toml::Value::Table(table) => Ok((table, written)),
        _ => unreachable!("a TOML document is a table"),
    }
}

fn collect_written(
    table: &dyn TableLike,
    text: &str,
    path: &mut Vec<String>,
    out: &mut HashMap<String, String>,
) {
    for (name, item) in table.iter() {
        path.push(name.to_string());
        match item.as_table_like() {
            Some(sub) => collect_written(sub, text, path, out),
            None => {
                if let Some(written) = item.span().and_then(|s| text.get(s)) {
                    out.insert(path.join("."), written.trim().to_string());
                }
            }
        }
        path.pop();
    }
}

fn syntax_error(
    file: String,
    text: &str,
    span: Option<Range<usize>>,
    message: &str,
) -> ConfigError {
    let (line, column) = line_column(text, span.map_or(0, |s| s.start));
    let message = message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ");
    ConfigError::Syntax {
        file,
        line,
        column,
        message,
    }
}

/// The name of `valid` closest to `name` (case-insensitive Levenshtein
/// distance at most a third of its length, at least 1), for "did you mean".
pub fn closest<'k>(name: &str, valid: &[&'k str]) -> Option<&'k str> {
    let name = name.to_lowercase();
    valid
        .iter()
        .map(|v| (strsim::levenshtein(&name, &v.to_lowercase()), *v))
        .filter(|(d, v)| *d <= (v.chars().count() / 3).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, v)| v)
}

/// 1-based line and column (in characters) of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// A toml_edit item as a plain TOML value.
fn item_to_value(item: &toml_edit::Item) -> toml::Value {
    match item {
        toml_edit::Item::Value(v) => edit_to_value(v),
        toml_edit::Item::Table(t) => toml::Value::Table(
            t.iter()
                .map(|(k, i)| (k.to_string(), item_to_value(i)))
                .collect(),
        ),
        toml_edit::Item::ArrayOfTables(a) => toml::Value::Array(
            a.iter()
                .map(|t| item_to_value(&toml_edit::Item::Table(t.clone())))
                .collect(),
        ),
        toml_edit::Item::None => toml::Value::Table(toml::Table::new()),
    }
}

fn edit_to_value(value: &toml_edit::Value) -> toml::Value {
    use toml_edit::Value as V;
    match value {
        V::String(s) => toml::Value::String(s.value().clone()),
        V::Integer(i) => toml::Value::Integer(*i.value()),
        V::Float(f) => toml::Value::Float(*f.value()),
        V::Boolean(b) => toml::Value::Boolean(*b.value()),
        // toml_edit and toml have their own Datetime types: through the text,
        // or the text itself if toml does not read it (no key is a datetime).
        V::Datetime(d) => {
            let text = d.value().to_string();
            text.parse()
                .map_or(toml::Value::String(text), toml::Value::Datetime)
        }
        V::Array(a) => toml::Value::Array(a.iter().map(edit_to_value).collect()),
        V::InlineTable(t) => toml::Value::Table(
            t.iter()
                .map(|(k, v)| (k.to_string(), edit_to_value(v)))
                .collect(),
        ),
    }
}

/// The value of a `--set`: a TOML value if `raw` is one, else the string
/// itself. Where the key holds a string, the raw text is kept as the string,
/// so that e.g. a label `2024` stays a string.
fn set_value(raw: &str, existing: Option<&toml::Value>) -> toml::Value {
    match raw.parse::<toml::Value>() {
        Ok(v) if v.is_str() || !matches!(existing, Some(toml::Value::String(_))) => v,
        _ => toml::Value::String(raw.to_string()),
    }
}

/// The closest valid dotted key to `path`, or else the valid keys at its level.
fn suggest(defaults: &toml::Table, path: &[String]) -> (Option<String>, Vec<String>) {
    let (leaf, parents) = path.split_last().expect("a key has at least one part");
    let siblings = lookup_path(defaults, parents)
        .map(|t| t.keys().cloned().collect::<Vec<_>>())
        .unwrap_or_default();
    let prefix = |name: &str| {
        parents
            .iter()
            .map(String::as_str)
            .chain([name])
            .collect::<Vec<_>>()
            .join(".")
    };
    let names: Vec<&str> = siblings.iter().map(String::as_str).collect();
    let close = closest(leaf, &names).map(prefix);
    // A key put in the wrong table, e.g. `radius` under [material].
    let elsewhere = || {
        let mut all = Vec::new();
        collect_keys(defaults, &mut Vec::new(), &mut all);
        all.into_iter()
            .find(|k| k.rsplit('.').next() == Some(leaf.as_str()))
    };
    match close.or_else(elsewhere) {
        Some(s) => (Some(s), Vec::new()),
        None => (None, siblings),
    }
}

fn collect_keys(table: &toml::Table, path: &mut Vec<String>, out: &mut Vec<String>) {
    for (name, value) in table {
        path.push(name.clone());
        out.push(path.join("."));
        if let toml::Value::Table(sub) = value {
            collect_keys(sub, path, out);
        }
        path.pop();
    }
}

fn count_leaves(table: &toml::Table) -> usize {
    table
        .values()
        .map(|v| match v {
            toml::Value::Table(t) => count_leaves(t),
            _ => 1,
        })
        .sum()
}

fn lookup_path<'t>(table: &'t toml::Table, path: &[String]) -> Option<&'t toml::Table> {
    path.iter()
        .try_fold(table, |t, name| t.get(name)?.as_table())
}

fn lookup<'t>(table: &'t toml::Table, key: &str) -> Option<&'t toml::Value> {
    let mut parts = key.split('.');
    let first = table.get(parts.next()?)?;
    parts.try_fold(first, |v, name| v.as_table()?.get(name))
}

/// Puts the default value of `key` back; false when there is none to put back
/// or the value already is the default.
fn restore_default(merged: &mut toml::Table, defaults: &toml::Table, key: &str) -> bool {
    let Some(default) = lookup(defaults, key) else {
        return false;
    };
    let (parents, leaf) = match key.rsplit_once('.') {
        Some((p, l)) => (Some(p), l),
        None => (None, key),
    };
    let table = match parents {
        Some(p) => match p
            .split('.')
            .try_fold(&mut *merged, |t, name| t.get_mut(name)?.as_table_mut())
        {
            Some(t) => t,
            None => return false,
        },
        None => merged,
    };
    match table.get_mut(leaf) {
        Some(current) if current != default => {
            *current = default.clone();
            true
        }
        _ => false,
    }
}

/// The dotted key whose key or value covers byte `offset` of `rendered`.
fn key_at(rendered: &str, offset: usize) -> Option<String> {
    let doc = toml_edit::Document::parse(rendered).ok()?;
    let mut best = None;
    find_key_at(doc.as_table(), offset, &mut Vec::new(), &mut best);
    best
}

fn find_key_at(
    table: &dyn TableLike,
    offset: usize,
    path: &mut Vec<String>,
    best: &mut Option<String>,
) {
    let covers = |span: Option<Range<usize>>| {
        span.is_some_and(|s| s.start <= offset && offset < s.end.max(s.start + 1))
    };
    for (name, item) in table.iter() {
        path.push(name.to_string());
        if covers(table.key(name).and_then(toml_edit::Key::span)) || covers(item.span()) {
            *best = Some(path.join("."));
        }
        if let Some(sub) = item.as_table_like() {
            find_key_at(sub, offset, path, best);
        }
        path.pop();
    }
}

/// What an unsigned integer key expects, before its validation is asked.
const UNSIGNED: &str = "an integer >= 0";

/// Sets the value of dotted `key` in `merged`, which must exist.
fn set_leaf(merged: &mut toml::Table, key: &str, value: toml::Value) -> bool {
    let mut parts: Vec<&str> = key.split('.').collect();
    let Some(leaf) = parts.pop() else {
        return false;
    };
    let table = parts
        .into_iter()
        .try_fold(&mut *merged, |t, name| t.get_mut(name)?.as_table_mut());
    match table.and_then(|t| t.get_mut(leaf)) {
        Some(current) => {
            *current = value;
            true
        }
        None => false,
    }
}

/// serde's names of expected types, in words for people.
fn humanize_expected(expected: &str) -> String {
    match expected {
        "f32" | "f64" => "a number".to_string(),
        "u8" | "u16" | "u32" | "u64" | "u128" | "usize" => UNSIGNED.to_string(),
        "i8" | "i16" | "i32" | "i64" | "i128" | "isize" => "an integer".to_string(),
        "a sequence" => "an array".to_string(),
        "a map" => "a table".to_string(),
        e if e.starts_with("struct ") => "a table".to_string(),
        // Variant names are written as TOML strings.
        e => e.replace('`', "\""),
    }
}
