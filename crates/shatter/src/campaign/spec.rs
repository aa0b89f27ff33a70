//! The campaign file (campaigns/README.md, "File format"): parsing, checks
//! whose messages name the key and `file:line`, the points of the grid, and
//! the validation of every point's config before anything runs.

use std::collections::{HashMap, HashSet};
use std::fmt::Display;
use std::path::{Path, PathBuf};

use shatter_io::config::{ConfigError, Origin, closest, line_column};
use shatter_io::rundir::format_f64;
use toml_edit::{Item, TableLike, Value};

use super::experiment::{self, Experiment};
use crate::Failure;

/// The keys a campaign file may have at its top level.
const TOP_LEVEL_KEYS: [&str; 6] = ["experiment", "name", "base", "seeds", "set", "grid"];

/// More points than this is surely a typo (a seed count with extra zeros).
const MAX_POINTS: usize = 100_000;

/// Longest readable label of a point directory (after the index).
const MAX_LABEL: usize = 80;

/// One config key with one value, as the campaign file gives it.
#[derive(Clone, Debug)]
pub struct Setting {
    /// Dotted config key, e.g. `sample.radius`.
    pub key: String,
    /// The value as canonical TOML (floats in their shortest exact form),
    /// passed to the experiment as `--set key=text`.
    pub text: String,
    /// The value as JSON, for the manifest and the collected table.
    pub value: serde_json::Value,
    /// 1-based line of the key in the campaign file.
    pub key_line: usize,
    /// 1-based line of the value.
    pub line: usize,
}

impl Setting {
    /// The `--set` argument of this setting: `key=text`.
    pub fn arg(&self) -> String {
        format!("{}={}", self.key, self.text)
    }
}

/// One key of `[grid]` with its values, in file order.
#[derive(Clone, Debug)]
pub struct Axis {
    /// Dotted config key.
    pub key: String,
    /// The values, never empty, without duplicates.
    pub values: Vec<Setting>,
}

/// The base config file of a campaign.
#[derive(Clone, Debug)]
pub struct Base {
    /// Absolute path, so that runs started from anywhere find it.
    pub path: PathBuf,
    /// Its contents when the campaign was read: part of the campaign's identity.
    pub text: String,
}

/// A checked campaign file.
pub struct Campaign {
    /// The file as given on the command line.
    pub file: PathBuf,
    /// Its contents.
    pub text: String,
    /// What each point runs.
    pub experiment: &'static Experiment,
    /// The campaign's name (default: the file stem).
    pub name: String,
    /// The base config, if any.
    pub base: Option<Base>,
    /// Seeds, in file order, without duplicates.
    pub seeds: Vec<u64>,
    /// Overrides shared by every point, in file order.
    pub set: Vec<Setting>,
    /// The axes of the grid, in file order (the first varies slowest).
    pub grid: Vec<Axis>,
}

/// One run of a campaign: a value on each axis and a seed.
#[derive(Clone, Debug)]
pub struct Point {
    /// Position in the campaign, from 0.
    pub index: usize,
    /// Name of the run directory under `points/`, e.g. `0007_r0.0035_v150_s2`.
    pub dir: String,
    /// Seed of the run.
    pub seed: u64,
    /// Index of the point's value on each axis of the grid.
    pub choice: Vec<usize>,
}

impl Campaign {
    /// Reads and checks a campaign file. Every problem found is reported
    /// together, one message per problem, with exit code 2.
    pub fn load(file: &Path) -> Result<Campaign, Failure> {
        let text = std::fs::read_to_string(file).map_err(|e| {
            Failure::input(format!("cannot read campaign file {}: {e}", file.display()))
        })?;
        let doc = toml_edit::Document::parse(text.as_str()).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let (line, column) = line_column(&text, span.start);
            let mut message = e
                .message()
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect::<Vec<_>>()
                .join("; ");
            // The parser's message does not say which key is duplicated.
            let key = text.get(span).map(str::trim).unwrap_or_default();
            if message == "duplicate key" && !key.is_empty() && !key.contains('\n') {
                message = format!("duplicate key {key}");
            }
            Failure::input(format!(
                "{}:{line}:{column}: TOML syntax error: {message}",
                file.display()
            ))
        })?;
        let mut reader = Reader {
            file,
            text: &text,
            problems: Vec::new(),
        };
        let parts = reader.top_level(doc.as_table());
        let name = match parts.name {
            Some(name) => Some(name),
            None => {
                let stem = file
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                if is_valid_name(&stem) {
                    Some(stem)
                } else {
                    reader.report(
                        0,
                        format!(
                            "the file name {stem:?} cannot name a campaign directory; \
                             add e.g. name = \"my-campaign\""
                        ),
                    );
                    None
                }
            }
        };
        reader.check_keys(&parts.set, &parts.grid);
        if let Some(seeds) = &parts.seeds {
            let combos = parts
                .grid
                .iter()
                .try_fold(1usize, |n, a| n.checked_mul(a.values.len()));
            match combos.and_then(|n| n.checked_mul(seeds.len())) {
                Some(n) if n <= MAX_POINTS => {}
                _ => reader.report(
                    0,
                    format!(
                        "the campaign has more than {MAX_POINTS} points (grid × seeds); \
                         split it into several campaigns"
                    ),
                ),
            }
        }
        match (parts.experiment, name, parts.seeds) {
            (Some(experiment), Some(name), Some(seeds)) if reader.problems.is_empty() => {
                Ok(Campaign {
                    file: file.to_path_buf(),
                    text,
                    experiment,
                    name,
                    base: parts.base,
                    seeds,
                    set: parts.set,
                    grid: parts.grid,
                })
            }
            _ => {
                // In file order, whichever check found them.
                reader.problems.sort_by_key(|(line, _)| *line);
                Err(Failure {
                    code: 2,
                    messages: reader.problems.into_iter().map(|(_, m)| m).collect(),
                })
            }
        }
    }

    /// Every point of the campaign: the Cartesian product of the grid axes
    /// (the first axis varies slowest) times the seeds (fastest).
    pub fn points(&self) -> Vec<Point> {
        let combos: usize = self.grid.iter().map(|a| a.values.len()).product();
        let total = combos * self.seeds.len();
        let width = total.saturating_sub(1).to_string().len().max(4);
        let keys: Vec<&str> = self.grid.iter().map(|a| a.key.as_str()).collect();
        let abbreviations = abbreviations(&keys);
        let mut points = Vec::with_capacity(total);
        for combo in 0..combos {
            let mut choice = vec![0; self.grid.len()];
            let mut rest = combo;
            for (k, axis) in self.grid.iter().enumerate().rev() {
                choice[k] = rest % axis.values.len();
                rest /= axis.values.len();
            }
            for &seed in &self.seeds {
                let index = points.len();
                let mut parts: Vec<String> = self
                    .grid
                    .iter()
                    .zip(&choice)
                    .zip(&abbreviations)
                    .map(|((axis, &c), abbr)| format!("{abbr}{}", value_label(&axis.values[c])))
                    .collect();
                parts.push(format!("s{seed}"));
                let label: String = sanitize(&parts.join("_")).chars().take(MAX_LABEL).collect();
                points.push(Point {
                    index,
                    dir: format!("{index:0width$}_{label}"),
                    seed,
                    choice: choice.clone(),
                });
            }
        }
        points
    }

    /// The overrides of one point: the `[set]` ones, then one per grid axis.
    pub fn settings<'c>(&'c self, point: &'c Point) -> impl Iterator<Item = &'c Setting> + 'c {
        self.set.iter().chain(
            self.grid
                .iter()
                .zip(&point.choice)
                .map(|(axis, &c)| &axis.values[c]),
        )
    }

    /// The `--set key=value` arguments of one point.
    pub fn sets(&self, point: &Point) -> Vec<String> {
        self.settings(point).map(Setting::arg).collect()
    }

    /// Loads every point's config with the experiment's own loader, so that a
    /// bad value or combination fails before anything runs. Problems caused by
    /// the campaign file point at its lines; each distinct problem is reported
    /// once.
    pub fn validate(&self, points: &[Point]) -> Result<(), Failure> {
        let mut lines = HashMap::new();
        for setting in self
            .set
            .iter()
            .chain(self.grid.iter().flat_map(|a| &a.values))
        {
            lines.insert(setting.arg(), (setting.key_line, setting.line));
        }
        let base = self.base.as_ref().map(|b| b.path.as_path());
        let mut seen = HashSet::new();
        let mut messages = Vec::new();
        for point in points {
            if let Err(e) = (self.experiment.check)(base, &self.sets(point), point.seed) {
                for message in self.relocate(e, &lines).messages() {
                    if seen.insert(message.clone()) {
                        messages.push(message);
                    }
                }
            }
            // Enough to act on; the rest would mostly repeat them.
            if messages.len() >= 40 {
                break;
            }
        }
        if messages.is_empty() {
            return Ok(());
        }
        // In file order; problems elsewhere (the base config) come last.
        let prefix = format!("{}:", self.file.display());
        messages.sort_by_key(|m| {
            m.strip_prefix(&prefix)
                .and_then(|rest| rest.split(':').next())
                .and_then(|line| line.parse::<usize>().ok())
                .unwrap_or(usize::MAX)
        });
        Err(Failure { code: 2, messages })
    }

    /// Rewrites the origin of a problem caused by a `--set` that this campaign
    /// built into the campaign file's line of that key or value.
    fn relocate(&self, error: ConfigError, lines: &HashMap<String, (usize, usize)>) -> ConfigError {
        let at = |origin: Origin, of_key: bool| match &origin {
            Origin::Set { arg } => match lines.get(arg) {
                Some(&(key_line, line)) => Origin::File {
                    path: self.file.clone(),
                    line: if of_key { key_line } else { line },
                },
                None => origin,
            },
            _ => origin,
        };
        match error {
            ConfigError::UnknownKey {
                origin,
                key,
                suggestion,
                allowed,
            } => ConfigError::UnknownKey {
                origin: at(origin, true),
                key,
                suggestion,
                allowed,
            },
            ConfigError::WrongType {
                origin,
                key,
                value,
                expected,
            } => ConfigError::WrongType {
                origin: at(origin, false),
                key,
                value,
                expected,
            },
            ConfigError::NotAllowed {
                origin,
                key,
                value,
                allowed,
            } => ConfigError::NotAllowed {
                origin: at(origin, false),
                key,
                value,
                allowed,
            },
            ConfigError::Other {
                origin: Some(origin),
                key,
                message,
            } => ConfigError::Other {
                origin: Some(at(origin, false)),
                key,
                message,
            },
            ConfigError::BadArgument { arg, problem } => {
                match arg.strip_prefix("--set ").and_then(|a| lines.get(a)) {
                    Some(&(key_line, _)) => ConfigError::Other {
                        origin: Some(Origin::File {
                            path: self.file.clone(),
                            line: key_line,
                        }),
                        key: None,
                        message: problem,
                    },
                    None => ConfigError::BadArgument { arg, problem },
                }
            }
            ConfigError::Several(all) => {
                ConfigError::Several(all.into_iter().map(|e| self.relocate(e, lines)).collect())
            }
            other => other,
        }
    }
}

/// The top-level entries of a campaign file, each present if it was valid.
#[derive(Default)]
struct Parts {
    experiment: Option<&'static Experiment>,
    name: Option<String>,
    base: Option<Base>,
    seeds: Option<Vec<u64>>,
    set: Vec<Setting>,
    grid: Vec<Axis>,
}

/// Which table a setting comes from, for messages.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Section {
    Set,
    Grid,
}

impl Section {
    fn header(self) -> &'static str {
        match self {
            Section::Set => "[set]",
            Section::Grid => "[grid]",
        }
    }
}

/// Reads a parsed campaign file, collecting problems as `file:line: message`.
struct Reader<'a> {
    file: &'a Path,
    text: &'a str,
    /// Line and message of each problem.
    problems: Vec<(usize, String)>,
}

impl Reader<'_> {
    fn report(&mut self, offset: usize, message: impl Display) {
        let (line, _) = line_column(self.text, offset);
        self.problems
            .push((line, format!("{}:{line}: {message}", self.file.display())));
    }

    fn line(&self, offset: usize) -> usize {
        line_column(self.text, offset).0
    }

    /// The value as the file writes it (one line), for messages.
    fn written(&self, item: &Item) -> String {
        item.span()
            .and_then(|s| self.text.get(s))
            .map(str::trim)
            .filter(|t| !t.contains('\n'))
            .map_or_else(|| item.to_string().trim().to_string(), str::to_string)
    }

    fn written_value(&self, value: &Value) -> String {
        value
            .span()
            .and_then(|s| self.text.get(s))
            .map(str::trim)
            .filter(|t| !t.contains('\n'))
            .map_or_else(|| value.to_string().trim().to_string(), str::to_string)
    }

    fn top_level(&mut self, top: &toml_edit::Table) -> Parts {
        let mut parts = Parts::default();
        let mut has_experiment = false;
        let mut has_seeds = false;
        for (key, item) in top.iter() {
            let at = key_offset(top, key, item);
            match key {
                "experiment" => {
                    has_experiment = true;
                    parts.experiment = self.experiment(item, at);
                }
                "name" => parts.name = self.name(item, at),
                "base" => parts.base = self.base(item, at),
                "seeds" => {
                    has_seeds = true;
                    parts.seeds = self.seeds(item, at);
                }
                "set" => parts.set = self.section(item, at, Section::Set),
                "grid" => {
                    parts.grid = self.grid(item, at);
                }
                other => {
                    let hint = match closest(other, &TOP_LEVEL_KEYS) {
                        Some(close) => format!(" (did you mean {close}?)"),
                        None => format!(" (valid keys here: {})", TOP_LEVEL_KEYS.join(", ")),
                    };
                    self.report(at, format!("unknown key {other}{hint}"));
                }
            }
        }
        if !has_experiment {
            self.report(
                0,
                format!(
                    "missing key experiment: expected e.g. experiment = \"impact\" (one of {})",
                    experiment::names()
                ),
            );
        }
        if !has_seeds {
            self.report(
                0,
                "missing key seeds: expected e.g. seeds = [1, 2, 3] or seeds = { first = 1, count = 10 }",
            );
        }
        parts
    }

    fn string<'i>(&mut self, item: &'i Item, key: &str, at: usize) -> Option<&'i str> {
        match item.as_str() {
            Some(s) => Some(s),
            None => {
                let written = self.written(item);
                self.report(
                    at,
                    format!("{key} = {written} has the wrong type: expected a string"),
                );
                None
            }
        }
    }

    fn experiment(&mut self, item: &Item, at: usize) -> Option<&'static Experiment> {
        let name = self.string(item, "experiment", at)?;
        let found = experiment::find(name);
        if found.is_none() {
            self.report(
                at,
                format!(
                    "experiment = \"{name}\" is not allowed: expected one of {}",
                    experiment::names()
                ),
            );
        }
        found
    }

    fn name(&mut self, item: &Item, at: usize) -> Option<String> {
        let name = self.string(item, "name", at)?;
        if is_valid_name(name) {
            Some(name.to_string())
        } else {
            self.report(
                at,
                format!(
                    "name = \"{name}\" is not allowed: expected letters, digits and . _ + - \
                     (a directory name), not starting with ."
                ),
            );
            None
        }
    }

    fn base(&mut self, item: &Item, at: usize) -> Option<Base> {
        let base = self.string(item, "base", at)?;
        // Relative to the campaign file, so that a campaign and its base move together.
        let dir = self.file.parent().unwrap_or(Path::new(""));
        let path = dir.join(base);
        let read = std::fs::canonicalize(&path)
            .and_then(|abs| std::fs::read_to_string(&abs).map(|text| Base { path: abs, text }));
        match read {
            Ok(base) => Some(base),
            Err(e) => {
                self.report(
                    at,
                    format!("base = \"{base}\": cannot read {}: {e}", path.display()),
                );
                None
            }
        }
    }

    fn seeds(&mut self, item: &Item, at: usize) -> Option<Vec<u64>> {
        const EXPECTED: &str = "an array of integers >= 0, e.g. [1, 2, 3], \
                                or a table, e.g. { first = 1, count = 10 }";
        let seeds = if let Some(array) = item.as_array() {
            if array.is_empty() {
                self.report(at, "seeds = [] is empty: expected at least one seed");
                return None;
            }
            let mut seeds = Vec::new();
            for value in array.iter() {
                let offset = value.span().map_or(at, |s| s.start);
                match value.as_integer() {
                    Some(seed) if seed >= 0 => seeds.push(seed as u64),
                    _ => {
                        let written = self.written_value(value);
                        self.report(
                            offset,
                            format!("seeds: {written} is not allowed: expected an integer >= 0"),
                        );
                    }
                }
            }
            (seeds.len() == array.len()).then_some(seeds)?
        } else if let Some(table) = item.as_table_like() {
            let mut first = None;
            let mut count = None;
            let mut bad = false;
            for (key, value) in table.iter() {
                let offset = key_offset(table, key, value);
                let slot = match key {
                    "first" => &mut first,
                    "count" => &mut count,
                    other => {
                        let hint = closest(other, &["first", "count"])
                            .map_or(String::new(), |c| format!(" (did you mean seeds.{c}?)"));
                        self.report(
                            offset,
                            format!("unknown key seeds.{other}{hint} (valid keys: first, count)"),
                        );
                        continue;
                    }
                };
                match value.as_integer() {
                    Some(n) if n >= 0 && (key == "first" || n >= 1) => *slot = Some(n),
                    _ => {
                        let written = self.written(value);
                        let allowed = if key == "first" {
                            "an integer >= 0"
                        } else {
                            "an integer >= 1"
                        };
                        self.report(
                            offset,
                            format!("seeds.{key} = {written} is not allowed: expected {allowed}"),
                        );
                        bad = true;
                    }
                }
            }
            if bad {
                return None;
            }
            let (Some(first), Some(count)) = (first, count) else {
                self.report(
                    at,
                    "seeds needs both first and count, e.g. { first = 1, count = 10 }",
                );
                return None;
            };
            // Checked before the seeds are listed: 10⁹ of them would take
            // gigabytes and minutes before any other check.
            if count as u64 > MAX_POINTS as u64 {
                self.report(
                    at,
                    format!(
                        "seeds: count = {count} is more than the {MAX_POINTS} points a campaign may have; \
                         split it into campaigns, or check the count for extra zeros"
                    ),
                );
                return None;
            }
            if first.checked_add(count - 1).is_none() {
                self.report(at, format!("seeds: first + count exceeds {}", i64::MAX));
                return None;
            }
            (first..first + count).map(|s| s as u64).collect()
        } else {
            let written = self.written(item);
            self.report(
                at,
                format!("seeds = {written} has the wrong type: expected {EXPECTED}"),
            );
            return None;
        };
        let mut seen = HashSet::new();
        let duplicates: Vec<String> = seeds
            .iter()
            .filter(|s| !seen.insert(**s))
            .map(u64::to_string)
            .collect();
        if !duplicates.is_empty() {
            self.report(
                at,
                format!(
                    "seeds: {} given more than once (each seed would run twice)",
                    duplicates.join(", ")
                ),
            );
            return None;
        }
        Some(seeds)
    }

    /// The leaves of a `[set]` or `[grid]` table as dotted keys: a key may be
    /// written quoted (`"sample.radius"`) or as nested tables (`[grid.sample]`).
    fn leaves<'i>(
        &mut self,
        table: &'i dyn TableLike,
        prefix: &str,
        out: &mut Vec<(String, usize, &'i Item)>,
    ) {
        for (name, item) in table.iter() {
            let key = if prefix.is_empty() {
                name.to_string()
            } else {
                format!("{prefix}.{name}")
            };
            let at = key_offset(table, name, item);
            match item.as_table_like() {
                Some(sub) => self.leaves(sub, &key, out),
                None => out.push((key, at, item)),
            }
        }
    }

    /// The table `item` of a section, or a report that it is not one.
    fn table<'i>(
        &mut self,
        item: &'i Item,
        at: usize,
        section: Section,
    ) -> Option<&'i dyn TableLike> {
        let table = item.as_table_like();
        if table.is_none() {
            let written = self.written(item);
            let name = &section.header()[1..section.header().len() - 1];
            self.report(
                at,
                format!(
                    "{name} = {written} has the wrong type: expected a table {} of dotted config keys",
                    section.header()
                ),
            );
        }
        table
    }

    fn section(&mut self, item: &Item, at: usize, section: Section) -> Vec<Setting> {
        let Some(table) = self.table(item, at, section) else {
            return Vec::new();
        };
        let mut leaves = Vec::new();
        self.leaves(table, "", &mut leaves);
        let mut settings = Vec::new();
        for (key, at, item) in leaves {
            match item.as_value() {
                Some(value) => {
                    if let Some(s) = self.setting(&key, at, value, section) {
                        settings.push(s);
                    }
                }
                None => self.report(
                    at,
                    format!(
                        "{} {key}: an array of tables is not a config value",
                        section.header()
                    ),
                ),
            }
        }
        settings
    }

    fn grid(&mut self, item: &Item, at: usize) -> Vec<Axis> {
        let Some(table) = self.table(item, at, Section::Grid) else {
            return Vec::new();
        };
        let mut leaves = Vec::new();
        self.leaves(table, "", &mut leaves);
        if leaves.is_empty() {
            self.report(
                at,
                "[grid] has no keys: expected e.g. \"impact.velocity\" = [100.0, 150.0] \
                 (leave [grid] out for a campaign of seeds only)",
            );
        }
        let mut axes = Vec::new();
        for (key, at, item) in leaves {
            let Some(array) = item.as_array() else {
                let written = self.written(item);
                self.report(
                    at,
                    format!(
                        "[grid] {key} = {written} has the wrong type: \
                         expected an array of values, e.g. [100.0, 150.0]"
                    ),
                );
                continue;
            };
            if array.is_empty() {
                self.report(
                    at,
                    format!("[grid] {key} = [] is empty: expected at least one value"),
                );
                continue;
            }
            let mut values: Vec<Setting> = Vec::new();
            for value in array.iter() {
                let Some(setting) = self.setting(&key, at, value, Section::Grid) else {
                    continue;
                };
                // 100 and 100.0 are the same value of a float key
                let same = |v: &Setting| {
                    v.text == setting.text
                        || (v.value.is_number() && v.value.as_f64() == setting.value.as_f64())
                };
                if values.iter().any(same) {
                    self.report(
                        at,
                        format!(
                            "[grid] {key}: the value {} is given twice (its points would run twice)",
                            setting.text
                        ),
                    );
                    continue;
                }
                values.push(setting);
            }
            if values.len() == array.len() {
                axes.push(Axis { key, values });
            }
        }
        axes
    }

    fn setting(
        &mut self,
        key: &str,
        key_at: usize,
        value: &Value,
        section: Section,
    ) -> Option<Setting> {
        let at = value.span().map_or(key_at, |s| s.start);
        match canonical(value) {
            Ok((text, json)) => Some(Setting {
                key: key.to_string(),
                text,
                value: json,
                key_line: self.line(key_at),
                line: self.line(at),
            }),
            Err(expected) => {
                let written = self.written_value(value);
                self.report(
                    at,
                    format!(
                        "{} {key} = {written} has the wrong type: expected {expected}",
                        section.header()
                    ),
                );
                None
            }
        }
    }

    /// Keys that cannot be used: the seed (set by `seeds`) and keys given twice.
    fn check_keys(&mut self, set: &[Setting], grid: &[Axis]) {
        let mut seen: HashMap<&str, (Section, usize)> = HashMap::new();
        let keys = set
            .iter()
            .map(|s| (s.key.as_str(), s.key_line, Section::Set))
            .chain(
                grid.iter()
                    .map(|a| (a.key.as_str(), a.values[0].key_line, Section::Grid)),
            );
        let mut problems = Vec::new();
        for (key, line, section) in keys {
            if key == "seed" {
                problems.push((
                    line,
                    format!(
                        "{} seed: the seed of each point comes from the campaign's seeds key",
                        section.header()
                    ),
                ));
            } else if let Some((first, first_line)) = seen.insert(key, (section, line)) {
                problems.push((
                    line,
                    format!(
                        "{} {key}: the key is given twice (also in {} on line {first_line})",
                        section.header(),
                        first.header()
                    ),
                ));
            }
        }
        for (line, message) in problems {
            self.problems
                .push((line, format!("{}:{line}: {message}", self.file.display())));
        }
    }
}

/// Offset of the key `name` of `table` (else of its value), for line numbers.
fn key_offset(table: &dyn TableLike, name: &str, item: &Item) -> usize {
    table
        .key(name)
        .and_then(toml_edit::Key::span)
        .or_else(|| item.span())
        .map_or(0, |s| s.start)
}

/// A value as canonical TOML text and as JSON, or what was expected instead.
/// Floats use the shortest text that parses back exactly, so the text is
/// both the run's `--set` value and the campaign's identity in the manifest.
fn canonical(value: &Value) -> Result<(String, serde_json::Value), &'static str> {
    Ok(match value {
        Value::String(s) => (
            toml::Value::String(s.value().clone()).to_string(),
            serde_json::Value::String(s.value().clone()),
        ),
        Value::Integer(i) => (i.value().to_string(), serde_json::Value::from(*i.value())),
        Value::Float(f) => {
            let x = *f.value();
            let json = serde_json::Number::from_f64(x).ok_or("a finite number")?;
            let mut text = String::new();
            format_f64(x, &mut text);
            (text, serde_json::Value::Number(json))
        }
        Value::Boolean(b) => (b.value().to_string(), serde_json::Value::Bool(*b.value())),
        Value::Datetime(d) => {
            let text = d.value().to_string();
            (text.clone(), serde_json::Value::String(text))
        }
        Value::Array(array) => {
            let mut texts = Vec::new();
            let mut values = Vec::new();
            for v in array.iter() {
                let (text, json) = canonical(v)?;
                texts.push(text);
                values.push(json);
            }
            (
                format!("[{}]", texts.join(", ")),
                serde_json::Value::Array(values),
            )
        }
        Value::InlineTable(_) => return Err("a single value, not a table"),
    })
}

/// A campaign name is a directory name.
fn is_valid_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._+-".contains(c))
}

/// Short names of the grid axes for directory labels: the initials of the
/// last part of the key (`sample.radius` → `r`, `breaking.weibull_shape` →
/// `ws`); where two axes would share one, the whole last part, then the whole key.
fn abbreviations(keys: &[&str]) -> Vec<String> {
    let forms = |key: &str, level: usize| -> String {
        let last = key.rsplit('.').next().unwrap_or(key);
        match level {
            0 => last.split('_').filter_map(|w| w.chars().next()).collect(),
            1 => last.to_string(),
            _ => key.replace('.', "-"),
        }
    };
    let mut levels = vec![0usize; keys.len()];
    loop {
        let names: Vec<String> = keys
            .iter()
            .zip(&levels)
            .map(|(k, &l)| forms(k, l))
            .collect();
        let mut bumped = false;
        for i in 0..keys.len() {
            let clashes = names
                .iter()
                .enumerate()
                .any(|(j, n)| j != i && *n == names[i]);
            if clashes && levels[i] < 2 {
                levels[i] += 1;
                bumped = true;
            }
        }
        if !bumped {
            return names;
        }
    }
}

/// A value as it reads in a directory name: `150`, `0.25`, `3.5e-3`, `plastic`.
fn value_label(setting: &Setting) -> String {
    match &setting.value {
        serde_json::Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().unwrap_or(0.0);
            if x.fract() == 0.0 && x.abs() < 1e6 {
                format!("{x:.0}")
            } else if (0.01..1e6).contains(&x.abs()) {
                format!("{x}")
            } else {
                format!("{x:e}")
            }
        }
        serde_json::Value::String(s) => s.clone(),
        _ => setting.text.clone(),
    }
}

/// Keeps a label to characters that are safe in file names everywhere.
fn sanitize(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._+-".contains(c) {
                c
            } else {
                '-'
            }
        })
        .collect()
}
